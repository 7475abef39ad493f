"""Motor-neuron figures (Figs 8-10, S4): black bars where a channel exceeds the legend's threshold.

* ``build_deafferented`` (Fig 8): bursts of the frozen, pilocarpine-driven legs; the in-phase
  runs, the anti-phase run, the burst period and the levator : depressor ratio.
* ``build_borgmann`` (Fig 9, S4): one walking leg, the others deafferented; the ipsilateral legs'
  bursts against the walking leg's stance, the contralateral legs among themselves.
* ``build_saxler`` (Fig 10): standing legs of a walking robot; phase to a walking neighbour's
  stance, bursts per step cycle, and standing legs in phase with each other.

The channel, threshold, legs, runs, expected values and tolerances of every claim, and the
claims' wording, come from the figure's entry in the catalogue (``figures.yaml``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from analysis.coordination import LockStat, bursts_per_cycle, lock_to_reference, stance_onsets
from analysis.deafferented import activity, deafferented_metrics
from analysis.events import circular_distance, relative_phase, rising_edges
from analysis.figure_plots import BarPanel, bar_panels
from analysis.run_dir import Run

from .base import FigureContext, FigureResult, FigureRun

__all__ = ["build_borgmann", "build_deafferented", "build_saxler", "draw_activity"]


def _active(ctx: FigureContext, run: Run, merge_gap: float = 0.0) -> np.ndarray:
    """[T, legs] activity of the figure's channel above its threshold (float32 comparison);
    gaps shorter than ``merge_gap`` s are closed (one burst, not threshold chatter)."""
    mn = run.get("mn")
    gap = int(round(merge_gap / run.dt))
    return activity(mn, float(ctx.param("threshold")), min_gap=gap)[:, :, run.channel_index(str(ctx.param("channel")))]


def draw_activity(ctx: FigureContext, runs: Sequence[FigureRun]) -> list[str]:
    """Panels of the figure's motor-neuron channel, black above the threshold.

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
    panels, legs, order = [], (), ()
    for r in runs:
        if r.run is None or r.run.get("mn") is None:
            continue
        panels.append(BarPanel(r.label, r.run.t, _active(ctx, r.run), ctx.shown(r.run)))
        legs, order = r.run.legs, r.run.topology.plot_order()
    if not panels:
        return []
    title = f"{ctx.entry.title} ({ctx.param('channel')} > {float(ctx.param('threshold')):g} mV)"
    fig = bar_panels(panels, legs, order, title)
    return ctx.save(fig)


def _onsets(ctx: FigureContext, run: Run, window: slice) -> dict[str, np.ndarray]:
    act = _active(ctx, run)[window]
    t = run.t[window]
    return {leg: t[rising_edges(act[:, i])] for i, leg in enumerate(run.legs)}


def _lock_dict(stat: LockStat) -> dict[str, float]:
    return {"phase": stat.phase, "concentration": stat.concentration, "period_ratio": stat.period_ratio}


# -- Fig 8 ------------------------------------------------------------------------------------


