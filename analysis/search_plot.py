"""The history of a parameter search: the objective per trial with the best so far, and the objective
against each parameter's value.

Built on :class:`matplotlib.figure.Figure` directly. Trials are records with ``number``,
``state`` (``COMPLETE``, ``FAIL``, ``RUNNING``), ``value`` and ``params``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

__all__ = ["history_figure"]

_COLUMNS = 3


def _complete(trials: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    return [t for t in trials if t.get("state") == "COMPLETE" and isinstance(t.get("value"), (int, float))
            and math.isfinite(t["value"])]


def history_figure(trials: Sequence[Mapping[str, Any]], parameters: Sequence[str], title: str) -> Figure:
    """Objective per trial (dots) and the best so far (line); below, the objective against each parameter.

    Parameters
    ----------
    trials : sequence of mapping
        Trial records (module docstring); only complete ones with a finite value are drawn,
        failed ones as crosses in the history.
    parameters : sequence of str
        The parameters, one panel each.
    title : str
        The figure's title (the study).

    Returns
    -------
    matplotlib.figure.Figure
        The history panel, then one per parameter, three per row; the best trial in red.

    Examples
    --------
    >>> trials = [{"number": 0, "state": "COMPLETE", "value": 2.0, "params": {"a": 0.1}},
    ...           {"number": 1, "state": "FAIL", "value": None, "params": {"a": 0.9}},
    ...           {"number": 2, "state": "COMPLETE", "value": 0.5, "params": {"a": 0.4}}]
    >>> fig = history_figure(trials, ["a"], "s")
    >>> [ax.get_xlabel() for ax in fig.axes], fig.get_suptitle()
    (['trial', 'a'], 's: 2 complete trial(s)')
    """
    done = sorted(_complete(trials), key=lambda t: t["number"])
    panels = 1 + len(parameters)
    rows = -(-panels // _COLUMNS)
    fig = Figure(figsize=(11.0, 2.8 * rows + 0.5), dpi=110)
    ax = fig.add_subplot(rows, _COLUMNS, 1)
    numbers = np.array([t["number"] for t in done], dtype=float)
    values = np.array([t["value"] for t in done], dtype=float)
    best = int(np.argmin(values)) if values.size else None
    if values.size:
        ax.plot(numbers, values, "o", color="0.5", markersize=3, label="trial")
        ax.step(numbers, np.minimum.accumulate(values), where="post", color="black", linewidth=1.2,
                label="best so far")
        ax.plot(numbers[best], values[best], "o", color="tab:red", markersize=5, label="best")
        ax.legend(fontsize=6, frameon=False)
    failed = [t["number"] for t in trials if t.get("state") == "FAIL"]
    if failed:
        ax.plot(failed, [values.max() if values.size else 0.0] * len(failed), "x", color="tab:red", markersize=4)
    ax.set_xlabel("trial", fontsize=7)
    ax.set_ylabel("objective (minimised)", fontsize=7)
    ax.set_title("history", fontsize=8)
    ax.tick_params(labelsize=6)
    for k, name in enumerate(parameters):
        ax = fig.add_subplot(rows, _COLUMNS, k + 2)
        xs = np.array([t["params"].get(name, math.nan) for t in done], dtype=float)
        ax.plot(xs, values, "o", color="0.5", markersize=3)
        if best is not None:
            ax.plot(xs[best], values[best], "o", color="tab:red", markersize=5)
        ax.set_xlabel(name, fontsize=7)
        ax.set_ylabel("objective", fontsize=7)
        ax.tick_params(labelsize=6)
    fig.suptitle(f"{title}: {len(done)} complete trial(s)", fontsize=10)
    fig.tight_layout()
    return fig
