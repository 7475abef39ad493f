"""``nwn bench``: engine speed, and with ``--closed-loop`` the real-time factor of the walking loop."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .common import default_circuit


def cmd_bench(ns: argparse.Namespace) -> int:
    from nwn.bench import format_results, run_benchmarks

    if ns.closed_loop:
        from nwn.bench_loop import run_closed_loop_benchmark

        return run_closed_loop_benchmark(ns)
    circuits = list(ns.circuit or [])
    if not circuits and not ns.synthetic_only:
        circuits.append(default_circuit())
    results = run_benchmarks([Path(c) for c in circuits], ticks=ns.ticks)
    print(json.dumps(results, indent=2) if ns.json else format_results(results))
    return 0


def register(sub) -> None:
    """Add ``bench`` to the ``nwn`` subcommands."""
    p = sub.add_parser("bench", help="engine speed: synthetic six-leg circuit and neuroWalknet, fast vs naive")
    p.add_argument("--circuit", action="append", help="also benchmark this circuit file (repeatable)")
    p.add_argument("--synthetic-only", action="store_true", help="only the synthetic circuit")
    p.add_argument("--ticks", type=int, default=200, help="control ticks per timing (default 200)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--closed-loop", action="store_true", help="closed-loop real-time factor with the robot")
    p.set_defaults(func=cmd_bench)

