"""Sensitivity indices drawn per output: Morris μ*–σ planes, or Sobol S1 and ST bars.

One panel per output (a metric at one velocity), two columns. Morris: each parameter a point
at (μ*, σ) with its μ* interval as a horizontal bar and its name beside it; parameters far to
the right govern the output, high ones act non-linearly or in interactions. Sobol: per
parameter the first-order (S1) and total (ST) index as bars with their intervals. Built on
:class:`matplotlib.figure.Figure` directly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

__all__ = ["sensitivity_figure"]

_COLUMNS = 2


def _num(x: Any) -> float:
    return float(x) if isinstance(x, (int, float)) and math.isfinite(x) else math.nan


def _morris_panel(ax, output: Mapping[str, Any]) -> None:
    indices = output["indices"]
    names = list(indices)
    mu = np.array([_num(indices[n]["mu_star"]) for n in names])
    conf = np.array([_num(indices[n]["mu_star_conf"]) for n in names])
    sigma = np.array([_num(indices[n]["sigma"]) for n in names])
    dominant = set(output.get("dominant") or [])
    colours = ["tab:red" if n in dominant else "black" for n in names]
    ax.errorbar(mu, sigma, xerr=np.nan_to_num(conf), fmt="none", ecolor="0.6", elinewidth=0.8, capsize=2)
    ax.scatter(mu, sigma, c=colours, s=12, zorder=3)
    for n, x, y in zip(names, mu, sigma, strict=True):
        if math.isfinite(x) and math.isfinite(y):
            ax.annotate(n, (x, y), xytext=(3, 2), textcoords="offset points", fontsize=6)
    ax.set_xlabel("μ* (mean |elementary effect|)", fontsize=7)
    ax.set_ylabel("σ", fontsize=7)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)


def _sobol_panel(ax, output: Mapping[str, Any]) -> None:
    indices = output["indices"]
    names = list(indices)
    x = np.arange(len(names))
    for offset, key, colour in ((-0.2, "S1", "0.55"), (0.2, "ST", "black")):
        values = np.array([_num(indices[n][key]) for n in names])
        conf = np.array([_num(indices[n][f"{key}_conf"]) for n in names])
        ax.bar(x + offset, values, width=0.4, color=colour, label=key, yerr=np.nan_to_num(conf), capsize=2,
               error_kw={"elinewidth": 0.8})
    ax.set_xticks(x, names, rotation=60, ha="right", fontsize=6)
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.legend(fontsize=6, frameon=False)


def sensitivity_figure(method: str, outputs: Sequence[Mapping[str, Any]], title: str) -> Figure:
    """The indices of every output, one panel each (``method``: ``morris`` or ``sobol``).

    ``outputs`` are the entries of ``sensitivity.json`` (``name``, ``indices`` or None, ``dominant``).

    Parameters
    ----------
    method : {"morris", "sobol"}
    outputs : sequence of mapping
        Per output ``name``, ``indices`` (parameter → ``mu_star``, ``mu_star_conf``, ``sigma``;
        or ``S1``, ``S1_conf``, ``ST``, ``ST_conf``) or None, ``dominant`` and an optional ``note``.
    title : str
        The figure's title (the study).

    Returns
    -------
    matplotlib.figure.Figure
        One panel per output, two per row; an output without indices says why.

    Examples
    --------
    >>> fig = sensitivity_figure("morris", [{"name": "period", "dominant": ["a"], "indices": {
    ...     "a": {"mu_star": 1.0, "mu_star_conf": 0.2, "sigma": 0.1},
    ...     "b": {"mu_star": 0.1, "mu_star_conf": 0.2, "sigma": 0.05}}},
    ...     {"name": "speed", "indices": None, "note": "fewer than two trajectories"}], "s")
    >>> [ax.get_title() for ax in fig.axes]
    ['period', 'speed']
    """
    n = max(len(outputs), 1)
    rows = -(-n // _COLUMNS)
    fig = Figure(figsize=(11.0, 3.2 * rows + 0.6), dpi=110)
    for i, output in enumerate(outputs):
        ax = fig.add_subplot(rows, _COLUMNS, i + 1)
        ax.set_title(output["name"], fontsize=8)
        ax.tick_params(labelsize=6)
        if not output.get("indices"):
            ax.set_axis_off()
            ax.text(0.5, 0.5, f"{output['name']}: no indices ({output.get('note', 'not measurable')})",
                    ha="center", va="center", fontsize=7, transform=ax.transAxes, wrap=True)
        elif method == "morris":
            _morris_panel(ax, output)
        else:
            _sobol_panel(ax, output)
    label = "Morris μ*–σ (red: dominant)" if method == "morris" else "Sobol first-order S1 and total ST"
    fig.suptitle(f"{title}: {label}", fontsize=10)
    fig.tight_layout()
    return fig
