"""Which mirror-image version of a tetrapod a walk is in, and when it switches.

A tetrapod can come in two mirror-image versions (paper, Fig 4B and Discussion): in one,
the diagonal pairs HL+MR and ML+FR swing together (the "dummies" D1 and D2), in the other
HR+ML and MR+FL (D3 and D4). The pairs are arguments here: a version is a sequence of leg
pairs, and the versions are numbered the paper's way, pair after pair (``D1``, ``D2``, ...
across all versions in order), so the two pairings above are named ``D1+D2`` and ``D3+D4``.
:func:`tetrapod_pairings` derives them from a run's topology (its manifest).

A pair's synchrony (:func:`pair_synchrony`) is the fraction of both legs' complete swings
that share at least half of their time with a swing of the other. A version holds
in a stretch of time when every one of its pairs reaches ``min_synchrony``; when more than
one version holds (a tripod: every diagonal pair swings together) the answer is ``both``,
when none does, ``none``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .events import all_intervals, complete_intervals, rising_edges
from .gait import DEFAULT_GAIT_TOLERANCES
from .topology import Topology

__all__ = [
    "BOTH",
    "NONE",
    "VersionCall",
    "name_versions",
    "pair_synchrony",
    "stretch_length",
    "tetrapod_pairings",
    "tetrapod_version",
    "version_report",
    "version_timeline",
]

LegPair = tuple[str, str]
#: Answer when several versions hold at once (e.g. a tripod).
BOTH = "both"
#: Answer when no version holds (or a pair's leg did not step).
NONE = "none"


@dataclass(frozen=True)
class VersionCall:
    """The version found in one stretch of time, with every version's synchrony score.

    Attributes
    ----------
    version : str
        A version's name (``"D1+D2"``), :data:`BOTH` when several hold, :data:`NONE` when none does.
    scores : dict of str to float
        Per version the synchrony of its weakest pair (NaN when a pair's leg made no complete swing).
    """

    version: str
    scores: dict[str, float]


def tetrapod_pairings(topology: Topology) -> list[tuple[LegPair, ...]]:
    """The two versions' diagonal pairs of a run's legs, ordered so that the paper's names come out.

    One version per side of the body (its pairs have their posterior leg on that side), in the
    order of the body's ``sides``; within a version the pairs run from the back, so for the
    hexapod with sides ``[left, right]`` D1 = HL+MR, D2 = ML+FR, D3 = HR+ML, D4 = MR+FL.

    Parameters
    ----------
    topology : Topology
        The run's leg layout (:attr:`analysis.run_dir.Run.topology`).

    Returns
    -------
    list of tuple of (str, str)
        One tuple of leg pairs per version.

    Examples
    --------
    >>> from analysis.run_dir import load_run
    >>> pairings = tetrapod_pairings(load_run("tests/data/walk_small").topology)
    >>> name_versions(pairings)
    {'D1+D2': (('HL', 'MR'), ('ML', 'FR')), 'D3+D4': (('HR', 'ML'), ('MR', 'FL'))}
    """
    return [tuple(reversed(pairs)) for pairs in topology.diagonal_pairs().values()]


def name_versions(pairings: Sequence[Sequence[LegPair]]) -> dict[str, tuple[LegPair, ...]]:
    """Name each version by its pairs numbered across all versions: ``D1+D2``, ``D3+D4``, ...

    Parameters
    ----------
    pairings
        Per version, the leg pairs that swing together in it.

    Returns
    -------
    dict
        Version name → its pairs, in the given order.
    """
    out: dict[str, tuple[LegPair, ...]] = {}
    number = 0
    for pairs in pairings:
        labels = []
        for _ in pairs:
            number += 1
            labels.append(f"D{number}")
        out["+".join(labels)] = tuple((str(a), str(b)) for a, b in pairs)
    return out


def _hits(own: tuple[np.ndarray, np.ndarray], other: tuple[np.ndarray, np.ndarray], min_overlap: float) -> np.ndarray:
    """Per swing of ``own``: does some swing of ``other`` share ``min_overlap`` of the shorter one?"""
    s0, e0 = own
    s1, e1 = other
    if s0.size == 0 or s1.size == 0:
        return np.zeros(s0.size, dtype=bool)
    shared = np.minimum(e0[:, None], e1[None, :]) - np.maximum(s0[:, None], s1[None, :])
    shorter = np.minimum((e0 - s0)[:, None], (e1 - s1)[None, :])
    return np.any(shared >= min_overlap * shorter, axis=1) & np.any(shared > 0, axis=1)


def pair_synchrony(swing: np.ndarray, legs: Sequence[str], pair: LegPair, min_overlap: float = 0.5) -> float:
    """Fraction of both legs' complete swings that swing together with a swing of the other.

    Two swings swing together when they share at least ``min_overlap`` of the shorter one (a mere
    touch at the edges, common in slow walks with long swings, does not count).

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
    legs : sequence of str
        Names of the columns of ``swing``.
    pair : (str, str)
        The two legs.
    min_overlap : float, optional
        Shared fraction of the shorter swing that counts as together.

    Returns
    -------
    float
        0 … 1; NaN when a leg of the pair is missing or made no complete swing.

    Examples
    --------
    >>> import numpy as np
    >>> swing = np.array([[0, 0], [1, 1], [1, 1], [0, 0], [1, 0], [0, 0]], bool)
    >>> pair_synchrony(swing, ["HL", "MR"], ("HL", "MR"))
    0.6666666666666666
    """
    names = list(legs)
    if pair[0] not in names or pair[1] not in names:
        return float("nan")
    a, b = (np.asarray(swing[:, names.index(leg)], dtype=bool) for leg in pair)
    hits = np.concatenate([_hits(complete_intervals(a), all_intervals(b), min_overlap),
                           _hits(complete_intervals(b), all_intervals(a), min_overlap)])
    return float(hits.mean()) if hits.size and complete_intervals(a)[0].size and complete_intervals(b)[0].size \
        else float("nan")


def tetrapod_version(
    swing: np.ndarray,
    legs: Sequence[str],
    versions: dict[str, Sequence[LegPair]],
    min_synchrony: float = DEFAULT_GAIT_TOLERANCES.min_group_synchrony,
) -> VersionCall:
    """The version whose pairs all swing together in ``swing``.

    Parameters
    ----------
    swing
        ``[T, n_legs]`` swing state (True = swing) of the stretch to judge.
    legs
        Leg name of each column.
    versions
        Version name → the leg pairs that swing together in it (see :func:`name_versions`).
    min_synchrony
        Synchrony every pair of a version must reach (0…1).

    Returns
    -------
    VersionCall
        ``version`` is a name of ``versions``, :data:`BOTH` or :data:`NONE`; ``scores`` holds
        each version's weakest pair synchrony (NaN when a pair's leg has no complete swing).
    """
    swing = np.asarray(swing, dtype=bool)
    scores: dict[str, float] = {}
    for name, pairs in versions.items():
        values = [pair_synchrony(swing, legs, p) for p in pairs]
        scores[name] = float(min(values)) if values and all(np.isfinite(values)) else float("nan")
    holding = [n for n, s in scores.items() if np.isfinite(s) and s >= min_synchrony]
    if len(holding) == 1:
        return VersionCall(holding[0], scores)
    return VersionCall(BOTH if holding else NONE, scores)


def _median_period(swing: np.ndarray, t: np.ndarray, columns: Sequence[int]) -> float:
    periods = [np.diff(t[rising_edges(swing[:, c])]) for c in columns]
    flat = np.concatenate(periods) if periods else np.empty(0)
    return float(np.median(flat)) if flat.size else float("nan")


def stretch_length(
    swing: np.ndarray, t: np.ndarray, legs: Sequence[str], versions: dict[str, Sequence[LegPair]],
    cycles: float = 2.0,
) -> float:
    """``cycles`` step periods in s: the median swing-onset interval of the paired legs, times ``cycles``.

    Judging a version over a few of the walk's own cycles adapts to its speed (a slow walk needs
    long stretches to show a pattern).

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    legs : sequence of str
    versions : dict of str to sequence of (str, str)
        The versions' pairs (:func:`name_versions`).
    cycles : float, optional

    Returns
    -------
    float
        Seconds; NaN when the legs made too few steps.
    """
    swing = np.asarray(swing, dtype=bool)
    t = np.asarray(t, dtype=float)
    names = list(legs)
    columns = sorted({names.index(leg) for pairs in versions.values() for pair in pairs for leg in pair
                      if leg in names})
    periods = [np.diff(t[rising_edges(swing[:, c])]) for c in columns]
    flat = np.concatenate(periods) if periods else np.empty(0)
    return float(cycles * np.median(flat)) if flat.size else float("nan")


def version_timeline(
    swing: np.ndarray,
    t: np.ndarray,
    legs: Sequence[str],
    versions: dict[str, Sequence[LegPair]],
    cycles: float = 2.0,
    min_synchrony: float = DEFAULT_GAIT_TOLERANCES.min_group_synchrony,
) -> list[dict[str, object]]:
    """The version in consecutive stretches of ``cycles`` step periods (:func:`stretch_length`).

    Returns
    -------
    list of dict
        ``{"t_start", "t_end", "version"}`` per stretch, in time order (a last stretch shorter
        than half the others is dropped); empty when the legs made too few steps.
    """
    swing = np.asarray(swing, dtype=bool)
    t = np.asarray(t, dtype=float)
    span = stretch_length(swing, t, legs, versions, cycles)
    if not np.isfinite(span) or span <= 0 or t.size < 2:
        return []
    out: list[dict[str, object]] = []
    for lo in np.arange(t[0], t[-1], span):
        hi = min(lo + span, float(t[-1]))
        if hi - lo < 0.5 * span:
            break
        sl = slice(int(np.searchsorted(t, lo, side="left")), int(np.searchsorted(t, hi, side="right")))
        call = tetrapod_version(swing[sl], legs, versions, min_synchrony)
        out.append({"t_start": float(lo), "t_end": float(hi), "version": call.version})
    return out


def version_report(
    swing: np.ndarray,
    t: np.ndarray,
    legs: Sequence[str],
    pairings: Sequence[Sequence[LegPair]],
    window: slice = slice(None),
    cycles: float = 2.0,
    min_synchrony: float = DEFAULT_GAIT_TOLERANCES.min_group_synchrony,
) -> dict[str, object]:
    """Everything a summary says about the mirror-image versions of one run.

    Parameters
    ----------
    swing, t, legs
        The whole run's swing state ``[T, n_legs]``, its time axis and leg names.
    pairings
        Per version, the leg pairs that swing together (named by :func:`name_versions`).
    window
        The analysis window (samples) for the overall ``version``.
    cycles, min_synchrony
        As in :func:`version_timeline` and :func:`tetrapod_version`.

    Returns
    -------
    dict
        ``version`` and ``scores`` over the window; ``pairs`` (name → ``"A+B"`` labels);
        ``timeline`` over the whole run; ``final``, the version of its last ``cycles`` step periods
        (where a disturbance led); and
        ``switches``, the stretch boundaries where one named version gives way to another
        (``{"t", "from", "to"}``; stretches with no single version are skipped over).
    """
    versions = name_versions(pairings)
    swing = np.asarray(swing, dtype=bool)
    call = tetrapod_version(swing[window], legs, versions, min_synchrony)
    timeline = version_timeline(swing, t, legs, versions, cycles, min_synchrony)
    span = stretch_length(swing, t, legs, versions, cycles)
    final = NONE
    if np.isfinite(span) and len(t) >= 2:
        last = int(np.searchsorted(t, t[-1] - span, side="left"))
        final = tetrapod_version(swing[last:], legs, versions, min_synchrony).version
    switches: list[dict[str, object]] = []
    last: str | None = None
    for stretch in timeline:
        v = stretch["version"]
        if v not in versions:
            continue
        if last is not None and v != last:
            switches.append({"t": stretch["t_start"], "from": last, "to": v})
        last = str(v)
    return {
        "version": call.version,
        "scores": call.scores,
        "pairs": {name: [f"{a}+{b}" for a, b in pairs] for name, pairs in versions.items()},
        "min_synchrony": min_synchrony,
        "timeline": timeline,
        "final": final,
        "switches": switches,
    }
