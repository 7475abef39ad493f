"""Footfall figures of walking runs (Figs 3 and 7, S2, S3): panels, gait classes, speeds, sequences.

Which claims a figure makes is read from its catalogue entry: ``gait`` (expected class per
run), ``speed_order`` (runs in the order their speed must rise), ``sequence`` (runs whose
ipsilateral swings must run hind → middle → front), ``stable`` (runs that must settle into a
regular pattern) and ``settle`` (runs the paper says need longer than the given time).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from analysis.body import body_metrics
from analysis.coordination import increasing, sequence_span
from analysis.figure_plots import BarPanel, bar_panels
from analysis.gait import classify_gait, gait_metrics, swing_onsets
from analysis.run_dir import Run
from analysis.topology import Topology

from .base import Claim, FigureContext, FigureResult, FigureRun

__all__ = ["build", "chains", "draw_footfall", "settle_time", "walk_metrics"]

#: Width (s) and step (s) of the sliding windows that date when a pattern settles.
SETTLE_WIDTH = 80.0
SETTLE_STEP = 10.0


def chains(topology: Topology) -> list[tuple[str, ...]]:
    """Each side's legs from the back to the front (hind, middle, front): the claimed swing order.

    Parameters
    ----------
    topology : Topology

    Returns
    -------
    list of tuple of str
    """
    return [tuple(reversed(topology.chain(side))) for side in topology.sides]


def walk_metrics(run: Run, window: slice) -> dict[str, Any]:
    """Gait, periods, speed, contralateral phases, 3L1 and sequence spans of a run over ``window``.

    Parameters
    ----------
    run : Run
    window : slice

    Returns
    -------
    dict
    """
    t = run.t[window]
    swing = run.get("swing")[window]
    gait = gait_metrics(swing, t, run.topology)
    periods = [leg["period_mean"] for leg in gait["legs"].values()]
    cvs = [leg["period_std"] / leg["period_mean"] if leg["period_mean"] else float("nan")
           for leg in gait["legs"].values()]
    out: dict[str, Any] = {
        "gait_class": gait["gait_class"],
        "ground_class": gait["ground_class"],
        "period_mean": _nanmean(periods),
        "period_cv_max": float(np.nanmax(cvs)) if np.isfinite(cvs).any() else float("nan"),
        "min_steps": int(min(leg["n_steps"] for leg in gait["legs"].values())),
        "duty_mean": _nanmean([leg["duty_factor"] for leg in gait["legs"].values()]),
        "contralateral_phase": gait["contralateral_phase"],
        "lag_3L1": gait["lag_3L1"]["mean"],
        "pair_synchrony": gait["gait_evidence"].get("pair_synchrony"),
        "window": [float(t[0]), float(t[-1])],
    }
    pos = run.get("body_pos")
    if pos is not None:
        rpy = run.get("body_rpy")
        body = body_metrics(t, pos[window], None if rpy is None else rpy[window], run.manifest.body.robustness.fall)
        out["net_speed"] = body.net_speed
        out["fell"] = body.fell
    onsets = dict(zip(run.legs, swing_onsets(swing, t), strict=True))
    links = [c for c in chains(run.topology) if len(c) > 1]
    out["sequence_span"] = {"-".join(c): sequence_span([onsets[leg] for leg in c]) for c in links}
    # the same chains front to back: a span <= 1 here reads as a front → middle → hind wave
    out["reverse_sequence_span"] = {"-".join(reversed(c)): sequence_span([onsets[leg] for leg in reversed(c)])
                                    for c in links}
    return out


def _nanmean(values: Sequence[float]) -> float:
    arr = np.asarray(values, dtype=float)
    return float(np.mean(arr[np.isfinite(arr)])) if np.isfinite(arr).any() else float("nan")


def settle_time(run: Run, final: str, width: float = SETTLE_WIDTH, step: float = SETTLE_STEP) -> float:
    """Start of the earliest sliding window from which every later window has gait class ``final``.

    Parameters
    ----------
    run : Run
    final : str
    width, step : float, optional
        Window length and step (s).

    Returns
    -------
    float
        NaN when the last window is not of that class (the pattern did not settle in the run).
    """
    t = run.t
    swing = run.get("swing")
    starts = np.arange(float(t[0]), float(t[-1]) - width + 1e-9, step)
    classes = []
    for s in starts:
        w = slice(int(np.searchsorted(t, s)), int(np.searchsorted(t, s + width)))
        classes.append(classify_gait(swing[w], run.topology).name)
    if not classes or classes[-1] != final:
        return float("nan")
    first = len(classes) - 1
    while first > 0 and classes[first - 1] == final:
        first -= 1
    return float(starts[first])


def draw_footfall(ctx: FigureContext, runs: Sequence[FigureRun]) -> list[str]:
    """The figure's footfall panels (black = swing), the shown span of each run.

    Parameters
    ----------
    ctx : FigureContext
    runs : sequence of FigureRun

    Returns
    -------
    list of str
        File names written in the output folder (``<id>.png``, ``<id>.svg``); empty when no run
        has the data (or the figure is not drawn: ``ctx.draw`` False).
    """
    if not ctx.draw:
        return []
    panels = []
    legs: Sequence[str] = ()
    order: Sequence[str] = ()
    for r in runs:
        if r.run is None or r.run.get("swing") is None:
            continue
        panels.append(BarPanel(r.label, r.run.t, r.run.get("swing"), ctx.shown(r.run)))
        legs, order = r.run.legs, r.run.topology.plot_order()
    if not panels:
        return []
    fig = bar_panels(panels, legs, order, ctx.entry.title)
    return ctx.save(fig)


def build(ctx: FigureContext) -> FigureResult:
    """Draw the footfall panels and check the figure's walking claims (gait, speed order, sequence, stability).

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
    result = FigureResult(files=draw_footfall(ctx, runs))
    metrics = {r.entry.name: walk_metrics(r.run, ctx.window(r)) for r in runs if r.run is not None}
    by_name = {r.entry.name: r for r in runs}
    result.measured = metrics
    claims = ctx.claims()
    for name, expected in (claims.get("gait") or {}).items():
        result.claims.append(_gait_claim(ctx, by_name[name], expected, metrics.get(name)))
    if "speed_order" in claims:
        result.claims.append(_speed_claim(ctx, [by_name[n] for n in claims["speed_order"]], metrics))
    for name in claims.get("sequence") or []:
        result.claims.append(_sequence_claim(ctx, by_name[name], metrics.get(name)))
    for name in claims.get("stable") or []:
        result.claims.append(_stable_claim(ctx, by_name[name], metrics.get(name)))
    for name, after in (claims.get("settle") or {}).items():
        result.claims.append(_settle_claim(ctx, by_name[name], float(after), metrics.get(name)))
    return result


