"""The effects of a change: differences of many measured numbers with their intervals, in two panels.

Phases (cycles) are drawn as differences; every other number relative to its base value
(``(B − A) / |A|``), so that periods, speeds and spans share one axis. Each panel shows the
largest effects first. Built on :class:`matplotlib.figure.Figure` directly, like
:mod:`analysis.compare_plot`, whose difference panel it uses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from .compare_plot import difference_panel
from .plots import save_figure

__all__ = ["MAX_ROWS", "effect_figure", "effect_rows", "write_effect_figure"]

#: Most rows per panel (the largest effects).
MAX_ROWS = 20


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def effect_rows(rows: Sequence[dict[str, Any]]) -> tuple[list[dict], list[dict]]:
    """(phase rows, relative rows) in the difference panel's form, largest effects first.

    ``rows`` have ``metric``, ``circular``, ``base: {mean}``, ``value`` and ``ci`` ([lo, hi] or
    None). A relative row needs a finite, non-zero base mean.

    Examples
    --------
    >>> phases, rel = effect_rows([{"metric": "p", "circular": True, "base": {"mean": 0.5}, "value": 0.1,
    ...                             "ci": [0.0, 0.2]},
    ...                            {"metric": "T", "circular": False, "base": {"mean": 2.0}, "value": -1.0,
    ...                             "ci": None}])
    >>> phases[0]["difference"], rel[0]["difference"]
    ({'value': 0.1, 'ci': [0.0, 0.2]}, {'value': -0.5, 'ci': None})
    """
    phases, relative = [], []
    for r in rows:
        value, ci = r.get("value"), r.get("ci")
        if not _finite(value):
            continue
        if r.get("circular"):
            phases.append({"name": r["metric"], "difference": {"value": value, "ci": ci}})
            continue
        base = (r.get("base") or {}).get("mean")
        if not _finite(base) or base == 0:
            continue
        scale = abs(base)
        relative.append({"name": r["metric"], "difference": {
            "value": value / scale, "ci": [ci[0] / scale, ci[1] / scale] if ci else None}})
    key = lambda row: -abs(row["difference"]["value"])  # noqa: E731
    return sorted(phases, key=key)[:MAX_ROWS], sorted(relative, key=key)[:MAX_ROWS]


def effect_figure(rows: Sequence[dict[str, Any]], title: str) -> Figure:
    """Two panels: phase differences (cycles) and relative differences of the other numbers.

    Parameters
    ----------
    rows : sequence of dict
        As :func:`effect_rows` takes them.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        Left the phases, right the other numbers (each at most :data:`MAX_ROWS`, largest first);
        an empty panel says "nothing measured".

    Examples
    --------
    >>> fig = effect_figure([{"metric": "T", "circular": False, "base": {"mean": 2.0}, "value": 0.5, "ci": None}],
    ...                     "effects")
    >>> fig.axes[0].texts[0].get_text(), fig.axes[1].get_title()
    ('phases, B − A (cycles): nothing measured', 'other numbers, (B − A) / |A|')
    """
    phases, relative = effect_rows(rows)
    height = 0.18 * max(len(phases), len(relative), 3) + 1.4
    fig = Figure(figsize=(11.0, height), dpi=110)
    panels = [("phases, B − A (cycles)", phases), ("other numbers, (B − A) / |A|", relative)]
    for col, (panel_title, panel_rows) in enumerate(panels):
        ax = fig.add_subplot(1, 2, col + 1)
        if panel_rows:
            difference_panel(ax, panel_title, panel_rows)
        else:
            ax.set_axis_off()
            ax.text(0.5, 0.5, f"{panel_title}: nothing measured", ha="center", va="center", fontsize=8,
                    transform=ax.transAxes)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def write_effect_figure(rows: Sequence[dict[str, Any]], title: str, path_stem: str | Path) -> list[Path]:
    """Write ``<stem>.png`` and ``<stem>.svg``; return the paths.

    Parameters
    ----------
    rows : sequence of dict
        As :func:`effect_rows` takes them.
    title : str
    path_stem : str or pathlib.Path
        Output path without suffix.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    return save_figure(effect_figure(rows, title), path_stem)
