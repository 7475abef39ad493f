"""Fig 5: the 3L1 lag (hind-leg swing onset to the next ipsilateral front-leg onset) against period."""

from __future__ import annotations

import numpy as np

from analysis.coordination import spearman
from analysis.figure_plots import lag_period_figure

from .base import FigureContext, FigureResult
from .walking import walk_metrics

__all__ = ["build"]


def build(ctx: FigureContext) -> FigureResult:
    """One point per forward run: mean period of the legs against mean 3L1 of both sides (Fig 5).

    Parameters
    ----------
    ctx : FigureContext
        The figure's catalogue entry (runs, claim parameters, wording) and its loaded runs.

    Returns
    -------
    FigureResult
        The files drawn, the measured numbers and the claims.
    """
    runs = ctx.runs()
    points = []
    for r in runs:
        if r.run is None or not isinstance(r.source.velocity, (int, float)):
            continue
        m = walk_metrics(r.run, ctx.window(r))
        points.append((float(r.source.velocity), m["period_mean"], m["lag_3L1"]))
    points.sort(key=lambda p: p[1] if np.isfinite(p[1]) else np.inf)
    result = FigureResult(measured={f"{v:g} mV": {"period": p, "lag_3L1": lag} for v, p, lag in points})
    if points and ctx.draw:
        velocity, period, lag = zip(*points, strict=True)
        result.files = ctx.save(lag_period_figure(velocity, period, lag, ctx.entry.title))
    text = "3L1 grows with the period (Spearman rank correlation)"
    if len(points) < len(runs):
        result.claims.append(ctx.missing_claim(text, "grows", runs))
        return result
    rho = spearman([p[1] for p in points], [p[2] for p in points])
    minimum = float(ctx.param("min_spearman"))
    result.claims.append(ctx.claim(text, "grows", {"spearman": rho}, f"rho ≥ {minimum:g}",
                                   bool(np.isfinite(rho) and rho >= minimum)))
    return result
