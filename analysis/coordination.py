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
    """Cycles spanned by going once along a chain of legs, each to the next one's swing.

    ``onsets`` are the swing-onset times of the chain's legs in the claimed order (e.g. hind,
    middle, front). Each link contributes the mean phase of the next leg relative to the
    current one (0 … 1); if the swings really run in the chain's order, one pass stays within
    one cycle of the first leg (span ≤ 1; an ideal tripod gives exactly 1, the reverse
    metachronal wave of a tetrapod 4/3). NaN when a link has no measurable phase.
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
    """A leg's bursts against a reference: phase (cycles), its concentration and period ratio."""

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
    """Phase of ``onsets`` relative to ``ref_onsets`` and the ratio of their mean periods."""
    ref = np.asarray(ref_onsets, dtype=float)
    other = np.asarray(onsets, dtype=float)
    stat = relative_phase(ref, other)
    ratio = float("nan")
    if ref.size >= 2 and other.size >= 2:
        ratio = float(np.mean(np.diff(other)) / np.mean(np.diff(ref)))
    return LockStat(phase=stat.mean, concentration=stat.concentration, period_ratio=ratio, n=stat.n)


def stance_onsets(swing_leg: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Times at which a leg ends its swing (touch-down, the start of stance)."""
    return np.asarray(t)[rising_edges(~np.asarray(swing_leg, dtype=bool))]


def bursts_per_cycle(ref_onsets: np.ndarray, active: np.ndarray, t: np.ndarray) -> float:
    """Mean number of burst onsets of ``active`` per complete cycle of the reference."""
    ref = np.asarray(ref_onsets, dtype=float)
    if ref.size < 2:
        return float("nan")
    onsets = np.asarray(t)[rising_edges(np.asarray(active, dtype=bool))]
    inside = (onsets >= ref[0]) & (onsets < ref[-1])
    return float(inside.sum() / (ref.size - 1))


@dataclass(frozen=True)
class CircleFit:
    """Least-squares circle through planar points: centre, radius and rms residual (m)."""

    cx: float
    cy: float
    radius: float
    rms: float


def fit_circle(xy: np.ndarray) -> CircleFit:
    """Algebraic (Kåsa) circle fit of points ``xy`` [N, 2]; NaN radius for fewer than 3 points."""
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
    """First time the unwrapped heading has turned by ``angle`` rad (either way); NaN if never."""
    turned = np.abs(np.unwrap(np.asarray(yaw, dtype=float)) - float(yaw[0]))
    hits = np.flatnonzero(turned >= abs(angle))
    return float(np.asarray(t)[hits[0]]) if hits.size else float("nan")


def spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman rank correlation (ties get their mean rank); NaN with fewer than 3 points."""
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
    """Every value exceeds its predecessor by more than ``-rel_tolerance`` × the predecessor."""
    v = np.asarray(values, dtype=float)
    if v.size < 2 or not np.all(np.isfinite(v)):
        return False
    return bool(np.all(v[1:] > v[:-1] * (1.0 - rel_tolerance)))
