"""Walking metrics from the per-leg swing state.

Inputs are the windowed ``swing`` array ``[T, n_legs]`` (True = leg in swing),
the matching time axis and the leg names.  Everything is derived from swing
onsets and offsets, which is how step patterns are read off footfall diagrams.

The leg groups come from the run's :class:`~analysis.topology.Topology`. Gait classes
follow the number of legs on the ground (examples for a hexapod with legs FL..HR):

* ``tripod`` — never more than three legs in swing and the alternating triplets
  {FL, MR, HL} / {FR, ML, HR} swing as groups that alternate;
* ``tetrapod`` — at most two legs in swing (four on the ground) and two
  neighbouring diagonal pairs of one mirror-image version swing together: HL+MR
  with ML+FR, or HR+ML with MR+FL. These are the paper's "dummies" D1+D2 or D3+D4
  (Discussion and Fig 4B): the pairs the coordination rules couple. The remaining
  front and hind leg (FL and HR, or FR and HL) have no coupling of their own; in a
  three-group tetrapod they swing together, at the slow end of the range they may
  not. ``outer_pair_synchrony`` in the evidence tells which;
* ``pentapod`` — mostly at most one leg in swing (wave gait);
* ``other`` — anything else, including legs that hardly step.

"Never" and "mostly" are made precise by :class:`GaitTolerances`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from .events import (
    PhaseStat,
    complete_intervals,
    lags_to_next,
    nan_stats,
    relative_phase,
    rising_edges,
)
from .topology import Topology

__all__ = [
    "DEFAULT_GAIT_TOLERANCES", "GaitClass", "GaitTolerances", "LegGroup", "LegSteps", "classify_gait", "co_swing",
    "gait_metrics", "ground_class", "group_synchrony", "lag_3l1", "leg_steps", "overlap_fraction", "pair_phases",
    "swing_count_fractions", "swing_onsets",
]

LegGroup = tuple[str, ...]


@dataclass(frozen=True)
class GaitTolerances:
    """Tolerances of :func:`classify_gait` and :func:`ground_class`.

    Attributes
    ----------
    max_outside_fraction : float
        Fraction of window time allowed to exceed the class's limit on legs in swing (3 tripod,
        2 tetrapod, 1 pentapod).
    min_group_synchrony : float
        Fraction of a group's swings that must overlap in time with the swings of every other
        member of the group.
    max_cross_co_swing : float
        Tripod alternation: largest allowed fraction of swing time during which both triplets
        have a leg in swing.
    min_steps : int
        Swing onsets every leg needs before any class but ``other``.
    """

    max_outside_fraction: float = 0.1
    min_group_synchrony: float = 0.7
    max_cross_co_swing: float = 0.25
    min_steps: int = 2


DEFAULT_GAIT_TOLERANCES = GaitTolerances()


@dataclass(frozen=True)
class LegSteps:
    """Step statistics of one leg (durations in s; NaN where not measurable).

    Attributes
    ----------
    leg : str
        The leg's name.
    n_steps : int
        Swing onsets in the window.
    period_mean, period_std : float
        Onset-to-onset interval.
    swing_mean, swing_std, stance_mean, stance_std : float
        Durations of the complete swing and stance phases (both edges inside the window).
    duty_factor : float
        Stance samples / cycle samples, averaged over complete cycles.
    """

    leg: str
    n_steps: int
    period_mean: float
    period_std: float
    swing_mean: float
    swing_std: float
    stance_mean: float
    stance_std: float
    duty_factor: float

    def to_dict(self) -> dict[str, float | int]:
        """Statistics without the leg name (summaries key them by leg)."""
        out = asdict(self)
        del out["leg"]
        return out


@dataclass(frozen=True)
class GaitClass:
    """A classified gait and the evidence the decision was based on.

    Attributes
    ----------
    name : str
        ``"tripod"``, ``"tetrapod"``, ``"pentapod"`` or ``"other"``.
    evidence : dict of str to float
        The fractions and synchronies :func:`classify_gait` compared with its tolerances
        (``frac_gt3_swing``, ``triplet_synchrony``, ``pair_synchrony``, ``min_steps``, ...).
    """

    name: str
    evidence: dict[str, float]


def swing_onsets(swing: np.ndarray, t: np.ndarray) -> list[np.ndarray]:
    """Swing-onset times of every leg.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
        Swing state per sample and leg.
    t : numpy.ndarray, shape (T,)
        Sample times (s).

    Returns
    -------
    list of numpy.ndarray
        One array of onset times per leg (column).

    Examples
    --------
    >>> import numpy as np
    >>> swing = np.array([[0, 1], [1, 1], [0, 0], [1, 1]], bool)
    >>> swing_onsets(swing, np.arange(4) * 0.5)
    [array([0.5, 1.5]), array([1.5])]
    """
    return [t[rising_edges(swing[:, i])] for i in range(swing.shape[1])]


def leg_steps(swing_leg: np.ndarray, t: np.ndarray, leg: str = "") -> LegSteps:
    """Period, swing and stance durations and duty factor of one leg.

    The duty factor is averaged over complete cycles (swing onset to the next swing onset) as
    stance samples / cycle samples, so it stays exact when stance and swing intervals are cut at
    the window's edges.

    Parameters
    ----------
    swing_leg : numpy.ndarray of bool, shape (T,)
        The leg's swing state.
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    leg : str, optional
        The leg's name, kept in the record.

    Returns
    -------
    LegSteps

    Examples
    --------
    A leg that swings 1 s of every 4 s:

    >>> import numpy as np
    >>> t = np.arange(0, 16, 0.5)
    >>> steps = leg_steps(np.mod(t, 4) < 1, t, "FL")
    >>> steps.n_steps, steps.period_mean, steps.swing_mean, steps.duty_factor
    (3, 4.0, 1.0, 0.75)
    """
    s = np.asarray(swing_leg, dtype=bool)
    on = rising_edges(s)
    period_mean, period_std = nan_stats(np.diff(t[on]))
    sw0, sw1 = complete_intervals(s)
    st0, st1 = complete_intervals(~s)
    swing_mean, swing_std = nan_stats(t[sw1] - t[sw0])
    stance_mean, stance_std = nan_stats(t[st1] - t[st0])
    if on.size >= 2:
        stance_cum = np.concatenate(([0], np.cumsum(~s)))
        duty = float(np.mean((stance_cum[on[1:]] - stance_cum[on[:-1]]) / np.diff(on)))
    else:
        duty = float("nan")
    return LegSteps(
        leg=leg,
        n_steps=int(on.size),
        period_mean=period_mean,
        period_std=period_std,
        swing_mean=swing_mean,
        swing_std=swing_std,
        stance_mean=stance_mean,
        stance_std=stance_std,
        duty_factor=duty,
    )


def swing_count_fractions(swing: np.ndarray) -> np.ndarray:
    """Fraction of samples with exactly 0, 1, …, n_legs legs in swing.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)

    Returns
    -------
    numpy.ndarray, shape (n_legs + 1,)

    Examples
    --------
    >>> import numpy as np
    >>> swing_count_fractions(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], bool))
    array([0.25, 0.5 , 0.25])
    """
    counts = np.asarray(swing, dtype=bool).sum(axis=1)
    return np.bincount(counts, minlength=swing.shape[1] + 1) / max(counts.size, 1)


def co_swing(a: np.ndarray, b: np.ndarray) -> float:
    """Shared swing time of two signals relative to the shorter one's swing time.

    Parameters
    ----------
    a, b : numpy.ndarray of bool, shape (T,)

    Returns
    -------
    float
        0 … 1; NaN when one of them never swings.

    Examples
    --------
    >>> import numpy as np
    >>> co_swing(np.array([1, 1, 1, 0], bool), np.array([0, 1, 0, 0], bool))
    1.0
    """
    a = np.asarray(a, dtype=bool)
    b = np.asarray(b, dtype=bool)
    denom = min(int(a.sum()), int(b.sum()))
    return float((a & b).sum() / denom) if denom else float("nan")


def overlap_fraction(leg: np.ndarray, others: Sequence[np.ndarray]) -> float:
    """Fraction of a leg's complete swings that overlap, for at least one sample, each of the other signals.

    Parameters
    ----------
    leg : numpy.ndarray of bool, shape (T,)
        The leg's swing state.
    others : sequence of numpy.ndarray of bool
        The swing states it should overlap.

    Returns
    -------
    float
        0 … 1; NaN when the leg has no complete swing.

    Examples
    --------
    >>> import numpy as np
    >>> leg = np.array([0, 1, 1, 0, 1, 0], bool)
    >>> overlap_fraction(leg, [np.array([0, 0, 1, 0, 0, 0], bool)])
    0.5
    """
    starts, ends = complete_intervals(leg)
    if starts.size == 0:
        return float("nan")
    hit = np.ones(starts.size, dtype=bool)
    for other in others:
        cum = np.concatenate(([0], np.cumsum(np.asarray(other, dtype=bool))))
        hit &= (cum[ends] - cum[starts]) > 0
    return float(hit.mean())


def group_synchrony(swing: np.ndarray, members: Sequence[int]) -> float:
    """Fraction of all members' swings that overlap the swings of every other member.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
    members : sequence of int
        Columns of the group (e.g. a tripod triplet).

    Returns
    -------
    float
        The members' :func:`overlap_fraction`, weighted by their numbers of swings; NaN when no
        member has a complete swing.
    """
    scores = []
    for m in members:
        others = [swing[:, o] for o in members if o != m]
        starts, _ = complete_intervals(swing[:, m])
        if starts.size:
            scores.append((overlap_fraction(swing[:, m], others), starts.size))
    if not scores:
        return float("nan")
    values, weights = zip(*scores, strict=True)
    return float(np.average(values, weights=weights))


def _indices(legs: Sequence[str], group: Sequence[str]) -> list[int] | None:
    try:
        return [list(legs).index(g) for g in group]
    except ValueError:
        return None


def _worst(values: Sequence[float]) -> float:
    """Smallest score; NaN if any group could not be scored (a silent leg is no sync)."""
    arr = np.asarray(values, dtype=float)
    return float(arr.min()) if arr.size and np.all(np.isfinite(arr)) else float("nan")


def _ge(value: float, bound: float) -> bool:
    return bool(np.isfinite(value) and value >= bound)


def classify_gait(
    swing: np.ndarray,
    topology: Topology,
    tolerances: GaitTolerances = DEFAULT_GAIT_TOLERANCES,
) -> GaitClass:
    """Classify a windowed swing pattern as tripod, tetrapod, pentapod or other.

    The tests, in this order (module docstring): fewer than ``min_steps`` steps of a leg →
    ``other``; at most three legs in swing (within ``max_outside_fraction``), the topology's
    triplets synchronous and alternating → ``tripod``; at most two in swing and the diagonal
    pairs of one tetrapod version synchronous → ``tetrapod``; at most one in swing →
    ``pentapod``; else ``other``.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
        Swing state in the analysis window.
    topology : Topology
        The run's legs, sides and segments; triplets and tetrapod versions come from it.
    tolerances : GaitTolerances, optional

    Returns
    -------
    GaitClass
        The class and its evidence.

    Notes
    -----
    Assumed, not checked: the window holds steady walking (the analysis window skips the start
    transient, :mod:`analysis.window`); a pattern that changes inside the window is classified as
    a whole.

    Examples
    --------
    >>> from analysis.run_dir import load_run
    >>> run = load_run("tests/data/walk_small")
    >>> classify_gait(run.get("swing"), run.topology).name  # 3 s: no leg steps twice
    'other'
    """
    legs = topology.legs
    triplets = topology.tripod_triplets()
    versions_of = topology.tetrapod_versions()
    pairings = [pairs for pairs, _ in versions_of.values()]
    outer_pairs = [outer for _, outer in versions_of.values()]
    swing = np.asarray(swing, dtype=bool)
    tol = tolerances
    counts = swing.sum(axis=1)
    steps = np.array([rising_edges(swing[:, i]).size for i in range(swing.shape[1])])
    evidence: dict[str, float] = {
        "frac_gt3_swing": float(np.mean(counts > 3)),
        "frac_gt2_swing": float(np.mean(counts > 2)),
        "frac_gt1_swing": float(np.mean(counts > 1)),
        "min_steps": int(steps.min()) if steps.size else 0,
    }
    tri = [_indices(legs, g) for g in triplets]
    if len(tri) == 2 and all(i is not None for i in tri):
        a, b = (swing[:, i].any(axis=1) for i in tri)
        evidence["triplet_synchrony"] = _worst([group_synchrony(swing, i) for i in tri])
        evidence["triplet_co_swing"] = co_swing(a, b)
    versions = []
    for pairing, outer in zip(pairings, outer_pairs, strict=True):
        idx = [_indices(legs, p) for p in pairing]
        outer_idx = _indices(legs, outer)
        if all(i is not None for i in idx) and outer_idx is not None:
            versions.append((_worst([group_synchrony(swing, i) for i in idx]), group_synchrony(swing, outer_idx)))
    scored = [v for v in versions if np.isfinite(v[0])]
    if scored:
        best = max(scored, key=lambda v: v[0])
        evidence["pair_synchrony"] = best[0]
        evidence["outer_pair_synchrony"] = best[1]
    elif versions:
        evidence["pair_synchrony"] = float("nan")

    if evidence["min_steps"] < tol.min_steps:
        return GaitClass("other", evidence)
    if (
        evidence["frac_gt3_swing"] <= tol.max_outside_fraction
        and _ge(evidence.get("triplet_synchrony", float("nan")), tol.min_group_synchrony)
        and evidence.get("triplet_co_swing", float("nan")) <= tol.max_cross_co_swing
    ):
        return GaitClass("tripod", evidence)
    if evidence["frac_gt2_swing"] <= tol.max_outside_fraction and _ge(
        evidence.get("pair_synchrony", float("nan")), tol.min_group_synchrony
    ):
        return GaitClass("tetrapod", evidence)
    if evidence["frac_gt1_swing"] <= tol.max_outside_fraction:
        return GaitClass("pentapod", evidence)
    return GaitClass("other", evidence)


def ground_class(swing: np.ndarray, tolerances: GaitTolerances = DEFAULT_GAIT_TOLERANCES) -> str:
    """The traditional class by legs on the ground alone, without a coordination test.

    ``pentapod`` when at most one leg swings (five on the ground), ``tetrapod`` at most two,
    ``tripod`` at most three, each allowing ``max_outside_fraction`` of the time outside;
    ``other`` otherwise or when a leg makes fewer than ``min_steps`` steps.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
    tolerances : GaitTolerances, optional

    Returns
    -------
    str

    Examples
    --------
    Six legs stepping one after another, each swinging a sixth of the cycle:

    >>> import numpy as np
    >>> t = np.arange(0.5, 12.5, 0.1)
    >>> wave = np.column_stack([np.mod(t - k, 6) < 0.9 for k in range(6)])
    >>> ground_class(wave)
    'pentapod'
    """
    swing = np.asarray(swing, dtype=bool)
    steps = [rising_edges(swing[:, i]).size for i in range(swing.shape[1])]
    if not steps or min(steps) < tolerances.min_steps:
        return "other"
    counts = swing.sum(axis=1)
    for name, limit in (("pentapod", 1), ("tetrapod", 2), ("tripod", 3)):
        if np.mean(counts > limit) <= tolerances.max_outside_fraction:
            return name
    return "other"


def pair_phases(
    onsets: Sequence[np.ndarray],
    legs: Sequence[str],
    pairs: Sequence[tuple[str, str]],
) -> dict[str, PhaseStat]:
    """Phase of each ``leg`` relative to its ``reference``, keyed ``"leg/reference"``.

    Parameters
    ----------
    onsets : sequence of numpy.ndarray
        Swing-onset times per leg, in the order of ``legs`` (:func:`swing_onsets`).
    legs : sequence of str
    pairs : sequence of (leg, reference)
        Pairs with a leg not in ``legs`` are skipped.

    Returns
    -------
    dict of str to PhaseStat

    Examples
    --------
    >>> import numpy as np
    >>> onsets = [np.arange(0.0, 8, 2), np.arange(1.0, 8, 2)]
    >>> pair_phases(onsets, ["FL", "FR"], [("FR", "FL")])["FR/FL"].mean
    0.5
    """
    out: dict[str, PhaseStat] = {}
    names = list(legs)
    for leg, ref in pairs:
        if leg in names and ref in names:
            out[f"{leg}/{ref}"] = relative_phase(onsets[names.index(ref)], onsets[names.index(leg)])
    return out


def lag_3l1(
    onsets: Sequence[np.ndarray],
    legs: Sequence[str],
    sides: dict[str, tuple[str, str]],
) -> dict[str, float]:
    """Mean time from each hind-leg swing onset to the next ipsilateral front-leg swing onset (3L1, Fig 5).

    "Next" includes a simultaneous onset (lag 0), as in an ideal tripod.

    Parameters
    ----------
    onsets : sequence of numpy.ndarray
        Swing-onset times per leg, in the order of ``legs``.
    legs : sequence of str
    sides : dict of str to (str, str)
        Side name to its (hind, front) legs (:meth:`Topology.hind_front`).

    Returns
    -------
    dict of str to float
        Per side the mean lag (s), and ``mean`` over the sides that stepped.

    Examples
    --------
    >>> import numpy as np
    >>> onsets = [np.array([0.0, 4.0]), np.array([1.5, 5.5])]
    >>> lag_3l1(onsets, ["HL", "FL"], {"left": ("HL", "FL")})
    {'left': 1.5, 'mean': 1.5}
    """
    names = list(legs)
    out: dict[str, float] = {}
    for side, (hind, front) in sides.items():
        if hind in names and front in names:
            lags = lags_to_next(onsets[names.index(hind)], onsets[names.index(front)])
            out[side] = nan_stats(lags)[0]
    finite = [v for v in out.values() if np.isfinite(v)]
    out["mean"] = float(np.mean(finite)) if finite else float("nan")
    return out


def gait_metrics(
    swing: np.ndarray,
    t: np.ndarray,
    topology: Topology,
    tolerances: GaitTolerances = DEFAULT_GAIT_TOLERANCES,
    reference: str | None = None,
) -> dict[str, object]:
    """All swing-derived metrics of one window, as plain JSON-friendly values (the ``gait`` section of summary.json).

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
        Swing state in the analysis window.
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    topology : Topology
        Legs, sides, segments and relations of the run (from its manifest).
    tolerances : GaitTolerances, optional
        For the gait classes.
    reference : str, optional
        The leg that every leg's phase is relative to (default: the first leg).

    Returns
    -------
    dict
        ``legs`` (per leg :class:`LegSteps` as a dict), ``swing_count_fractions``, ``gait_class``,
        ``ground_class``, ``gait_evidence``, ``tolerances``, ``reference_leg``, ``phase`` (swing-onset
        phase of every leg relative to the reference), ``contralateral_phase`` (the second side's
        leg relative to the first side's, keyed ``"FR/FL"``), ``ipsilateral_phase`` (each leg
        relative to its anterior neighbour), ``phase_concentration``, ``lag_3L1``. docs/analysis.md
        describes every key.

    Examples
    --------
    >>> from analysis.run_dir import load_run
    >>> run = load_run("tests/data/walk_small")
    >>> metrics = gait_metrics(run.get("swing"), run.t, run.topology)
    >>> metrics["reference_leg"], sorted(metrics["contralateral_phase"])
    ('FL', ['FR/FL', 'HR/HL', 'MR/ML'])
    """
    legs = topology.legs
    reference = legs[0] if reference is None else reference
    swing = np.asarray(swing, dtype=bool)
    onsets = swing_onsets(swing, t)
    gait = classify_gait(swing, topology, tolerances)
    contra = pair_phases(onsets, legs, [(b, a) for a, b in topology.contralateral_pairs()])
    ipsi = pair_phases(onsets, legs, [(post, ant) for ant, post in topology.ipsilateral_pairs()])
    per_leg = pair_phases(onsets, legs, [(leg, reference) for leg in legs])
    return {
        "legs": {leg: leg_steps(swing[:, i], t, leg).to_dict() for i, leg in enumerate(legs)},
        "swing_count_fractions": swing_count_fractions(swing).tolist(),
        "gait_class": gait.name,
        "ground_class": ground_class(swing, tolerances),
        "gait_evidence": gait.evidence,
        "tolerances": asdict(tolerances),
        "reference_leg": reference,
        "phase": {k.split("/")[0]: v.mean for k, v in per_leg.items()},
        "contralateral_phase": {k: v.mean for k, v in contra.items()},
        "ipsilateral_phase": {k: v.mean for k, v in ipsi.items()},
        "phase_concentration": {k: v.concentration for k, v in {**contra, **ipsi}.items()},
        "lag_3L1": lag_3l1(onsets, legs, topology.hind_front()),
    }
