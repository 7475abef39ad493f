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
    """Sample indices where ``active`` switches on.

    Parameters
    ----------
    active : array_like of bool, shape (T,)
        An activity signal (a leg in swing, a motor neuron above threshold).

    Returns
    -------
    numpy.ndarray of int
        The indices ``i`` with ``active[i]`` true and ``active[i - 1]`` false. Sample 0 is never
        an onset: a signal that starts active began before the window.

    Examples
    --------
    >>> rising_edges([True, False, True, True, False, True])
    array([2, 5])
    """
    a = np.asarray(active, dtype=bool)
    return np.flatnonzero(a[1:] & ~a[:-1]) + 1


def all_intervals(active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of every burst, including those cut off at either end.

    Parameters
    ----------
    active : array_like of bool, shape (T,)
        An activity signal.

    Returns
    -------
    starts, ends : numpy.ndarray of int
        ``active[starts[k]:ends[k]]`` is the k-th burst.

    See Also
    --------
    complete_intervals : only the bursts whose both edges lie inside the signal.

    Examples
    --------
    >>> all_intervals([True, False, True, True, False])
    (array([0, 2]), array([1, 4]))
    """
    a = np.asarray(active, dtype=bool)
    padded = np.concatenate(([False], a, [False])).astype(np.int8)
    d = np.diff(padded)
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def complete_intervals(active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (exclusive) indices of the bursts whose onset and offset both lie inside the signal.

    Durations come only from these: a burst cut off by the window's edge would bias them low.

    Parameters
    ----------
    active : array_like of bool, shape (T,)
        An activity signal.

    Returns
    -------
    starts, ends : numpy.ndarray of int
        As :func:`all_intervals`, without a burst active at the first or the last sample.

    Examples
    --------
    >>> complete_intervals([True, False, True, True, False, True])
    (array([2]), array([4]))
    """
    a = np.asarray(active, dtype=bool)
    starts, ends = all_intervals(a)
    keep = (starts > 0) & (ends < a.size)
    return starts[keep], ends[keep]


def clean_activity(active: np.ndarray, min_gap: int = 0, min_duration: int = 0) -> np.ndarray:
    """Merge bursts separated by fewer than ``min_gap`` samples, then drop bursts shorter than ``min_duration``.

    Suppresses threshold chatter: a motor neuron crossing its threshold several times within one
    burst counts as one burst.

    Parameters
    ----------
    active : array_like of bool, shape (T,)
        An activity signal.
    min_gap : int, optional
        Gaps shorter than this (samples) are closed; 0 closes none.
    min_duration : int, optional
        Bursts shorter than this (samples) after merging are removed; 0 removes none.

    Returns
    -------
    numpy.ndarray of bool, shape (T,)
        The cleaned copy (the input is not changed).

    Examples
    --------
    >>> clean_activity([1, 1, 0, 1, 0, 0, 0, 1, 0], min_gap=2, min_duration=2).astype(int)
    array([1, 1, 1, 1, 0, 0, 0, 0, 0])
    """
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
    """Circular mean of per-cycle phases, its concentration and the number of cycles.

    Attributes
    ----------
    mean : float
        Mean phase in [0, 1) (NaN without cycles); 0 and 1 are the same phase.
    concentration : float
        Resultant length 0 … 1: 1 when every cycle has the same phase, near 0 when the phases
        spread over the whole cycle (a drifting pair).
    n : int
        Number of cycles that contributed a phase.
    """

    mean: float
    concentration: float
    n: int


def circular_mean(phases: np.ndarray) -> tuple[float, float]:
    """Mean phase in [0, 1) and resultant length of phases on the unit circle.

    Parameters
    ----------
    phases : array_like of float
        Phases in cycles; non-finite values are ignored.

    Returns
    -------
    mean : float
        The circular mean in [0, 1); values within 1e-9 of 1 are reported as 0. NaN when no
        phase is finite.
    concentration : float
        The resultant length (0 … 1); NaN when no phase is finite.

    Examples
    --------
    Phases wrap, so 0.98 and 0.02 average to 0, not to 0.5:

    >>> mean, concentration = circular_mean([0.98, 0.02])
    >>> round(mean, 6), round(concentration, 3)
    (0.0, 0.992)
    >>> circular_mean([0.0, 0.5])[1] < 1e-12  # opposite phases cancel
    True
    """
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
    """Shortest distance between phases on the unit circle.

    Parameters
    ----------
    a, b : float or array_like
        Phases in cycles (broadcast against each other).

    Returns
    -------
    numpy.ndarray
        Distances in 0 … 0.5.

    Examples
    --------
    >>> round(float(circular_distance(0.95, 0.05)), 6)
    0.1
    >>> circular_distance([0.0, 0.25], 0.5)
    array([0.5 , 0.25])
    """
    d = np.mod(np.asarray(a, dtype=float) - np.asarray(b, dtype=float), 1.0)
    return np.minimum(d, 1.0 - d)


def cycle_phase_series(ref_onsets: np.ndarray, other_onsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per reference cycle, its start time and the phase of the other signal's first onset in it.

    A reference cycle runs from one reference onset to the next; its phase is (first other onset
    in the cycle − cycle start) / cycle length. Cycles without an onset of the other signal give
    no phase.

    Parameters
    ----------
    ref_onsets : array_like of float
        Onset times of the reference signal (s), increasing.
    other_onsets : array_like of float
        Onset times of the other signal (s), increasing.

    Returns
    -------
    starts : numpy.ndarray
        Start times of the cycles that have a phase.
    phases : numpy.ndarray
        Their phases in [0, 1).

    Examples
    --------
    >>> cycle_phase_series([0.0, 1.0, 2.0, 3.0], [0.25, 1.3, 2.9])
    (array([0., 1., 2.]), array([0.25, 0.3 , 0.9 ]))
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
    """The phases of :func:`cycle_phase_series`, one per reference cycle with an onset of the other signal.

    Parameters
    ----------
    ref_onsets, other_onsets : array_like of float
        Onset times (s) of the reference and of the other signal.

    Returns
    -------
    numpy.ndarray
        Phases in [0, 1).

    Examples
    --------
    >>> cycle_phases([0.0, 2.0, 4.0], [1.0, 3.0])
    array([0.5, 0.5])
    """
    return cycle_phase_series(ref_onsets, other_onsets)[1]


def relative_phase(ref_onsets: np.ndarray, other_onsets: np.ndarray) -> PhaseStat:
    """Phase of ``other`` relative to ``ref``: the circular mean of its per-cycle onset lag / reference period.

    Parameters
    ----------
    ref_onsets : array_like of float
        Onset times of the reference (s); its successive onsets delimit the cycles.
    other_onsets : array_like of float
        Onset times of the other signal (s).

    Returns
    -------
    PhaseStat
        Mean phase in [0, 1), concentration and number of cycles.

    Notes
    -----
    The phase of a leg relative to its contralateral partner is 0.5 in a tripod; in the paper's
    tetrapod it differs from 0.5 (Schilling & Cruse 2020, Fig 4).

    Examples
    --------
    >>> stat = relative_phase([0.0, 1.0, 2.0, 3.0], [0.5, 1.5, 2.5])
    >>> stat.mean, round(stat.concentration, 6), stat.n
    (0.5, 1.0, 3)
    """
    phases = cycle_phases(ref_onsets, other_onsets)
    mean, conc = circular_mean(phases)
    return PhaseStat(mean=mean, concentration=conc, n=int(phases.size))


def lags_to_next(from_onsets: np.ndarray, to_onsets: np.ndarray) -> np.ndarray:
    """For each ``from`` onset, the time until the first ``to`` onset at or after it.

    Parameters
    ----------
    from_onsets, to_onsets : array_like of float
        Onset times (s), increasing.

    Returns
    -------
    numpy.ndarray
        One lag (s) per ``from`` onset that has a later ``to`` onset.

    Examples
    --------
    The lag 3L1 of Fig 5 is the time from a hind leg's swing onset to the next swing onset of
    the ipsilateral front leg:

    >>> lags_to_next([0.0, 2.0, 4.0], [1.5, 3.0])
    array([1.5, 1. ])
    """
    f = np.asarray(from_onsets, dtype=float)
    o = np.asarray(to_onsets, dtype=float)
    if f.size == 0 or o.size == 0:
        return np.empty(0)
    idx = np.searchsorted(o, f, side="left")
    ok = idx < o.size
    return o[idx[ok]] - f[ok]


def nan_stats(values: np.ndarray) -> tuple[float, float]:
    """Mean and population standard deviation, both NaN for empty input (without a RuntimeWarning).

    Parameters
    ----------
    values : array_like of float
        The sample.

    Returns
    -------
    mean, std : float

    Examples
    --------
    >>> nan_stats([1.0, 3.0])
    (2.0, 1.0)
    >>> nan_stats([])
    (nan, nan)
    """
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std())
