"""Ipsilateral swing sequence: in which order the legs of one side start their swings.

A forward-walking stick insect swings hind, then middle, then front leg (a wave running
forward along the body); a backward-walking Drosophila swings front, middle, hind.  Within one
cycle of the first leg of a chain, the first swing onset of each other leg is found; the cycle
follows the chain's order when those onsets increase along the chain, and the reverse order
when they decrease.  Cycles where a leg does not step, or where two onsets fall within
``tie_fraction`` of the cycle of each other (a tripod's synchronous front and hind leg), are
counted as neither.

The chains are arguments (posterior to anterior, e.g. ``[["HL", "ML", "FL"], ["HR", "MR",
"FR"]]``, from :func:`ipsilateral_chains` of the run's topology): this module knows no leg names.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .topology import Topology

__all__ = ["DEFAULT_TIE_FRACTION", "chain_label", "ipsilateral_chains", "ipsilateral_sequence", "sequence_fractions"]

#: Onsets closer than this fraction of the cycle count as simultaneous (order undecided): a
#: tripod's front and hind legs swing together, a wave gait spaces them by about a third.
DEFAULT_TIE_FRACTION = 0.1


def chain_label(chain: Sequence[str]) -> str:
    """The label of a chain, in the order its swings follow.

    Parameters
    ----------
    chain : sequence of str
        Legs, e.g. posterior to anterior.

    Returns
    -------
    str

    Examples
    --------
    >>> chain_label(["HL", "ML", "FL"])
    'HL>ML>FL'
    """
    return ">".join(chain)


def ipsilateral_chains(topology: Topology) -> list[list[str]]:
    """Each side's legs from posterior to anterior, e.g. ``[["HL", "ML", "FL"], ["HR", "MR", "FR"]]``.

    Parameters
    ----------
    topology
        The run's leg layout (its chains run front to back).
    """
    return [list(reversed(topology.chain(side))) for side in topology.sides]


def sequence_fractions(
    onsets: Sequence[np.ndarray], tie_fraction: float = DEFAULT_TIE_FRACTION
) -> dict[str, float | int]:
    """Classify every cycle of ``onsets[0]`` by the order of the other legs' first onsets.

    Parameters
    ----------
    onsets
        Swing-onset times (s) of the legs of one chain, in chain order; at least three legs.
    tie_fraction
        Onsets closer than this fraction of the cycle leave the cycle undecided.

    Returns
    -------
    dict
        ``n_cycles`` (complete cycles of the first leg), ``along`` (fraction following the
        chain order), ``against`` (the opposite order) and ``undecided`` (the rest); fractions
        are NaN when there is no complete cycle.
    """
    if len(onsets) < 3:
        raise ValueError(f"a swing sequence needs at least three legs, got {len(onsets)}")
    first = np.asarray(onsets[0], dtype=float)
    n = max(first.size - 1, 0)
    k = len(onsets)
    along_order = list(range(k))
    against_order = [0, *range(k - 1, 0, -1)]
    counts = {"along": 0, "against": 0}
    for start, end in zip(first[:-1], first[1:], strict=True):
        pos = [0.0]
        for other in onsets[1:]:
            o = np.asarray(other, dtype=float)
            inside = o[(o >= start) & (o < end)]
            if inside.size == 0:
                break
            pos.append(float(inside[0] - start) / float(end - start))
        else:
            order = sorted(range(k), key=pos.__getitem__)
            ranked = np.array([pos[i] for i in order] + [1.0])
            if np.all(np.diff(ranked) > tie_fraction):
                if order == along_order:
                    counts["along"] += 1
                elif order == against_order:
                    counts["against"] += 1
    if n == 0:
        return {"n_cycles": 0, "along": float("nan"), "against": float("nan"), "undecided": float("nan")}
    rest = n - counts["along"] - counts["against"]
    return {"n_cycles": n, "along": counts["along"] / n, "against": counts["against"] / n, "undecided": rest / n}


def ipsilateral_sequence(
    onsets: Sequence[np.ndarray],
    legs: Sequence[str],
    chains: Sequence[Sequence[str]],
    tie_fraction: float = DEFAULT_TIE_FRACTION,
) -> dict[str, dict[str, object]]:
    """Fractions of cycles with each swing order, per ipsilateral chain.

    Parameters
    ----------
    onsets
        Swing-onset times per leg, in the order of ``legs``.
    legs
        Leg names of the run.
    chains
        Ipsilateral chains, posterior to anterior, e.g. ``[["HL", "ML", "FL"], ["HR", "MR", "FR"]]``;
        chains naming a leg the run does not have are skipped.
    tie_fraction
        See :func:`sequence_fractions`.

    Returns
    -------
    dict
        Keyed by the posterior→anterior label (``"HL>ML>FL"``): ``chain``, ``n_cycles``, the
        fraction of cycles per order keyed by its label (``"HL>ML>FL"`` and ``"FL>ML>HL"``),
        ``undecided`` and ``dominant`` (the order of more than half of the cycles, or None).
    """
    names = list(legs)
    out: dict[str, dict[str, object]] = {}
    for chain in chains:
        if len(chain) < 3 or any(leg not in names for leg in chain):
            continue
        fr = sequence_fractions([onsets[names.index(leg)] for leg in chain], tie_fraction)
        fwd, rev = chain_label(chain), chain_label(list(reversed(chain)))
        dominant = None
        if fr["n_cycles"]:
            dominant = fwd if fr["along"] > 0.5 else rev if fr["against"] > 0.5 else None
        out[fwd] = {
            "chain": list(chain),
            "n_cycles": fr["n_cycles"],
            fwd: fr["along"],
            rev: fr["against"],
            "undecided": fr["undecided"],
            "dominant": dominant,
        }
    return out
