"""The eight-velocity walking acceptance sweep (paper Fig 3): one run directory per velocity.

Prints a markdown table (period, duty, gait class, legs in swing, contralateral phases, net speed,
fell) of the steady state, analysed from half the run on so the start-up transient does not
count. docs/body.md quotes its output. Speed is net displacement per second (the path length of
the COM also counts its sway).

    .venv/bin/python studies/gait_sweep.py --out runs/sweep [--posture default] [--physics-dt 0.002]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from analysis import analyze
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import RunSpec, default_circuit
from simulate.runner import Schedule

#: (velocity mV, duration s) of the acceptance runs.
SWEEP = ((50, 80), (40, 80), (30, 80), (25, 80), (20, 80), (15, 80), (10, 150), (8, 300))


def row(velocity: float, summary: dict, posture: str, rtf: float) -> str:
    gait = summary.get("gait") or {}
    body = summary.get("body") or {}
    legs = (gait.get("legs") or {}).values()
    periods = [leg["period_mean"] for leg in legs if leg.get("period_mean") is not None]
    duties = [leg["duty_factor"] for leg in legs if leg.get("duty_factor") is not None]
    period = f"{np.mean(periods):.2f}" if periods else "-"
    duty = f"{np.mean(duties):.2f}" if duties else "-"
    swing = "/".join(f"{x:.2f}" for x in (gait.get("swing_count_fractions") or [])[:4])
    contra = [v for v in (gait.get("contralateral_phase") or {}).values() if v is not None]
    contra_text = "/".join(f"{v:.2f}" for v in contra) or "-"
    speed = body.get("net_speed")
    fell = "yes" if body.get("fell") else "no"
    win = summary["window"]
    return (f"| {velocity:g} | {posture} | {win['t_start']:.0f}–{win['t_end']:.0f} | {period} | {duty} | "
            f"{gait.get('gait_class', '-')} | {swing} | {contra_text} | "
            f"{speed if speed is None else f'{speed:.4f}'} | {body.get('displacement', 0):.2f} | "
            f"{np.degrees(body.get('heading_change') or 0):+.0f} | {fell} | {rtf:.1f} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/sweep", help="folder for the run directories")
    ap.add_argument("--posture", default="start", help="initial posture (default: start, as nwn run)")
    ap.add_argument("--physics-dt", type=float, default=None)
    ap.add_argument("--velocities", type=float, nargs="*", help="subset of the sweep's velocities")
    ap.add_argument("--reanalyze", action="store_true", help="only re-read existing run directories")
    ns = ap.parse_args(argv)
    root = Path(ns.out)
    print("| mV | posture | window s | period s | duty | gait | legs in swing 0/1/2/3 | contralateral F/M/H | "
          "net speed m/s | displacement m | heading ° | fell | RTF |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for velocity, duration in SWEEP:
        if ns.velocities and velocity not in ns.velocities:
            continue
        out = root / f"walk-{velocity:g}mV-{ns.posture}"
        if ns.reanalyze:
            rtf = json.loads((out / "manifest.json").read_text()).get("real_time_factor", float("nan"))
        else:
            config = RunSpec(circuit=default_circuit(), velocity=Schedule.parse(velocity),
                                      duration=duration, posture=ns.posture, physics_dt=ns.physics_dt)
            _, manifest, _ = run_experiment(config, out, force=True, quiet=True)
            rtf = manifest["real_time_factor"]
        summary = analyze(out, t_start=duration / 2, quiet=True)
        print(row(velocity, summary, ns.posture, rtf), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
