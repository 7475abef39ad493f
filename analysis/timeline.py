"""Metrics over time: phases per step cycle and the gait class per time window.

The run summary gives one number per run; a report also wants to see how coordination
develops (a pattern that settles after 10 s, a tripod that decays into a tetrapod). These
functions take arrays, leg names and leg pairs, so they know nothing of a particular body.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .events import cycle_phase_series, rising_edges
from .gait import DEFAULT_GAIT_TOLERANCES, GaitTolerances, classify_gait, ground_class
from .topology import Topology

__all__ = ["gait_windows", "pair_phase_series"]


def pair_phase_series(swing: np.ndarray, t: np.ndarray, legs: Sequence[str],
                      pairs: Sequence[tuple[str, str]]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per-cycle phase series of swing onsets for each ``(leg, reference)`` pair present.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
    t : numpy.ndarray, shape (T,)
    legs : sequence of str
    pairs : sequence of (leg, reference)
        Pairs naming a leg the run does not have are skipped.

    Returns
    -------
    dict of str to (numpy.ndarray, numpy.ndarray)
        Keyed ``"leg/reference"``: the cycle start times and phases of
        :func:`analysis.events.cycle_phase_series`.
    """
    swing = np.asarray(swing, dtype=bool)
    names = list(legs)
    onsets = {leg: t[rising_edges(swing[:, i])] for i, leg in enumerate(names)}
    return {f"{leg}/{ref}": cycle_phase_series(onsets[ref], onsets[leg])
            for leg, ref in pairs if leg in onsets and ref in onsets}


def gait_windows(swing: np.ndarray, t: np.ndarray, topology: Topology, window: float = 5.0,
                 t_start: float | None = None,
                 tolerances: GaitTolerances = DEFAULT_GAIT_TOLERANCES) -> list[dict[str, object]]:
    """The gait class and the class by legs on the ground in consecutive windows of ``window`` seconds.

    Parameters
    ----------
    swing : numpy.ndarray of bool, shape (T, n_legs)
    t : numpy.ndarray, shape (T,)
    topology : Topology
        For :func:`analysis.gait.classify_gait`.
    window : float, optional
        Window length (s).
    t_start : float, optional
        Start of the first window (default: the first sample).
    tolerances : GaitTolerances, optional

    Returns
    -------
    list of dict
        One record per window with ``t_start``, ``t_end``, ``gait_class``, ``ground_class`` and
        ``max_in_swing``; a last window shorter than half a window is merged into the one before.

    Raises
    ------
    ValueError
        ``window`` is not positive.
    """
    swing = np.asarray(swing, dtype=bool)
    t = np.asarray(t, dtype=float)
    if window <= 0:
        raise ValueError(f"window must be positive, got {window}")
    if t.size < 2:
        return []
    begin = float(t[0]) if t_start is None else float(t_start)
    end = float(t[-1]) + float(np.median(np.diff(t)))
    edges = list(np.arange(begin, end, window))
    if len(edges) > 1 and end - edges[-1] < window / 2:
        edges.pop()
    edges.append(end)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sl = (t >= lo) & (t < hi)
        part = swing[sl]
        if part.shape[0] < 2:
            continue
        out.append({"t_start": float(lo), "t_end": float(hi),
                    "gait_class": classify_gait(part, topology, tolerances).name,
                    "ground_class": ground_class(part, tolerances),
                    "max_in_swing": int(part.sum(axis=1).max())})
    return out
