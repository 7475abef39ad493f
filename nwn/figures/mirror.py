"""Fig 4: the two mirror-image tetrapods at 15 mV, named by the diagonal pairs that swing together.

The versions, their pairs and names come from :mod:`analysis.tetrapod_version` and the run's
topology (the paper's D1+D2: HL+MR and ML+FR together; D3+D4: HR+ML and MR+FL).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.gait import gait_metrics
from analysis.tetrapod_version import name_versions, tetrapod_pairings, tetrapod_version

from .base import FigureContext, FigureResult, FigureRun
from .walking import draw_footfall

__all__ = ["build", "version_of"]


def version_of(r: FigureRun, ctx: FigureContext) -> dict[str, Any]:
    """The walked version over the analysed window, the per-version scores, contralateral phase."""
    run = r.run
    window = ctx.window(r)
    swing = run.get("swing")[window]
    call = tetrapod_version(swing, run.legs, name_versions(tetrapod_pairings(run.topology)))
    phases = gait_metrics(swing, run.t[window], run.topology)["contralateral_phase"]
    contra = [phases[key] for key in (f"{b}/{a}" for a, b in run.topology.contralateral_pairs())
              if phases.get(key) is not None]
    return {"version": call.version, "scores": call.scores,
            "contralateral_phase": float(np.mean(contra)) if contra else float("nan")}


def build(ctx: FigureContext) -> FigureResult:
    """Footfall of both walks; claims: both versions appear, contralateral phases mirror."""
    runs = ctx.runs()
    topology = next((r.run.topology for r in runs if r.run is not None), None)
    versions = name_versions(tetrapod_pairings(topology)) if topology is not None else {}
    names = list(versions) or list(ctx.param("versions"))
    result = FigureResult(files=draw_footfall(ctx, runs))
    found = {r.entry.name: version_of(r, ctx) for r in runs if r.run is not None}
    result.measured = found
    text = "both mirror versions at 15 mV: " + " and ".join(
        f"{n} ({' + '.join('+'.join(p) for p in pairs)})" for n, pairs in versions.items())
    if len(found) < len(runs):
        result.claims.append(ctx.missing_claim(text, names, runs))
    else:
        walked = [found[r.entry.name]["version"] for r in runs]
        result.claims.append(ctx.claim(text, names, walked, "every pair's synchrony ≥ 0.7",
                                       sorted(walked) == sorted(names)))
    for r in runs:
        if r.run is None:
            continue
        v = found[r.entry.name]["version"]
        result.claims.append(ctx.claim(f"{r.entry.name}: walks one tetrapod version", "one of " + " / ".join(names),
                                       v, "every pair's synchrony ≥ 0.7", v in names))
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
