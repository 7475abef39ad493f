"""Choice of the analysed time window.

Walking controllers start from an arbitrary posture and need a few steps to
settle, so steady-state metrics skip an initial transient.  The default skips
a quarter of the run but never more than 10 s: long runs lose only the
settling period, short test runs keep three quarters of their data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "AnalysisWindowError", "DEFAULT_MAX_TRANSIENT", "DEFAULT_TRANSIENT_FRACTION", "Window", "analysis_window",
    "default_t_start",
]

#: Fraction of the run skipped by default.
DEFAULT_TRANSIENT_FRACTION = 0.25
#: Upper bound (s) on the default skipped transient.
DEFAULT_MAX_TRANSIENT = 10.0


class AnalysisWindowError(ValueError):
    """The requested analysis window does not fit the run."""


@dataclass(frozen=True)
class Window:
    """Sample range ``[start, stop)`` and its time bounds (first/last sample times)."""

    start: int
    stop: int
    t_start: float
    t_end: float

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


def default_t_start(
    t: np.ndarray,
    fraction: float = DEFAULT_TRANSIENT_FRACTION,
    max_transient: float = DEFAULT_MAX_TRANSIENT,
) -> float:
    """Absolute start time after skipping min(fraction × duration, max_transient)."""
    span = float(t[-1] - t[0]) if t.size else 0.0
    return float(t[0] + min(fraction * span, max_transient)) if t.size else 0.0


def analysis_window(
    t: np.ndarray, t_start: float | None = None, t_end: float | None = None
) -> Window:
    """Window from ``t_start`` (absolute s; default: see module doc) to ``t_end``.

    Raises AnalysisWindowError when the window holds fewer than two samples, because no
    rate or duration can be measured from that.
    """
    t = np.asarray(t, dtype=float)
    start_time = default_t_start(t) if t_start is None else float(t_start)
    start = int(np.searchsorted(t, start_time, side="left"))
    stop = t.size if t_end is None else int(np.searchsorted(t, float(t_end), side="right"))
    if stop - start < 2:
        raise AnalysisWindowError(
            f"analysis window [{start_time:g}, {t_end if t_end is not None else t[-1]:g}] s "
            f"holds fewer than two samples of a run spanning {t[0]:g}…{t[-1]:g} s"
        )
    return Window(start=start, stop=stop, t_start=float(t[start]), t_end=float(t[stop - 1]))
