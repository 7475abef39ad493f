"""Event primitives shared by gait and motor-burst analysis.

Both swing phases and motor-neuron bursts are boolean "active" signals; all
metrics are built from their onsets, offsets and the relative timing of onsets
between two signals.  Only *complete* intervals (both edges observed inside
the analysed window) enter durations, because a cut-off interval would bias
them low.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "PhaseStat", "all_intervals", "circular_distance", "circular_mean", "clean_activity", "complete_intervals",
    "cycle_phase_series", "cycle_phases", "lags_to_next", "nan_stats", "relative_phase", "rising_edges",
]

#: Phases this close to 1 are reported as 0 so that "in phase" is never 0.99999.
_PHASE_WRAP_EPS = 1e-9


def rising_edges(active: np.ndarray) -> np.ndarray:
    """Sample indices where ``active`` switches on (sample 0 is never an onset)."""
    a = np.asarray(active, dtype=bool)
    return np.flatnonzero(a[1:] & ~a[:-1]) + 1


def all_intervals(active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of every burst, including cut-off ones."""
    a = np.asarray(active, dtype=bool)
    padded = np.concatenate(([False], a, [False])).astype(np.int8)
    d = np.diff(padded)
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def complete_intervals(active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start/end indices of bursts whose onset and offset both lie inside the signal."""
    a = np.asarray(active, dtype=bool)
    starts, ends = all_intervals(a)
    keep = (starts > 0) & (ends < a.size)
    return starts[keep], ends[keep]


def clean_activity(active: np.ndarray, min_gap: int = 0, min_duration: int = 0) -> np.ndarray:
    """Merge bursts separated by fewer than ``min_gap`` samples, then drop
    bursts shorter than ``min_duration`` samples — suppresses threshold chatter."""
    a = np.asarray(active, dtype=bool).copy()
    if min_gap > 0:
        starts, ends = all_intervals(a)
        gaps = starts[1:] - ends[:-1]
        for s, e in zip(ends[:-1][gaps < min_gap], starts[1:][gaps < min_gap], strict=True):
            a[s:e] = True
    if min_duration > 0:
        starts, ends = all_intervals(a)
        for s, e in zip(starts, ends, strict=True):
            if e - s < min_duration:
                a[s:e] = False
    return a


@dataclass(frozen=True)
class PhaseStat:
    """Circular mean of per-cycle phases, its concentration (0…1) and cycle count."""

    mean: float
    concentration: float
    n: int


def circular_mean(phases: np.ndarray) -> tuple[float, float]:
    """Mean phase in [0, 1) and resultant length; phases wrap, so 0.98 and 0.02 average to 0."""
    p = np.asarray(phases, dtype=float)
    p = p[np.isfinite(p)]
    if p.size == 0:
        return float("nan"), float("nan")
    z = np.exp(2j * np.pi * p).mean()
    mean = float(np.mod(np.angle(z) / (2 * np.pi), 1.0))
    if mean > 1.0 - _PHASE_WRAP_EPS or mean < _PHASE_WRAP_EPS:
        mean = 0.0
    return mean, float(abs(z))


def circular_distance(a: float | np.ndarray, b: float | np.ndarray) -> np.ndarray:
    """Shortest distance between phases on the unit circle (0 … 0.5)."""
    d = np.mod(np.asarray(a, dtype=float) - np.asarray(b, dtype=float), 1.0)
    return np.minimum(d, 1.0 - d)


def cycle_phase_series(ref_onsets: np.ndarray, other_onsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per reference cycle: its start time and (first other onset in the cycle − cycle start)
    / cycle length.

    A reference cycle runs from one reference onset to the next; cycles with no
    onset of the other signal yield no phase. Returns (start times, phases).
    """
    r = np.asarray(ref_onsets, dtype=float)
    o = np.asarray(other_onsets, dtype=float)
    if r.size < 2 or o.size == 0:
        return np.empty(0), np.empty(0)
    idx = np.searchsorted(o, r[:-1], side="left")
    inside = idx < o.size
    found = np.full(r.size - 1, np.inf)
    found[inside] = o[idx[inside]]
    valid = found < r[1:]
    start, end = r[:-1][valid], r[1:][valid]
    return start, (found[valid] - start) / (end - start)


def cycle_phases(ref_onsets: np.ndarray, other_onsets: np.ndarray) -> np.ndarray:
    """The phases of :func:`cycle_phase_series` (one per reference cycle with an other onset)."""
    return cycle_phase_series(ref_onsets, other_onsets)[1]


def relative_phase(ref_onsets: np.ndarray, other_onsets: np.ndarray) -> PhaseStat:
    """Phase of ``other`` relative to ``ref``: onset lag / reference period, in [0, 1)."""
    phases = cycle_phases(ref_onsets, other_onsets)
    mean, conc = circular_mean(phases)
    return PhaseStat(mean=mean, concentration=conc, n=int(phases.size))


def lags_to_next(from_onsets: np.ndarray, to_onsets: np.ndarray) -> np.ndarray:
    """For each ``from`` onset, time until the first ``to`` onset at or after it."""
    f = np.asarray(from_onsets, dtype=float)
    o = np.asarray(to_onsets, dtype=float)
    if f.size == 0 or o.size == 0:
        return np.empty(0)
    idx = np.searchsorted(o, f, side="left")
    ok = idx < o.size
    return o[idx[ok]] - f[ok]


def nan_stats(values: np.ndarray) -> tuple[float, float]:
    """Mean and population std, NaN for empty input (no RuntimeWarning noise)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std())
