"""``nwn.report``: the self-contained page of a run or a sweep, from a script or a notebook."""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["report"]


def report(run_or_sweep: Any, out: str | Path | None = None, *, leg: str | None = None) -> Path:
    """Write the HTML page of a run directory or a sweep folder (``nwn report``).

    Parameters
    ----------
    run_or_sweep
        A :class:`nwn.Run`, a :class:`nwn.Sweep`, or the path of either.
    out
        The page to write (default: ``report.html`` inside the run directory or sweep folder).
    leg
        The leg whose joint angles, motor neurons and circuit the page shows (default: the first).

    Returns
    -------
    Path
        The page written.

    Raises
    ------
    UsageError
        Not a complete run directory or sweep folder, or an unknown leg.
    """
    from nwn.report.pages import write_report

    return write_report(Path(getattr(run_or_sweep, "path", run_or_sweep)), out, leg=leg)
