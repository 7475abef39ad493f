"""Coordination checks behind the paper's figure claims, computed from swing or burst patterns.

Each function answers one question a figure legend or the Results text asks of a pattern —
whether swings run hind → middle → front,
whether bursting legs keep in phase with a reference at its period, how a walked path curves.
They take legs, pairs and chains as arguments (the run's topology), never a leg table of their
own, so they are testable on synthetic patterns whose answer is known.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .events import circular_distance, relative_phase, rising_edges

__all__ = [
    "CircleFit",
    "LockStat",
    "bursts_per_cycle",
    "fit_circle",
    "heading_crossing_time",
    "increasing",
    "lock_to_reference",
    "sequence_span",
    "spearman",
    "stance_onsets",
]


def sequence_span(onsets: Sequence[np.ndarray]) -> float:
    """Cycles spanned by going once along a chain of legs, each to the next one's swing onset.

    Each link contributes the mean phase of the next leg relative to the current one (0 … 1). If
    the swings run in the chain's order (e.g. hind, middle, front), one pass stays within one
    cycle of the first leg: span ≤ 1 (an ideal tripod gives exactly 1, the reverse metachronal
    wave of a tetrapod 4/3).

    Parameters
    ----------
    onsets : sequence of numpy.ndarray
        Swing-onset times (s) of the chain's legs, in the claimed order.

    Returns
    -------
    float
        The span in cycles; NaN when a link has no measurable phase.

    Examples
    --------
    A wave hind → middle → front, each leg a third of a cycle after the previous one:

    >>> import numpy as np
    >>> hind = np.arange(0.0, 10.0, 1.0)
    >>> round(sequence_span([hind, hind + 1 / 3, hind + 2 / 3]), 6)
    0.666667
    """
    total = 0.0
    for ref, other in zip(onsets[:-1], onsets[1:], strict=True):
        phase = relative_phase(np.asarray(ref), np.asarray(other)).mean
        if not np.isfinite(phase):
            return float("nan")
        total += phase
    return float(total)


@dataclass(frozen=True)
class LockStat:
    """A leg's bursts against a reference: phase, its concentration, period ratio and cycle count.

    Attributes
    ----------
    phase : float
        Circular mean phase (cycles, [0, 1)) of the leg's onsets in the reference cycles.
    concentration : float
        Resultant length of those phases (0 … 1).
    period_ratio : float
        The leg's mean onset interval / the reference's (NaN with fewer than two onsets).
    n : int
        Reference cycles that contributed a phase.

    Examples
    --------
    >>> LockStat(phase=0.02, concentration=0.95, period_ratio=1.01, n=8).in_phase(0.1, 0.05)
    True
    """

    phase: float
    concentration: float
    period_ratio: float
    n: int

    def in_phase(self, tolerance: float, period_tolerance: float, min_concentration: float = 0.8) -> bool:
        """Locked (concentrated, same period within ``period_tolerance``) and near phase 0."""
        values = (self.phase, self.concentration, self.period_ratio)
        if not all(np.isfinite(values)):
            return False
        return bool(circular_distance(self.phase, 0.0) <= tolerance and self.concentration >= min_concentration
                    and abs(self.period_ratio - 1.0) <= period_tolerance)


def lock_to_reference(ref_onsets: np.ndarray, onsets: np.ndarray) -> LockStat:
    """Phase of ``onsets`` relative to ``ref_onsets``, its concentration and the ratio of the mean periods.

    Parameters
    ----------
    ref_onsets : array_like of float
        Reference onset times (s), e.g. the stance onsets of a walking leg.
    onsets : array_like of float
        Burst onset times (s) of the leg tested.

    Returns
    -------
    LockStat

    Examples
    --------
    >>> import numpy as np
    >>> ref = np.arange(0.0, 10.0, 2.0)
    >>> stat = lock_to_reference(ref, ref + 0.2)
    >>> round(stat.phase, 6), round(stat.period_ratio, 6), stat.n
    (0.1, 1.0, 4)
    """
    ref = np.asarray(ref_onsets, dtype=float)
    other = np.asarray(onsets, dtype=float)
    stat = relative_phase(ref, other)
    ratio = float("nan")
    if ref.size >= 2 and other.size >= 2:
        ratio = float(np.mean(np.diff(other)) / np.mean(np.diff(ref)))
    return LockStat(phase=stat.mean, concentration=stat.concentration, period_ratio=ratio, n=stat.n)


def stance_onsets(swing_leg: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Times at which a leg ends its swing (touch-down, the start of stance).

    Parameters
    ----------
    swing_leg : array_like of bool, shape (T,)
        The leg's swing signal.
    t : array_like of float, shape (T,)
        Sample times (s).

    Returns
    -------
    numpy.ndarray
        The times of the samples where swing switches off.

    Examples
    --------
    >>> stance_onsets([True, True, False, False, True, False], [0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    array([0.2, 0.5])
    """
    return np.asarray(t)[rising_edges(~np.asarray(swing_leg, dtype=bool))]