def build_deafferented(ctx: FigureContext) -> FigureResult:
    """Motor panels and the claims: runs in phase, the anti-phase run, period, levator : depressor.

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
    result = FigureResult(files=draw_activity(ctx, runs))
    tol = float(ctx.param("phase_tolerance"))
    by_name = {r.entry.name: r for r in runs}
    reports = {}
    for r in runs:
        if r.run is None:
            continue
        w = ctx.window(r)
        reports[r.entry.name] = deafferented_metrics(r.run.get("mn")[w], r.run.t[w], r.run.topology,
                                                     threshold=float(ctx.param("threshold")),
                                                     phase_channel=str(ctx.param("channel")))
    result.measured = {name: _burst_numbers(rep, ctx) for name, rep in reports.items()}
    for name in ctx.param("in_phase"):
        if name not in reports:
            words = ctx.wording("in_phase", run=name, reference="the reference leg")
            result.claims.append(ctx.missing_claim(words.claim, words.paper, [by_name[name]]))
            continue
        words = ctx.wording("in_phase", run=name, reference=reports[name].reference)
        phases = {leg: lb.phase.mean for leg, lb in reports[name].legs.items()}
        locked, why = _locked(ctx, reports[name])
        result.claims.append(ctx.claim(words.claim, words.paper, phases, words.tolerance,
                                       reports[name].all_in_phase(tol) and locked, why))
    result.claims.append(_antiphase_claim(ctx, by_name[str(ctx.param("antiphase"))], reports, tol))
    result.claims += _period_claims(ctx, runs, reports)
    return result


def _burst_numbers(report, ctx: FigureContext) -> dict[str, Any]:
    channel = str(ctx.param("channel"))
    return {
        "period": {leg: lb.channels[channel].period_mean for leg, lb in report.legs.items()},
        "phase": {leg: lb.phase.mean for leg, lb in report.legs.items()},
        "phase_concentration": {leg: lb.phase.concentration for leg, lb in report.legs.items()},
        "period_spread": _spread([lb.channels[channel].period_mean for lb in report.legs.values()]),
        "contralateral_phase": {k: v.mean for k, v in report.contralateral_phase.items()},
        "lev_dep": {leg: lb.duty_ratio for leg, lb in report.legs.items()},
    }


def _spread(periods: Sequence[float]) -> float:
    """(max − min) / mean of the legs' burst periods (NaN when a leg has none)."""
    arr = np.asarray(periods, dtype=float)
    return float((arr.max() - arr.min()) / arr.mean()) if arr.size and np.all(np.isfinite(arr)) else float("nan")


def _locked(ctx: FigureContext, report) -> tuple[bool, str]:
    """Every leg phase-locked to the reference: its phase concentration at least ``lock_concentration``
    and the legs' periods within ``lock_period_spread`` of each other (a drifting pair passes
    through every phase, so its mean phase, even one of 0.5, means nothing); and why not."""
    channel = str(ctx.param("channel"))
    minimum, largest = float(ctx.param("lock_concentration")), float(ctx.param("lock_period_spread"))
    concentration = min((lb.phase.concentration for lb in report.legs.values()), default=float("nan"))
    spread = _spread([lb.channels[channel].period_mean for lb in report.legs.values()])
    if np.isfinite(concentration) and concentration >= minimum and np.isfinite(spread) and spread <= largest:
        return True, ""
    return False, (f"not phase-locked: lowest phase concentration {concentration:.2f} (needs {minimum:g}), "
                   f"period spread {spread:.4f} (at most {largest:g})")


def _antiphase_claim(ctx: FigureContext, r: FigureRun, reports: dict, tol: float):
    words = ctx.wording("antiphase", run=r.entry.name)
    text = words.claim
    expected = {side: float(ctx.param("antiphase_phases")[side]) for side in ("ipsilateral", "contralateral")}
    if r.entry.name not in reports:
        return ctx.missing_claim(text, expected, [r])
    rep = reports[r.entry.name]
    w = ctx.window(r)
    onsets = _onsets(ctx, r.run, w)
    ipsi = {f"{post}/{ant}": relative_phase(onsets[ant], onsets[post]).mean
            for ant, post in r.run.topology.ipsilateral_pairs()}
    contra = {k: v.mean for k, v in rep.contralateral_phase.items()}
    phases_ok = all(np.isfinite(v) and circular_distance(v, expected["ipsilateral"]) <= tol for v in ipsi.values()) \
        and all(np.isfinite(v) and abs(v - expected["contralateral"]) <= tol for v in contra.values())
    locked, why = _locked(ctx, rep)
    ok = phases_ok and locked
    note = "" if ok else why if phases_ok else (ctx.entry.notes or "")
    return ctx.claim(text, expected, {"ipsilateral": ipsi, "contralateral": contra}, words.tolerance or tol, ok, note)


