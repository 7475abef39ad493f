"""The ``mirror`` family (Fig 4): two tetrapod walks, named by the diagonal pairs that swing together.

The versions, their pairs and names come from :mod:`analysis.tetrapod_version` and the run's
topology (in neuroWalknet the paper's D1+D2: HL+MR and ML+FR together; D3+D4: HR+ML and
MR+FL); the synchrony a version needs, the expected contralateral phases and the claims'
wording come from the figure's entry in the catalogue (``figures.yaml``).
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
    """The walked version over a run's analysed window, the per-version scores, the contralateral phase.

    Parameters
    ----------
    r : FigureRun
    ctx : FigureContext

    Returns
    -------
    dict
        ``version``, ``scores``, ``contralateral_phase``.
    """
    run = r.run
    window = ctx.window(r)
    swing = run.get("swing")[window]
    call = tetrapod_version(swing, run.legs, name_versions(tetrapod_pairings(run.topology)),
                            min_synchrony=float(ctx.param("min_synchrony")))
    phases = gait_metrics(swing, run.t[window], run.topology)["contralateral_phase"]
    contra = [phases[key] for key in (f"{b}/{a}" for a, b in run.topology.contralateral_pairs())
              if phases.get(key) is not None]
    return {"version": call.version, "scores": call.scores,
            "contralateral_phase": float(np.mean(contra)) if contra else float("nan")}


def build(ctx: FigureContext) -> FigureResult:
    """Footfall of the walks; claims: both versions appear, each walk one, contralateral phases mirror.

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
    topology = next((r.run.topology for r in runs if r.run is not None), None)
    versions = name_versions(tetrapod_pairings(topology)) if topology is not None else {}
    names = list(versions) or list(ctx.param("versions"))
    result = FigureResult(files=draw_footfall(ctx, runs))
    found = {r.entry.name: version_of(r, ctx) for r in runs if r.run is not None}
    result.measured = found
    both = ctx.wording("both_versions", items=[{"version": n, "pairs": " + ".join("+".join(p) for p in pairs)}
                                               for n, pairs in versions.items()])
    if len(found) < len(runs):
        result.claims.append(ctx.missing_claim(both.claim, names, runs))
    else:
        walked = [found[r.entry.name]["version"] for r in runs]
        result.claims.append(ctx.claim(both.claim, names, walked, both.tolerance, sorted(walked) == sorted(names)))
    for r in runs:
        if r.run is None:
            continue
        v = found[r.entry.name]["version"]
        one = ctx.wording("one_version", run=r.entry.name, names=names)
        result.claims.append(ctx.claim(one.claim, one.paper, v, one.tolerance, v in names))
    total = float(ctx.param("contralateral_sum"))
    tol = float(ctx.param("contralateral_tolerance"))
    # p and total - p are mirror images; a phase at total / 2 is its own mirror image
    mirror = ctx.wording("mirror", mirror_point=total / 2)
    if len(found) < 2:
        result.claims.append(ctx.missing_claim(mirror.claim, total, runs))
    else:
        phases = [found[r.entry.name]["contralateral_phase"] for r in runs]
        ok = bool(np.all(np.isfinite(phases)) and abs(sum(phases) - total) <= tol
                  and all(abs(p - total / 2) > tol for p in phases))
        result.claims.append(ctx.claim(mirror.claim, total, {"phases": phases, "sum": sum(phases)}, tol, ok))
    return result