def bursts_per_cycle(ref_onsets: np.ndarray, active: np.ndarray, t: np.ndarray) -> float:
    """Mean number of burst onsets of ``active`` per complete cycle of the reference.

    Parameters
    ----------
    ref_onsets : array_like of float
        Reference onset times (s); the cycles run between successive onsets.
    active : array_like of bool, shape (T,)
        The burst signal.
    t : array_like of float, shape (T,)
        Sample times (s).

    Returns
    -------
    float
        Onsets inside ``[ref_onsets[0], ref_onsets[-1])`` divided by the number of cycles; NaN
        with fewer than two reference onsets.

    Examples
    --------
    Two bursts in each of two cycles (a standing leg with two maxima per step, Fig 10B):

    >>> import numpy as np
    >>> t = np.arange(8) * 1.0
    >>> bursts_per_cycle([0.0, 4.0, 8.0], np.array([0, 1, 0, 1, 0, 1, 0, 1], bool), t)
    2.0
    """
    ref = np.asarray(ref_onsets, dtype=float)
    if ref.size < 2:
        return float("nan")
    onsets = np.asarray(t)[rising_edges(np.asarray(active, dtype=bool))]
    inside = (onsets >= ref[0]) & (onsets < ref[-1])
    return float(inside.sum() / (ref.size - 1))


@dataclass(frozen=True)
class CircleFit:
    """Least-squares circle through planar points.

    Attributes
    ----------
    cx, cy : float
        Centre (m).
    radius : float
        Radius (m); NaN for fewer than three points.
    rms : float
        Root-mean-square distance of the points from the circle (m).
    """

    cx: float
    cy: float
    radius: float
    rms: float


def fit_circle(xy: np.ndarray) -> CircleFit:
    """Algebraic (Kåsa) circle fit of planar points.

    Parameters
    ----------
    xy : array_like, shape (N, 2)
        Points (m), e.g. the body path of a curve walk seen from above.

    Returns
    -------
    CircleFit
        NaN fields for fewer than three points.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.linspace(0, np.pi, 20)
    >>> fit = fit_circle(np.column_stack([1 + 2 * np.cos(a), 3 + 2 * np.sin(a)]))
    >>> round(fit.cx, 6), round(fit.cy, 6), round(fit.radius, 6)
    (1.0, 3.0, 2.0)
    """
    pts = np.asarray(xy, dtype=float)
    if pts.shape[0] < 3:
        return CircleFit(float("nan"), float("nan"), float("nan"), float("nan"))
    x, y = pts[:, 0], pts[:, 1]
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x**2 + y**2
    (c0, c1, c2), *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = c0 / 2.0, c1 / 2.0
    radius = float(np.sqrt(max(c2 + cx**2 + cy**2, 0.0)))
    rms = float(np.sqrt(np.mean((np.hypot(x - cx, y - cy) - radius) ** 2)))
    return CircleFit(float(cx), float(cy), radius, rms)


def heading_crossing_time(t: np.ndarray, yaw: np.ndarray, angle: float) -> float:
    """First time the unwrapped heading has turned by ``angle`` (either way) from its first value.

    Parameters
    ----------
    t : array_like of float, shape (T,)
        Sample times (s).
    yaw : array_like of float, shape (T,)
        Heading (rad); wraps at ±π are unwrapped.
    angle : float
        The turn (rad); its sign is ignored.

    Returns
    -------
    float
        The time (s), NaN if the heading never turns that far.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(5.0)
    >>> heading_crossing_time(t, np.deg2rad([0, 20, 50, 95, 120]), np.deg2rad(90))
    3.0
    """
    turned = np.abs(np.unwrap(np.asarray(yaw, dtype=float)) - float(yaw[0]))
    hits = np.flatnonzero(turned >= abs(angle))
    return float(np.asarray(t)[hits[0]]) if hits.size else float("nan")


def spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman rank correlation of ``x`` and ``y`` (ties get their mean rank).

    Parameters
    ----------
    x, y : sequence of float
        Paired values; pairs with a non-finite value are dropped.

    Returns
    -------
    float
        The correlation; NaN with fewer than three pairs or when one side is constant.

    Examples
    --------
    >>> spearman([1, 2, 3, 4], [10, 20, 25, 40]), spearman([1, 2, 3], [3, 2, 1])
    (1.0, -1.0)
    """
    a = np.asarray(x, dtype=float)
    b = np.asarray(y, dtype=float)
    keep = np.isfinite(a) & np.isfinite(b)
    a, b = a[keep], b[keep]
    if a.size < 3:
        return float("nan")
    ra, rb = _ranks(a), _ranks(b)
    if np.std(ra) == 0 or np.std(rb) == 0:
        return float("nan")
    return float(np.corrcoef(ra, rb)[0, 1])


def _ranks(values: np.ndarray) -> np.ndarray:
    order = np.argsort(values, kind="stable")
    ranks = np.empty(values.size)
    ranks[order] = np.arange(values.size, dtype=float)
    for v in np.unique(values):
        same = values == v
        ranks[same] = ranks[same].mean()
    return ranks


def increasing(values: Sequence[float], rel_tolerance: float = 0.0) -> bool:
    """Whether every value exceeds its predecessor (by more than ``-rel_tolerance`` × the predecessor).

    Parameters
    ----------
    values : sequence of float
        E.g. walking speeds in the order of increasing velocity input.
    rel_tolerance : float, optional
        Relative dip allowed between neighbours (0: strictly increasing).

    Returns
    -------
    bool
        False for fewer than two values or a non-finite value.

    Examples
    --------
    >>> increasing([1.0, 2.0, 3.0]), increasing([1.0, 0.99, 2.0]), increasing([1.0, 0.99, 2.0], 0.02)
    (True, False, True)
    """
    v = np.asarray(values, dtype=float)
    if v.size < 2 or not np.all(np.isfinite(v)):
        return False
    return bool(np.all(v[1:] > v[:-1] * (1.0 - rel_tolerance)))
