"""Closed-loop real-time factor: the 80 s forward walk on PyBullet Hector, with its time split.

Simulated seconds per wall second, and the shares of physics (body step + observation), neural
engine (one compiled tick per control tick) and bookkeeping (binding, recording, trace). The
run directory is not written: this measures the loop, not the disk.

    .venv/bin/python benchmarks/closed_loop.py [--duration 80] [--velocity 30] [--physics-dt 0.002] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nwn_dsl import compile_circuit  # noqa: E402
from simulate.bodies import PyBulletHector  # noqa: E402
from simulate.cli import default_circuit  # noqa: E402
from simulate.runner import Runner  # noqa: E402

TARGET = 10.0


def measure(duration: float, velocity: float, physics_dt: float | None, posture: str) -> dict:
    compiled = compile_circuit(default_circuit())
    with PyBulletHector(posture=posture, physics_dt=physics_dt) as body:
        runner = Runner(compiled, body, {"velocity": velocity})
        runner.run(0.1)  # load the compiled kernels before timing
        result = runner.run(duration)
        timing = result.timing.to_dict(result.duration)
        timing["physics_dt"] = body.physics_dt
    timing["duration"] = duration
    timing["velocity"] = velocity
    timing["load_average"] = os.getloadavg()[0]
    return timing


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=80.0)
    ap.add_argument("--velocity", type=float, default=30.0)
    ap.add_argument("--physics-dt", type=float, default=None, help="default: the body's 1 ms")
    ap.add_argument("--posture", default="default")
    ap.add_argument("--json", action="store_true")
    ns = ap.parse_args(argv)
    t = measure(ns.duration, ns.velocity, ns.physics_dt, ns.posture)
    if ns.json:
        print(json.dumps(t, indent=2))
    else:
        share = t["share"]
        print(f"closed loop, {t['duration']:g} s at {t['velocity']:g} mV, physics step {t['physics_dt'] * 1e3:g} ms: "
              f"{t['total_s']:.2f} s wall, {t['real_time_factor']:.1f}x real time (target {TARGET:g}x)")
        print(f"  physics {t['physics_s']:.2f} s ({share['physics']:.0%}), neural engine {t['neural_s']:.2f} s "
              f"({share['neural']:.0%}), bookkeeping {t['bookkeeping_s']:.2f} s ({share['bookkeeping']:.0%}); "
              f"load average {t['load_average']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
