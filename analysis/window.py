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
    """The requested analysis window does not fit the run (it holds fewer than two samples).

    A ``ValueError``: the command line reports it in one line and exits 2.

    See Also
    --------
    analysis_window : raises it.
    """


@dataclass(frozen=True)
class Window:
    """The analysed samples of a run: the index range ``[start, stop)`` and its time bounds.

    Attributes
    ----------
    start, stop : int
        First sample and one past the last sample of the window.
    t_start, t_end : float
        Times (s) of the first and the last sample of the window.
    slice : slice
        ``slice(start, stop)``, to index the trace arrays.

    Examples
    --------
    >>> import numpy as np
    >>> w = analysis_window(np.arange(5) * 0.5, t_start=1.0)
    >>> w.slice, w.t_start, w.t_end
    (slice(2, 5, None), 1.0, 2.0)
    """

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
    """Start of the default analysis window: the first sample time plus min(fraction × duration, max_transient).

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
        Sample times (s), increasing.
    fraction : float, optional
        Fraction of the run skipped (default 0.25).
    max_transient : float, optional
        Upper bound of the skipped transient (s, default 10).

    Returns
    -------
    float
        Absolute start time (s); 0 for an empty ``t``.

    Examples
    --------
    A 3-s test run keeps its last three quarters; a 60-s walk skips 10 s:

    >>> import numpy as np
    >>> default_t_start(np.linspace(0, 3, 301)), default_t_start(np.linspace(0, 60, 6001))
    (0.75, 10.0)
    """
    span = float(t[-1] - t[0]) if t.size else 0.0
    return float(t[0] + min(fraction * span, max_transient)) if t.size else 0.0


def analysis_window(
    t: np.ndarray, t_start: float | None = None, t_end: float | None = None
) -> Window:
    """The analysis window from ``t_start`` to ``t_end`` (absolute times, s).

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
        Sample times (s), increasing.
    t_start : float, optional
        Start of the window; None: :func:`default_t_start` (skip min(25 %, 10 s)).
    t_end : float, optional
        End of the window (inclusive); None: the last sample.

    Returns
    -------
    Window
        The sample range and its time bounds.

    Raises
    ------
    AnalysisWindowError
        When the window holds fewer than two samples: no rate or duration can be measured.

    Examples
    --------
    >>> import numpy as np
    >>> analysis_window(np.linspace(0, 3, 301)).t_start
    0.75
    >>> try:
    ...     analysis_window(np.linspace(0, 3, 301), t_start=5)
    ... except AnalysisWindowError as exc:
    ...     print(exc)
    analysis window [5, 3] s holds fewer than two samples of a run spanning 0…3 s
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