def _period_claims(ctx: FigureContext, runs: Sequence[FigureRun], reports: dict) -> list:
    channel = str(ctx.param("channel"))
    period_words, ratio_words = ctx.wording("period"), ctx.wording("lev_dep")
    if len(reports) < len(runs):
        return [ctx.missing_claim(period_words.claim, ctx.param("period"), runs)]
    periods = [lb.channels[channel].period_mean for rep in reports.values() for lb in rep.legs.values()]
    ratios = [lb.duty_ratio for rep in reports.values() for lb in rep.legs.values()]
    period, ptol = float(ctx.param("period")), float(ctx.param("period_tolerance"))
    ratio, rtol = float(ctx.param("lev_dep")), float(ctx.param("lev_dep_tolerance"))
    lo, hi = _range(periods)
    lo_r, hi_r = _range(ratios)
    return [
        ctx.claim(period_words.claim, period, {"min": lo, "max": hi}, ptol,
                  abs(lo - period) <= ptol and abs(hi - period) <= ptol,
                  "" if abs(hi - period) <= ptol else period_words.note or ""),
        ctx.claim(ratio_words.claim, ratio, {"min": lo_r, "max": hi_r}, rtol,
                  abs(lo_r - ratio) <= rtol and abs(hi_r - ratio) <= rtol),
    ]


def _range(values: Sequence[float]) -> tuple[float, float]:
    """Smallest and largest finite value (NaN, NaN when there is none)."""
    arr = np.asarray(values, dtype=float)
    arr = arr[np.isfinite(arr)]
    return (float(arr.min()), float(arr.max())) if arr.size else (float("nan"), float("nan"))


# -- Fig 9 and S4 -----------------------------------------------------------------------------


