"""When does a walk settle into its pattern?  The phase-locking time of a run.

Each cycle of a reference leg gives the phase of every other leg's first swing onset in that
cycle.  The run's final pattern is the circular mean of those phases over its last part; the
walk has converged from the first cycle after which every cycle stays within ``tolerance`` of
the final pattern for every leg.  A start configuration that leads to the same pattern later
shows a later convergence time; one that never settles has none.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .events import circular_distance, circular_mean, rising_edges

__all__ = ["DEFAULT_FINAL_FRACTION", "DEFAULT_TOLERANCE", "convergence_time"]

#: Largest phase deviation (fraction of a cycle) still counted as the final pattern.
DEFAULT_TOLERANCE = 0.1
#: Share of the reference cycles (the last ones) over which the final pattern is averaged.
DEFAULT_FINAL_FRACTION = 0.33


def _cycle_phase_matrix(onsets: Sequence[np.ndarray], ref: int) -> tuple[np.ndarray, np.ndarray]:
    """Reference cycle starts [K] and phases [K, n_legs] (NaN: no onset in that cycle)."""
    r = np.asarray(onsets[ref], dtype=float)
    k = max(r.size - 1, 0)
    phases = np.full((k, len(onsets)), np.nan)
    for j, other in enumerate(onsets):
        o = np.asarray(other, dtype=float)
        if k == 0 or o.size == 0:
            continue
        idx = np.searchsorted(o, r[:-1], side="left")
        ok = idx < o.size
        found = np.full(k, np.inf)
        found[ok] = o[idx[ok]]
        inside = found < r[1:]
        phases[inside, j] = (found[inside] - r[:-1][inside]) / (r[1:][inside] - r[:-1][inside])
    return r[:-1], phases


def convergence_time(
    swing: np.ndarray,
    t: np.ndarray,
    legs: Sequence[str],
    reference: str,
    tolerance: float = DEFAULT_TOLERANCE,
    final_fraction: float = DEFAULT_FINAL_FRACTION,
    min_final_cycles: int = 3,
) -> dict[str, object]:
    """Time from which every leg's phase stays within ``tolerance`` of the final pattern.

    Parameters
    ----------
    swing
        Whole-run swing state [T, n_legs] (True = swing).
    t
        Time axis [T] (s).
    legs
        Leg names (columns of ``swing``).
    reference
        The leg whose cycles define the phases.
    tolerance
        Largest circular phase deviation counted as converged.
    final_fraction
        The share of the reference cycles, at the end, that defines the final pattern.
    min_final_cycles
        The final pattern uses at least this many cycles; a run needs one more.

    Returns
    -------
    dict
        ``time`` (s, start of the first converged cycle; None when the final cycles themselves
        deviate by more than ``tolerance`` or the run has too few cycles), ``n_cycles``,
        ``final_phase`` (per leg) and ``final_spread`` (the largest deviation of a final cycle
        from the final pattern).
    """
    swing = np.asarray(swing, dtype=bool)
    t = np.asarray(t, dtype=float)
    names = list(legs)
    if reference not in names:
        raise ValueError(f"reference leg {reference!r} not in {names}")
    onsets = [t[rising_edges(swing[:, i])] for i in range(swing.shape[1])]
    starts, phases = _cycle_phase_matrix(onsets, names.index(reference))
    out: dict[str, object] = {"time": None, "n_cycles": int(starts.size), "final_phase": None, "final_spread": None}
    if starts.size == 0:
        return out
    n_final = max(min_final_cycles, int(np.ceil(final_fraction * starts.size)))
    if starts.size < n_final + 1:
        return out
    final = np.arange(starts.size) >= starts.size - n_final
    pattern = np.array([circular_mean(phases[final, j])[0] for j in range(len(names))])
    deviation = circular_distance(phases, pattern[None, :])
    deviation[~np.isfinite(deviation)] = np.inf
    worst = deviation.max(axis=1)
    out["final_phase"] = {leg: float(p) for leg, p in zip(names, pattern, strict=True)}
    out["final_spread"] = float(worst[final].max())
    if out["final_spread"] > tolerance:
        return out
    bad = np.flatnonzero(worst > tolerance)
    first = 0 if bad.size == 0 else int(bad[-1]) + 1
    out["time"] = float(starts[first])
    return out