def _gait_claim(ctx: FigureContext, r: FigureRun, expected: str, m: dict | None) -> Claim:
    text = f"{r.short}: {expected} gait"
    if m is None:
        return ctx.missing_claim(text, expected, [r])
    note = "" if m["gait_class"] == expected else f"legs-on-ground class {m['ground_class']}"
    return ctx.claim(text, expected, m["gait_class"], "analysis gait class", m["gait_class"] == expected, note)


def _speed_claim(ctx: FigureContext, runs: list[FigureRun], metrics: dict) -> Claim:
    text = "speed rises with the velocity input (" + " < ".join(r.entry.name for r in runs) + ")"
    if any(r.run is None for r in runs):
        return ctx.missing_claim(text, "rising", runs)
    speeds = [metrics[r.entry.name].get("net_speed", float("nan")) for r in runs]
    return ctx.claim(text, "rising", {r.entry.name: s for r, s in zip(runs, speeds, strict=True)},
                     "strictly increasing net speed", increasing(speeds))


def _sequence_claim(ctx: FigureContext, r: FigureRun, m: dict | None) -> Claim:
    tol = float(ctx.param("sequence_tolerance"))
    text = f"{r.short}: ipsilateral swings run hind → middle → front"
    if m is None:
        return ctx.missing_claim(text, "hind-middle-front", [r])
    spans = m["sequence_span"]
    holds = bool(spans) and all(s is not None and np.isfinite(s) and s <= 1.0 + tol for s in spans.values())
    return ctx.claim(text, "hind-middle-front", {k: v for k, v in spans.items()},
                     f"one pass hind → front spans ≤ {1 + tol:g} cycles", holds)


def _stable_claim(ctx: FigureContext, r: FigureRun, m: dict | None) -> Claim:
    cv = float(ctx.param("max_period_cv"))
    text = f"{r.short}: a stable pattern (every leg steps, regular periods)"
    if m is None:
        return ctx.missing_claim(text, "stable", [r])
    holds = m["min_steps"] >= 2 and np.isfinite(m["period_cv_max"]) and m["period_cv_max"] <= cv
    return ctx.claim(text, "stable", {"period_cv_max": m["period_cv_max"], "gait_class": m["gait_class"]},
                     f"period CV ≤ {cv:g} per leg", holds)


def _settle_claim(ctx: FigureContext, r: FigureRun, after: float, m: dict | None) -> Claim:
    expected = (ctx.claims().get("gait") or {}).get(r.entry.name, "pentapod")
    text = f"{r.short}: the stable {expected} appears only after more than {after:g} s"
    if m is None or r.run is None:
        return ctx.missing_claim(text, f"> {after:g} s", [r])
    settled = settle_time(r.run, expected)
    holds = not np.isfinite(settled) or settled + SETTLE_WIDTH > after
    return ctx.claim(text, f"> {after:g} s", {"settled_window_start_s": settled, "window_s": SETTLE_WIDTH},
                     f"first {SETTLE_WIDTH:g}-s window of the final class", holds,
                     "" if holds else "our robot settles sooner from the start posture (docs/experiments.md)")
