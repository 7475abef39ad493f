"""Fig 4: the two mirror-image tetrapods at 15 mV, named by the diagonal pairs that swing together."""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.coordination import tetrapod_version
from analysis.gait import gait_metrics

from .base import FigureContext, FigureResult, FigureRun
from .walking import draw_footfall

__all__ = ["build", "version_of"]


def version_of(r: FigureRun, ctx: FigureContext, names: list[str]) -> dict[str, Any]:
    """The walked version (its name or None), the per-version scores and contralateral phases."""
    run = r.run
    window = ctx.window(r)
    swing = run.get("swing")[window]
    versions = [pairs for pairs, _ in run.topology.tetrapod_versions().values()]
    index, scores = tetrapod_version(swing, run.legs, versions)
    phases = gait_metrics(swing, run.t[window], run.topology)["contralateral_phase"]
    contra = [phases.get(f"{b}/{a}") for a, b in run.topology.contralateral_pairs()]
    return {"version": names[index] if index is not None else None,
            "scores": dict(zip(names, scores, strict=True)),
            "contralateral_phase": float(np.nanmean([c for c in contra if c is not None]))
            if any(c is not None for c in contra) else float("nan")}


def build(ctx: FigureContext) -> FigureResult:
    """Footfall of both walks; claims: both versions appear, contralateral phases mirror."""
    names = list(ctx.param("versions"))
    runs = ctx.runs()
    result = FigureResult(files=draw_footfall(ctx, runs))
    found = {r.entry.name: version_of(r, ctx, names) for r in runs if r.run is not None}
    result.measured = found
    topology = next((r.run.topology for r in runs if r.run is not None), None)
    pairings = [pairs for pairs, _ in topology.tetrapod_versions().values()] if topology else []
    text = "both mirror versions at 15 mV: " + " and ".join(
        f"{n} ({' + '.join('+'.join(p) for p in pairs)})" for n, pairs in zip(names, pairings, strict=False))
    if len(found) < len(runs):
        result.claims.append(ctx.missing_claim(text, names, runs))
    else:
        versions = [found[r.entry.name]["version"] for r in runs]
        result.claims.append(ctx.claim(text, names, versions, "pair synchrony ≥ 0.7",
                                       sorted(v for v in versions if v) == sorted(names)))
    for r in runs:
        if r.run is None:
            continue
        v = found[r.entry.name]
        result.claims.append(ctx.claim(f"{r.entry.name}: walks one tetrapod version", "one of " + "/".join(names),
                                       v["version"], "pair synchrony ≥ 0.7", v["version"] is not None))
    total = float(ctx.param("contralateral_sum"))
    tol = float(ctx.param("contralateral_tolerance"))
    text = "contralateral phases of the two versions mirror each other (sum 1, neither 0.5)"
    if len(found) < 2:
        result.claims.append(ctx.missing_claim(text, total, runs))
    else:
        phases = [found[r.entry.name]["contralateral_phase"] for r in runs]
        ok = bool(np.all(np.isfinite(phases)) and abs(sum(phases) - total) <= tol
                  and all(abs(p - 0.5) > tol for p in phases))
        result.claims.append(ctx.claim(text, total, {"phases": phases, "sum": sum(phases)}, tol, ok))
    return result
