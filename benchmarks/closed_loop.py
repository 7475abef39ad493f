"""Closed-loop real-time factor of the 80 s walk with its physics / engine / bookkeeping split.

    .venv/bin/python benchmarks/closed_loop.py [--duration 80] [--velocity 30] [--physics-dt 0.001] [--json]

The measurement itself is nwn.bench.loop (also behind ``nwn bench --closed-loop``).
"""

from __future__ import annotations

import argparse
import json
import sys

from nwn.bench.loop import DURATION, VELOCITY, format_timing, measure


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=DURATION)
    ap.add_argument("--velocity", type=float, default=VELOCITY)
    ap.add_argument("--physics-dt", type=float, default=None, help="default: the body description's step")
    ap.add_argument("--posture", default="start")
    ap.add_argument("--json", action="store_true")
    ns = ap.parse_args(argv)
    t = measure(ns.duration, ns.velocity, ns.physics_dt, ns.posture)
    print(json.dumps(t, indent=2) if ns.json else format_timing(t))
    return 0


if __name__ == "__main__":
    sys.exit(main())
