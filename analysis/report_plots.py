"""Figures of a run report: phases over time, the body's path and attitude, one leg's traces.

Each function takes arrays and labels (no run directory, no body knowledge) and returns a
:class:`matplotlib.figure.Figure` built without pyplot, so it can be embedded in a page or
saved by the caller. Footfall-style bars come from :func:`analysis.plots.bar_figure`;
:func:`small_bars` shrinks them for small multiples.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from .plots import bar_figure

__all__ = ["body_figure", "leg_traces_figure", "phase_series_figure", "small_bars"]

#: Colours of successive series (matplotlib's tab10, spelled out so pages look the same everywhere).
_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")


def _tidy(ax) -> None:
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


def small_bars(t: np.ndarray, active: np.ndarray, legs: Sequence[str], title: str = "",
               size: tuple[float, float] = (4.0, 1.9), row_order: Sequence[str] | None = None) -> Figure:
    """A footfall-style bar diagram (:func:`analysis.plots.bar_figure`) at small-multiple size.

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    active : numpy.ndarray of bool, shape (T, n_legs)
    legs : sequence of str
    title : str, optional
    size : (float, float), optional
        Figure size (inches).
    row_order : sequence of str, optional
        Rows from the top.


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    fig = bar_figure(t, active, legs, title, row_order=row_order)
    fig.set_size_inches(*size)
    for ax in fig.axes:
        ax.tick_params(labelsize=7)
        ax.xaxis.label.set_size(7)
        ax.title.set_size(8)
    fig.tight_layout(pad=0.3)
    return fig


def phase_series_figure(groups: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]],
                        t_range: tuple[float, float] | None = None, t_mark: float | None = None) -> Figure:
    """Phase of each step cycle over time, one panel per group of leg pairs.

    Parameters
    ----------
    groups : mapping of str to mapping of str to (numpy.ndarray, numpy.ndarray)
        Group name (``"contralateral"``, ``"ipsilateral"``) to pair ``"leg/reference"`` to cycle
        start times and phases (:func:`analysis.timeline.pair_phase_series`).
    t_range : (float, float), optional
    t_mark : float, optional
        Dashed line at this time.

    Notes
    -----
    Phases are in cycles, 0 … 1; a dotted line marks anti-phase (0.5).


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    n = max(1, len(groups))
    fig = Figure(figsize=(10.0, 2.3 * n + 0.4), dpi=110)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (title, series) in zip(axes, groups.items(), strict=False):
        for k, (label, (times, phases)) in enumerate(series.items()):
            ax.plot(times, phases, "o-", markersize=2.5, linewidth=0.7, color=_COLOURS[k % len(_COLOURS)],
                    label=f"{label} ({len(phases)} cycles)")
        ax.axhline(0.5, color="0.6", linestyle=":", linewidth=0.8)
        if t_mark is not None:
            ax.axvline(t_mark, color="0.5", linestyle="--", linewidth=0.8)
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel("phase (cycles)")
        ax.set_title(title, fontsize=10, loc="left")
        if series:
            ax.legend(fontsize=7, loc="upper right", ncol=min(4, len(series)), frameon=False)
        _tidy(ax)
    if t_range is not None:
        axes[-1].set_xlim(*t_range)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def body_figure(t: np.ndarray, pos: np.ndarray, rpy: np.ndarray | None = None,
                t_mark: float | None = None) -> Figure:
    """The body's path seen from above beside its height and, with ``rpy``, its roll and pitch over time.

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    pos : numpy.ndarray, shape (T, 3)
        Body position (m); start ○, end ■ in the top view.
    rpy : numpy.ndarray, shape (T, 3), optional
        Roll, pitch, yaw (rad); drawn in degrees.
    t_mark : float, optional


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    pos = np.asarray(pos, dtype=float)
    fig = Figure(figsize=(10.0, 4.2), dpi=110)
    grid = fig.add_gridspec(3 if rpy is not None else 1, 2, width_ratios=(1.0, 1.4))
    top = fig.add_subplot(grid[:, 0])
    top.plot(pos[:, 0], pos[:, 1], color=_COLOURS[0], linewidth=1.0)
    top.plot(pos[0, 0], pos[0, 1], "o", color="black", markerfacecolor="white", label="start")
    top.plot(pos[-1, 0], pos[-1, 1], "s", color="black", label="end")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title("path from above", fontsize=10, loc="left")
    top.legend(fontsize=7, frameon=False)
    _tidy(top)
    panels = [("height (m)", pos[:, 2])]
    if rpy is not None:
        rpy = np.degrees(np.asarray(rpy, dtype=float))
        panels += [("roll (°)", rpy[:, 0]), ("pitch (°)", rpy[:, 1])]
    axes = []
    for row, (label, values) in enumerate(panels):
        ax = fig.add_subplot(grid[row, 1], sharex=axes[0] if axes else None)
        ax.plot(t, values, color=_COLOURS[row + 1], linewidth=0.8)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        if t_mark is not None:
            ax.axvline(t_mark, color="0.5", linestyle="--", linewidth=0.8)
        _tidy(ax)
        axes.append(ax)
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig


def leg_traces_figure(t: np.ndarray, angles: np.ndarray | None, angle_labels: Sequence[str],
                      mn: np.ndarray | None, mn_labels: Sequence[str], leg: str,
                      swing: np.ndarray | None = None, t_range: tuple[float, float] | None = None) -> Figure:
    """One leg's joint angles above its motor-neuron outputs; grey bands mark its swing phases.

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    angles : numpy.ndarray, shape (T, n_joints), optional
        Joint angles (rad).
    angle_labels : sequence of str
        Joint names.
    mn : numpy.ndarray, shape (T, n_channels), optional
        Motor-neuron outputs (mV).
    mn_labels : sequence of str
        Channel names.
    leg : str
        For the title.
    swing : numpy.ndarray of bool, shape (T,), optional
    t_range : (float, float), optional


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    panels = [(a, labels, unit) for a, labels, unit in ((angles, angle_labels, "joint angle (rad)"),
                                                          (mn, mn_labels, "motor neuron (mV)")) if a is not None]
    fig = Figure(figsize=(10.0, 2.6 * max(1, len(panels)) + 0.4), dpi=110)
    axes = fig.subplots(max(1, len(panels)), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (values, labels, unit) in zip(axes, panels, strict=False):
        if swing is not None:
            ax.fill_between(t, 0, 1, where=np.asarray(swing, dtype=bool), transform=ax.get_xaxis_transform(),
                            color="0.88", linewidth=0, step="post")
        for k in range(values.shape[1]):
            label = labels[k] if k < len(labels) else str(k)
            ax.plot(t, values[:, k], linewidth=0.8, color=_COLOURS[k % len(_COLOURS)], label=label)
        ax.set_ylabel(unit, fontsize=8)
        ax.legend(fontsize=7, loc="upper right", ncol=min(6, values.shape[1]), frameon=False)
        _tidy(ax)
    axes[0].set_title(f"leg {leg}" + (" (grey: swing)" if swing is not None else ""), fontsize=10, loc="left")
    if t_range is not None:
        axes[-1].set_xlim(*t_range)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    return fig
