"""The comparison figure: footfall of A above that of B on one time axis, and the differences.

Built on :class:`matplotlib.figure.Figure` directly (no pyplot state), like
:mod:`analysis.plots`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .events import all_intervals
from .plots import save_figure
from .run_dir import Run

__all__ = ["compare_figure", "difference_panel", "write_compare_figure"]

#: Panels of the difference plot: (title, units that go there).
_PANELS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("durations, B − A (s)", ("s",)),
    ("fractions and phases, B − A", ("",)),
    ("net speed, B − A (m/s)", ("m/s",)),
)


def _footfall_rows(ax, run: Run, legs: list[str], offset: int, colour: str) -> None:
    swing = run.get("swing")
    dt = run.dt
    for row, leg in enumerate(legs):
        starts, ends = all_intervals(swing[:, run.leg_index(leg)])
        bars = [(float(run.t[s]), float(run.t[e - 1] - run.t[s] + dt)) for s, e in zip(starts, ends, strict=True)]
        ax.broken_barh(bars, (offset + row - 0.4, 0.8), facecolors=colour, edgecolors="none")


def difference_panel(ax, title: str, rows: list[dict]) -> None:
    """Differences as points with their intervals, one row each (``name``, ``difference: {value, ci}``).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Drawn into: a zero line, a point per row (NaN when the value is None), the interval as
        error bars where ``ci`` is given, the names as y tick labels, first row on top.
    title : str
    rows : list of dict
        ``{"name": str, "difference": {"value": float or None, "ci": [lo, hi] or None}}``.

    Examples
    --------
    >>> ax = Figure().add_subplot()
    >>> difference_panel(ax, "d", [{"name": "T", "difference": {"value": 0.2, "ci": [0.1, 0.3]}},
    ...                            {"name": "v", "difference": {"value": None, "ci": None}}])
    >>> [t.get_text() for t in ax.get_yticklabels()]
    ['T', 'v']
    """
    names = [r["name"] for r in rows]
    y = np.arange(len(rows))
    values = np.array([np.nan if r["difference"]["value"] is None else r["difference"]["value"] for r in rows],
                      dtype=float)
    lo = np.array([r["difference"]["ci"][0] if r["difference"]["ci"] else np.nan for r in rows], dtype=float)
    hi = np.array([r["difference"]["ci"][1] if r["difference"]["ci"] else np.nan for r in rows], dtype=float)
    has_ci = np.isfinite(lo) & np.isfinite(hi)
    ax.axvline(0.0, color="0.6", linewidth=0.8)
    ax.plot(values, y, "o", color="black", markersize=3)
    if has_ci.any():
        err = np.vstack([values[has_ci] - lo[has_ci], hi[has_ci] - values[has_ci]])
        ax.errorbar(values[has_ci], y[has_ci], xerr=err, fmt="none", ecolor="black", elinewidth=0.8, capsize=2)
    ax.set_yticks(y, names, fontsize=6)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_title(title, fontsize=8)
    ax.tick_params(axis="x", labelsize=7)


def compare_figure(run_a: Run, run_b: Run, label_a: str, label_b: str, metrics: Sequence[dict]) -> Figure:
    """Footfall of ``run_a`` (top) and ``run_b`` (below) and the metric differences.

    Parameters
    ----------
    run_a, run_b
        The runs whose swing phases are drawn (for an ensemble: one member).
    label_a, label_b
        Row-group labels.
    metrics
        Entries of ``compare.json``'s ``metrics`` list (``name``, ``unit``, ``difference``).
    """
    legs = run_a.topology.plot_order()
    n = len(legs)
    fig = Figure(figsize=(11.0, 0.3 * 2 * n + 1.5 + 0.12 * len(metrics) + 1.0), dpi=120)
    grid = fig.add_gridspec(2, len(_PANELS), height_ratios=[2 * n * 0.3 + 1.0, 0.12 * len(metrics) + 1.0])
    top = fig.add_subplot(grid[0, :])
    _footfall_rows(top, run_a, legs, 0, "black")
    _footfall_rows(top, run_b, legs, n + 1, "tab:blue")
    top.axhline(n, color="0.7", linewidth=0.6)
    labels = [f"A {leg}" for leg in legs] + [f"B {leg}" for leg in legs]
    top.set_yticks(list(range(n)) + list(range(n + 1, 2 * n + 1)), labels, fontsize=7)
    top.set_ylim(2 * n + 0.5, -0.5)
    t_end = max(float(run_a.t[-1]), float(run_b.t[-1])) + run_a.dt
    top.set_xlim(min(float(run_a.t[0]), float(run_b.t[0])), t_end)
    top.set_xlabel("time (s)")
    top.set_title(f"swing: A = {label_a} (black), B = {label_b} (blue)", fontsize=9)
    for side in ("top", "right"):
        top.spines[side].set_visible(False)
    for col, (title, units) in enumerate(_PANELS):
        rows = [m for m in metrics if m["unit"] in units and not m.get("categorical")]
        ax = fig.add_subplot(grid[1, col])
        if rows:
            difference_panel(ax, title, rows)
        else:
            ax.set_axis_off()
    fig.tight_layout()
    return fig


def write_compare_figure(
    run_a: Run, run_b: Run, label_a: str, label_b: str, metrics: Sequence[dict], path_stem: str | Path
) -> list[Path]:
    """Draw the comparison of two runs and write ``<stem>.png`` and ``<stem>.svg``.

    Parameters
    ----------
    run_a, run_b : Run
        The runs; their footfall is drawn A above B.
    label_a, label_b : str
        How the title names them (relative paths: a figure must not show a machine's folders).
    metrics : sequence of dict
        The comparison rows (``name``, ``unit``, ``difference``, ...) of a comparison's
        ``metrics`` (compare.json).
    path_stem : str or pathlib.Path
        Output path without suffix.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    return save_figure(compare_figure(run_a, run_b, label_a, label_b, metrics), path_stem)
