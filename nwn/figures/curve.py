"""Fig 6: curve walking — body path, stance foot trajectories in the body frame, footfall, claims."""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.coordination import fit_circle, heading_crossing_time
from analysis.figure_plots import BarPanel, curve_figure
from analysis.gait import leg_steps
from analysis.run_dir import Run
from simulate.bodies.kinematics import FootKinematics

from .base import FigureContext, FigureResult

__all__ = ["build", "stance_feet"]

#: Every how many samples a stance foot point is drawn (100 Hz traces: 20 points per second).
FOOT_STRIDE = 5


def _span(run: Run, window: tuple[float, float] | None) -> slice:
    if window is None:
        return slice(0, run.t.size)
    lo, hi = (int(np.searchsorted(run.t, w)) for w in window)
    return slice(lo, max(hi, lo + 2))


def stance_feet(run: Run, span: slice, kin: FootKinematics) -> dict[str, np.ndarray]:
    """Per leg, the (x, y) body-frame foot points of the stance samples in ``span``.

    Parameters
    ----------
    run : Run
    span : slice
    kin : FootKinematics

    Returns
    -------
    dict of str to numpy.ndarray
    """
    joints = run.get("joint_pos")[span][::FOOT_STRIDE]
    stance = ~run.get("swing")[span][::FOOT_STRIDE]
    feet = kin.feet(joints)
    order = [kin.legs.index(leg) for leg in run.legs]
    return {leg: feet[stance[:, i], order[i], :2] for i, leg in enumerate(run.legs)}


def build(ctx: FigureContext) -> FigureResult:
    """Draw Fig 6 and check the turn time, radius, stepping of every leg and inner-leg periods.

    Parameters
    ----------
    ctx : FigureContext
        The figure's catalogue entry (runs, claim parameters, wording) and its loaded runs.

    Returns
    -------
    FigureResult
        The files drawn, the measured numbers and the claims.
    """
    runs = ctx.by_name()
    curve, straight = runs["turn"], runs["straight"]
    result = FigureResult()
    texts = _texts(ctx)
    if curve.run is None:
        result.claims = [ctx.missing_claim(text, paper, [curve]) for text, paper in texts]
        return result
    run = curve.run
    window = None if ctx.quick else tuple(float(x) for x in ctx.param("window"))
    span = _span(run, window)
    t, pos, yaw = run.t, run.get("body_pos"), run.get("body_rpy")[:, 2]
    circle = fit_circle(pos[span, :2])
    turn = heading_crossing_time(t, yaw, np.deg2rad(float(ctx.param("turn_deg"))))
    heading = float(np.unwrap(yaw)[-1] - yaw[0])
    steps = {leg: leg_steps(run.get("swing")[span][:, i], t[span], leg) for i, leg in enumerate(run.legs)}
    body = run.manifest.body
    with FootKinematics(body.posture, body.description) as kin:
        body_length = kin.body_length
        curve_feet = stance_feet(run, span, kin)
        straight_feet = {}
        if straight.run is not None:
            straight_feet = stance_feet(straight.run, ctx.window(straight), kin)
        bases = kin.leg_bases()
    # the inner legs sit on the side the body turns to (body frame: y to the left; heading > 0 turns left)
    inner = [leg for leg in run.legs if np.sign(bases[leg][1]) == np.sign(heading)]
    if ctx.draw:
        result.files = ctx.save(curve_figure(pos[:, :2], curve_feet, straight_feet, bases,
                                             BarPanel(curve.label, t, run.get("swing"), ctx.shown(run)), run.legs,
                                             run.topology.plot_order(),
                                             (circle.cx, circle.cy, circle.radius), ctx.entry.title))
    periods = {leg: s.period_mean for leg, s in steps.items()}
    result.measured = {
        "turn_time_s": turn, "heading_change_deg": float(np.rad2deg(heading)),
        "radius_m": circle.radius, "circle_rms_m": circle.rms, "body_length_m": body_length,
        "radius_body_lengths": circle.radius / body_length,
        "steps": {leg: s.n_steps for leg, s in steps.items()}, "period": periods,
        "inner_legs": inner, "window": [float(t[span][0]), float(t[span][-1])],
    }
    result.claims = _claims(ctx, result.measured, texts)
    return result


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values and np.all(np.isfinite(values)) else None


def _texts(ctx: FigureContext) -> list[tuple[str, Any]]:
    return [
        (f"a {float(ctx.param('turn_deg')):g} deg turn takes about {float(ctx.param('turn_time')):g} s",
         float(ctx.param("turn_time"))),
        (f"turning radius about {float(ctx.param('radius_body_lengths')):g} body lengths",
         float(ctx.param("radius_body_lengths"))),
        ("every leg steps", "all six"),
        ("the inner legs step with longer periods than the outer legs", "inner > outer"),
    ]


def _claims(ctx: FigureContext, m: dict[str, Any], texts: list[tuple[str, Any]]) -> list:
    (t_turn, p_turn), (t_rad, p_rad), (t_step, p_step), (t_inner, p_inner) = texts
    tol_turn, tol_rad = float(ctx.param("turn_tolerance")), float(ctx.param("radius_tolerance"))
    min_steps = int(ctx.param("min_steps"))
    inner = [m["period"][leg] for leg in m["inner_legs"]]
    outer = [m["period"][leg] for leg in m["period"] if leg not in m["inner_legs"]]
    silent = [leg for leg, n in m["steps"].items() if n < min_steps]
    inner_ok = bool(inner and outer and np.all(np.isfinite(inner)) and np.all(np.isfinite(outer))
                    and np.mean(inner) > np.mean(outer))
    return [
        ctx.claim(t_turn, p_turn, m["turn_time_s"], tol_turn,
                  bool(np.isfinite(m["turn_time_s"]) and abs(m["turn_time_s"] - p_turn) <= tol_turn)),
        ctx.claim(t_rad, p_rad, m["radius_body_lengths"], tol_rad,
                  bool(np.isfinite(m["radius_body_lengths"]) and abs(m["radius_body_lengths"] - p_rad) <= tol_rad),
                  f"radius {m['radius_m']:.2f} m, body length {m['body_length_m']:.2f} m (main-body box)"),
        ctx.claim(t_step, p_step, m["steps"], f"≥ {min_steps} swings per leg in the window", not silent,
                  f"not stepping: {', '.join(silent)}" if silent else ""),
        ctx.claim(t_inner, p_inner, {"inner": dict(zip(m["inner_legs"], inner, strict=True)),
                                     "outer_mean": _mean(outer)},
                  "mean inner period > mean outer period", inner_ok,
                  "" if inner_ok or not silent else f"no period for {', '.join(silent)} (not stepping)"),
    ]