def build_borgmann(ctx: FigureContext) -> FigureResult:
    """Motor panels; per run the ipsilateral lock to the walking leg and contralateral sync.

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
    result = FigureResult(files=draw_activity(ctx, runs))
    walking = str(ctx.param("walking_leg"))
    ipsi, contra = list(ctx.param("ipsilateral")), list(ctx.param("contralateral"))
    tol, ptol = float(ctx.param("phase_tolerance")), float(ctx.param("period_tolerance"))
    concentration = float(ctx.param("min_concentration"))
    for r in runs:
        words_i, words_c = ctx.wording("ipsilateral", run=r.short), ctx.wording("contralateral", run=r.short)
        if r.run is None:
            result.claims += [ctx.missing_claim(words_i.claim, words_i.paper, [r]),
                              ctx.missing_claim(words_c.claim, words_c.paper, [r])]
            continue
        w = ctx.window(r)
        ref = stance_onsets(r.run.get("swing")[w][:, r.run.leg_index(walking)], r.run.t[w])
        onsets = _onsets(ctx, r.run, w)
        locks = {leg: lock_to_reference(ref, onsets[leg]) for leg in r.run.legs if leg != walking}
        among = {f"{leg}/{contra[0]}": relative_phase(onsets[contra[0]], onsets[leg]) for leg in contra[1:]}
        result.measured[r.entry.name] = {
            f"{walking}_period": float(np.mean(np.diff(ref))) if ref.size > 1 else float("nan"),
            "lock_to_stance": {leg: _lock_dict(s) for leg, s in locks.items()},
            "contralateral": {k: {"phase": v.mean, "concentration": v.concentration} for k, v in among.items()},
        }
        result.claims.append(ctx.claim(words_i.claim, words_i.paper,
                                       {leg: _lock_dict(locks[leg]) for leg in ipsi},
                                       {"phase": tol, "period": ptol},
                                       all(locks[leg].in_phase(tol, ptol) for leg in ipsi)))
        ok = all(np.isfinite(v.mean) and circular_distance(v.mean, 0.0) <= tol and v.concentration >= concentration
                 for v in among.values())
        result.claims.append(ctx.claim(words_c.claim, words_c.paper, {k: v.mean for k, v in among.items()}, tol, ok))
        weakest = ctx.claims().get("weakest")
        if weakest:
            margin = float(ctx.param("weakest_margin"))
            conc = {leg: s.concentration for leg, s in locks.items()}
            others = [v for k, v in conc.items() if k != weakest]
            least = bool(np.isfinite(conc.get(weakest, np.nan)) and all(conc[weakest] < v - margin for v in others))
            tied = [k for k, v in conc.items() if k != weakest and abs(v - conc.get(weakest, np.nan)) <= margin]
            words = ctx.wording("weakest", run=r.short, tied=tied)
            result.claims.append(ctx.claim(words.claim, weakest, conc, words.tolerance, least,
                                           words.note if tied else ""))
    return result


# -- Fig 10 -----------------------------------------------------------------------------------


def build_saxler(ctx: FigureContext) -> FigureResult:
    """Motor panels and the three standing-leg claims of the catalogue.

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
    by_name = {r.entry.name: r for r in runs}
    result = FigureResult(files=draw_activity(ctx, runs))
    tol = float(ctx.param("phase_tolerance"))
    concentration = float(ctx.param("min_concentration"))
    for name, pairs in (ctx.claims().get("with_stance") or {}).items():
        r = by_name[name]
        words = ctx.wording("with_stance", run=name, items=[{"leg": a, "reference": b} for a, b in pairs])
        if r.run is None:
            result.claims.append(ctx.missing_claim(words.claim, words.paper, [r]))
            continue
        w = ctx.window(r)
        onsets = _onsets(ctx, r.run, w)
        swing = r.run.get("swing")[w]
        locks = {f"{a}/{b}": lock_to_reference(stance_onsets(swing[:, r.run.leg_index(b)], r.run.t[w]), onsets[a])
                 for a, b in pairs}
        result.measured[name] = {k: _lock_dict(v) for k, v in locks.items()}
        ok = all(np.isfinite(v.phase) and circular_distance(v.phase, 0.0) <= tol and v.concentration >= concentration
                 for v in locks.values())
        result.claims.append(ctx.claim(words.claim, words.paper, result.measured[name], tol, ok))
    bimodal = ctx.claims().get("bimodal") or {}
    if bimodal:
        target, btol = float(ctx.param("bursts_per_cycle")), float(ctx.param("bursts_tolerance"))
    for name, spec in bimodal.items():
        r = by_name[name]
        ref_leg, legs = str(spec["reference"]), list(spec["legs"])
        text = ctx.wording("bimodal", run=name, legs=legs, reference=ref_leg).claim
        if r.run is None:
            result.claims.append(ctx.missing_claim(text, target, [r]))
            continue
        w = ctx.window(r)
        ref = stance_onsets(r.run.get("swing")[w][:, r.run.leg_index(ref_leg)], r.run.t[w])
        act = _active(ctx, r.run, float(ctx.param("merge_gap")))[w]
        counts = {leg: bursts_per_cycle(ref, act[:, r.run.leg_index(leg)], r.run.t[w]) for leg in legs}
        result.measured[name] = {"bursts_per_cycle": counts}
        ok = all(np.isfinite(c) and abs(c - target) <= btol for c in counts.values())
        result.claims.append(ctx.claim(text, target, counts, btol, ok))
    for name, pairs in (ctx.claims().get("together") or {}).items():
        r = by_name[name]
        words = ctx.wording("together", run=name, items=[{"leg": a, "other": b} for a, b in pairs])
        if r.run is None:
            result.claims.append(ctx.missing_claim(words.claim, words.paper, [r]))
            continue
        onsets = _onsets(ctx, r.run, ctx.window(r))
        stats = {f"{a}/{b}": relative_phase(onsets[b], onsets[a]) for a, b in pairs}
        result.measured.setdefault(name, {})["phase"] = {k: {"phase": v.mean, "concentration": v.concentration}
                                                         for k, v in stats.items()}
        ok = all(np.isfinite(v.mean) and circular_distance(v.mean, 0.0) <= tol and v.concentration >= concentration
                 for v in stats.values())
        result.claims.append(ctx.claim(words.claim, words.paper, {k: v.mean for k, v in stats.items()}, tol, ok))
    return result
