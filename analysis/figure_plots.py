"""The paper's figure styles, drawn from run arrays: stacked bar panels, 3L1 against period, curves.

Every function takes the arrays, the leg names and the row order it should draw (the caller
reads them from the run), and returns a :class:`matplotlib.figure.Figure`; saving goes through
:func:`analysis.plots.save_figure` (PNG and SVG). Black bars mean "swing" in footfall panels
and "motor neuron above the legend's threshold" in activity panels, as in the paper.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from .events import all_intervals

__all__ = [
    "BarPanel",
    "bar_panels",
    "curve_figure",
    "draw_bars",
    "lag_period_figure",
]

#: Height (inches) of one leg row and the extra height of a panel's frame.
_ROW_HEIGHT = 0.22
_PANEL_EXTRA = 0.55


@dataclass(frozen=True)
class BarPanel:
    """One panel of a figure of bar diagrams.

    Attributes
    ----------
    label : str
        Shown at the panel's upper left (``"A  50 mV"``).
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    active : numpy.ndarray of bool, shape (T, n_legs)
        Black where True (a leg in swing, a motor neuron above threshold).
    t_range : (float, float), optional
        The plotted span (default: all of ``t``).
    """

    label: str
    t: np.ndarray
    active: np.ndarray
    t_range: tuple[float, float] | None = None


def _rows(legs: Sequence[str], order: Sequence[str]) -> list[int]:
    names = list(legs)
    known = [names.index(leg) for leg in order if leg in names]
    return known + [i for i, leg in enumerate(names) if leg not in order]


def draw_bars(ax, t: np.ndarray, active: np.ndarray, legs: Sequence[str], order: Sequence[str],
              t_range: tuple[float, float] | None = None) -> None:
    """Black bars per leg row where ``active`` is True, the rows in ``order`` from the top.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    t : numpy.ndarray, shape (T,)
    active : numpy.ndarray of bool, shape (T, n_legs)
    legs : sequence of str
        Names of the columns of ``active``.
    order : sequence of str
        The legs from the top row down (the paper's order: right legs above left ones).
    t_range : (float, float), optional
        The plotted span.
    """
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    rows = _rows(legs, order)
    lo, hi = t_range or (float(t[0]), float(t[-1] + dt))
    for row, li in enumerate(rows):
        starts, ends = all_intervals(np.asarray(active)[:, li])
        bars = [(float(t[s]), float(t[e - 1] - t[s] + dt)) for s, e in zip(starts, ends, strict=True)
                if t[e - 1] >= lo and t[s] <= hi]
        ax.broken_barh(bars, (row - 0.4, 0.8), facecolors="black", edgecolors="none")
    ax.set_yticks(range(len(rows)), [legs[i] for i in rows], fontsize=7)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(lo, hi)
    ax.tick_params(axis="x", labelsize=7)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)


def bar_panels(panels: Sequence[BarPanel], legs: Sequence[str], order: Sequence[str], title: str = "",
               width: float = 9.0) -> Figure:
    """Bar-diagram panels stacked top to bottom, each labelled at its upper left, time in s below each.

    Parameters
    ----------
    panels : sequence of BarPanel
    legs : sequence of str
        Names of the columns of every panel's ``active``.
    order : sequence of str
        Rows from the top.
    title : str, optional
    width : float, optional
        Figure width (inches).


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    n_rows = len(_rows(legs, order))
    height = len(panels) * (n_rows * _ROW_HEIGHT + _PANEL_EXTRA) + (0.4 if title else 0.1)
    fig = Figure(figsize=(width, height), dpi=110)
    axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    for ax, panel in zip(axes, panels, strict=True):
        draw_bars(ax, panel.t, panel.active, legs, order, panel.t_range)
        ax.set_title(panel.label, loc="left", fontsize=8, pad=2)
    axes[-1].set_xlabel("time (s)", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(h_pad=0.6)
    return fig


def lag_period_figure(velocity: Sequence[float], period: Sequence[float], lag: Sequence[float],
                      title: str = "") -> Figure:
    """The lag 3L1 against the step period (Fig 5), each point labelled with its velocity input, and the slope-1 line.

    Parameters
    ----------
    velocity : sequence of float
        Velocity input per run (mV), the labels.
    period : sequence of float
        Mean step period per run (s).
    lag : sequence of float
        Mean 3L1 per run (s).
    title : str, optional


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    v = np.asarray(velocity, dtype=float)
    p = np.asarray(period, dtype=float)
    lag_arr = np.asarray(lag, dtype=float)
    fig = Figure(figsize=(4.8, 4.2), dpi=110)
    ax = fig.add_subplot()
    ok = np.isfinite(p) & np.isfinite(lag_arr)
    top = float(max(np.nanmax(p[ok]) if ok.any() else 1.0, np.nanmax(lag_arr[ok]) if ok.any() else 1.0)) * 1.1
    ax.plot([0, top], [0, top], linestyle=(0, (2, 3)), color="0.4", linewidth=0.8, label="slope 1")
    ax.scatter(p[ok], lag_arr[ok], color="red", s=22, zorder=3)
    for k, (vi, pi, li) in enumerate(zip(v[ok], p[ok], lag_arr[ok], strict=True)):
        # alternate below-right and above-left so that labels of neighbouring points do not collide
        offset = (4, -9) if k % 2 == 0 else (-14, 5)
        ax.annotate(f"{vi:g}", (pi, li), textcoords="offset points", xytext=offset, fontsize=7)
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("period (s)")
    ax.set_ylabel("3L1 lag, hind → front swing onset (s)")
    ax.legend(loc="upper left", fontsize=7, frameon=False)
    if title:
        ax.set_title(title, fontsize=9)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    fig.tight_layout()
    return fig


def _stance_axes(ax, feet: Mapping[str, np.ndarray], bases: Mapping[str, np.ndarray], title: str) -> None:
    """Foot points during stance in the body frame, rotated so the front points up."""
    for leg, xy in feet.items():
        if xy.size:
            ax.plot(-xy[:, 1], xy[:, 0], ".", markersize=1.2, color="black", rasterized=True)
        base = bases.get(leg)
        if base is not None:
            ax.plot(-base[1], base[0], "o", markersize=4, color="tab:red")
            ax.annotate(leg, (-base[1], base[0]), textcoords="offset points", xytext=(5, 2), fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("lateral (m, right +)", fontsize=7)
    ax.set_ylabel("forward (m)", fontsize=7)
    ax.tick_params(labelsize=6)


def curve_figure(path_xy: np.ndarray, curve_feet: Mapping[str, np.ndarray], straight_feet: Mapping[str, np.ndarray],
                 bases: Mapping[str, np.ndarray], footfall: BarPanel, legs: Sequence[str], order: Sequence[str],
                 circle: tuple[float, float, float] | None = None, title: str = "") -> Figure:
    """The layout of Fig 6: top view of the body path, stance trajectories of curve and straight walking, footfall.

    Parameters
    ----------
    path_xy : numpy.ndarray, shape (T, 2)
        Body path seen from above (m).
    curve_feet, straight_feet : mapping of str to numpy.ndarray, shape (N, 2)
        Per leg the stance foot points in the body frame (x forward, y left).
    bases : mapping of str to numpy.ndarray, shape (2,)
        Per leg its base point in the body frame.
    footfall : BarPanel
        The curve walk's footfall.
    legs, order : sequence of str
        Leg names and the footfall's row order.
    circle : (float, float, float), optional
        ``(cx, cy, r)`` of a fitted circle drawn over the path.
    title : str, optional


    Returns
    -------
    matplotlib.figure.Figure
        The figure (not saved; :func:`analysis.plots.save_figure` writes it).
    """
    fig = Figure(figsize=(10.0, 7.2), dpi=110)
    grid = fig.add_gridspec(2, 3, height_ratios=[2.2, 1.0])
    ax_path = fig.add_subplot(grid[0, 0])
    xy = np.asarray(path_xy, dtype=float)
    ax_path.plot(xy[:, 0], xy[:, 1], color="black", linewidth=1.0)
    ax_path.plot(xy[0, 0], xy[0, 1], "o", color="tab:green", markersize=4, label="start")
    if circle is not None and np.all(np.isfinite(circle)):
        angle = np.linspace(0, 2 * np.pi, 200)
        ax_path.plot(circle[0] + circle[2] * np.cos(angle), circle[1] + circle[2] * np.sin(angle),
                     linestyle=(0, (2, 2)), color="tab:red", linewidth=0.8, label=f"fit r = {circle[2]:.2f} m")
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_path.set_title("body path, top view", fontsize=8)
    ax_path.set_xlabel("x (m)", fontsize=7)
    ax_path.set_ylabel("y (m)", fontsize=7)
    ax_path.tick_params(labelsize=6)
    ax_path.legend(fontsize=6, frameon=False)
    _stance_axes(fig.add_subplot(grid[0, 1]), curve_feet, bases, "stance, curve walking")
    _stance_axes(fig.add_subplot(grid[0, 2]), straight_feet, bases, "stance, straight walking")
    ax_ff = fig.add_subplot(grid[1, :])
    draw_bars(ax_ff, footfall.t, footfall.active, legs, order, footfall.t_range)
    ax_ff.set_title(footfall.label, loc="left", fontsize=8, pad=2)
    ax_ff.set_xlabel("time (s)", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig
