"""Footfall-style plots: one row per leg, black bars where a leg is "active".

Rows follow the usual insect footfall layout (top to bottom FR, MR, HR, FL,
ML, HL).  Figures are built on :class:`matplotlib.figure.Figure` directly, so
no pyplot state or interactive backend is involved (Agg/SVG renderers only).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .atomic import atomic_write
from .deafferented import DEFAULT_THRESHOLD, activity
from .events import all_intervals
from .run_dir import Run

__all__ = ["FORMATS", "bar_figure", "draw_bars", "footfall", "motor_bursts", "save_figure"]

#: File formats written for every plot.
FORMATS: tuple[str, ...] = ("png", "svg")


def draw_bars(
    ax: Axes,
    t: np.ndarray,
    active: np.ndarray,
    legs: Sequence[str],
    title: str = "",
    t_range: tuple[float, float] | None = None,
    t_mark: float | None = None,
    row_order: Sequence[str] | None = None,
) -> Axes:
    """One row of black bars per leg where ``active`` is True.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    active : numpy.ndarray of bool, shape (T, n_legs)
    legs : sequence of str
        Names of the columns of ``active``.
    title : str, optional
    t_range : (float, float), optional
        The plotted span.
    t_mark : float, optional
        A dashed grey line at this time (e.g. where the analysis window starts).
    row_order : sequence of str, optional
        The legs from the top row down (default: ``legs``).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``.
    """
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    order = [list(legs).index(leg) for leg in (legs if row_order is None else row_order)]
    for row, li in enumerate(order):
        starts, ends = all_intervals(active[:, li])
        bars = [
            (float(t[s]), float(t[e - 1] - t[s] + dt)) for s, e in zip(starts, ends, strict=True)
        ]
        ax.broken_barh(bars, (row - 0.4, 0.8), facecolors="black", edgecolors="none")
    if t_mark is not None:
        ax.axvline(t_mark, color="0.5", linestyle="--", linewidth=0.8)
    ax.set_yticks(range(len(order)), [legs[i] for i in order])
    ax.set_ylim(len(order) - 0.5, -0.5)
    ax.set_xlim(*(t_range or (float(t[0]), float(t[-1] + dt))))
    ax.set_xlabel("time (s)")
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    if title:
        ax.set_title(title)
    return ax


def bar_figure(
    t: np.ndarray,
    active: np.ndarray,
    legs: Sequence[str],
    title: str = "",
    t_range: tuple[float, float] | None = None,
    t_mark: float | None = None,
    row_order: Sequence[str] | None = None,
) -> Figure:
    """A figure of :func:`draw_bars`, sized to the number of legs.

    Parameters
    ----------
    t, active, legs, title, t_range, t_mark, row_order
        As for :func:`draw_bars`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows = len(legs if row_order is None else row_order)
    fig = Figure(figsize=(10.0, 0.35 * rows + 1.0), dpi=120)
    draw_bars(fig.add_subplot(), t, active, legs, title, t_range, t_mark, row_order)
    fig.tight_layout()
    return fig


def save_figure(fig: Figure, path_stem: str | Path) -> list[Path]:
    """Write ``<stem>.png`` and ``<stem>.svg`` atomically and close the figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path_stem : str or pathlib.Path
        Output path without suffix.

    Returns
    -------
    list of pathlib.Path
        The two files.
    """
    stem = Path(path_stem)
    written = []
    for fmt in FORMATS:
        target = stem.with_name(f"{stem.name}.{fmt}")
        written.append(atomic_write(target, lambda fh, fmt=fmt: fig.savefig(fh, format=fmt)))
    return written


def footfall(
    run: Run,
    path_stem: str | Path,
    t_range: tuple[float, float] | None = None,
    t_mark: float | None = None,
) -> list[Path]:
    """Footfall diagram of a run's swing phases (black = swing), rows in the body's plot order.

    Parameters
    ----------
    run : Run
    path_stem : str or pathlib.Path
        Output path without suffix (``.png`` and ``.svg`` are written).
    t_range : (float, float), optional
        The plotted span (default: the whole run).
    t_mark : float, optional
        Dashed line, e.g. at the analysis window's start.

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    ValueError
        The run recorded no ``swing``.
    """
    swing = run.get("swing")
    if swing is None:
        raise ValueError(f"{run.path}: run has no 'swing' array to plot")
    fig = bar_figure(run.t, swing, run.legs, "swing (black)", t_range, t_mark, run.topology.plot_order())
    return save_figure(fig, path_stem)


def motor_bursts(
    run: Run,
    path_stem: str | Path,
    channel: str = "depressor",
    threshold: float = DEFAULT_THRESHOLD,
    t_range: tuple[float, float] | None = None,
    t_mark: float | None = None,
) -> list[Path]:
    """Footfall-style diagram of one motor-neuron channel (black = value > threshold, compared as float32).

    Parameters
    ----------
    run : Run
    path_stem : str or pathlib.Path
        Output path without suffix.
    channel : str, optional
        A channel of the run's topology (``mn_channels``).
    threshold : float, optional
        mV.
    t_range : (float, float), optional
    t_mark : float, optional

    Returns
    -------
    list of pathlib.Path

    Raises
    ------
    ValueError
        The run recorded no ``mn``, or has no such channel.
    """
    mn = run.get("mn")
    if mn is None:
        raise ValueError(f"{run.path}: run has no 'mn' array to plot")
    active = activity(mn, threshold)[:, :, run.channel_index(channel)]
    fig = bar_figure(run.t, active, run.legs, f"{channel} motor neurons active (black)", t_range, t_mark,
                     run.topology.plot_order())
    return save_figure(fig, path_stem)
