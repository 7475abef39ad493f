"""``nwn bench``: engine speed, and with ``--closed-loop`` the real-time factor of the walking loop."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .common import default_circuit


def cmd_bench(ns: argparse.Namespace) -> int:
    from nwn.bench import format_results, run_benchmarks

    if ns.sweep:
        return cmd_bench_sweep(ns)
    if ns.closed_loop:
        from nwn.bench_loop import run_closed_loop_benchmark

        return run_closed_loop_benchmark(ns)
    circuits = list(ns.circuit or [])
    if not circuits and not ns.synthetic_only:
        circuits.append(default_circuit())
    results = run_benchmarks([Path(c) for c in circuits], ticks=ns.ticks)
    print(json.dumps(results, indent=2) if ns.json else format_results(results))
    return 0


def cmd_bench_sweep(ns: argparse.Namespace) -> int:
    """``nwn bench --sweep``: sweep throughput (see nwn.sweep_bench)."""
    from nwn.sweep_bench import format_sweep_results, run_sweep_benchmark

    results = run_sweep_benchmark(ns.sweep_duration, ns.sweep_duration, ns.sweep_repeats)
    print(json.dumps(results, indent=2) if ns.json else format_sweep_results(results))
    return 0


def register(sub) -> None:
    """Add ``bench`` to the ``nwn`` subcommands."""
    p = sub.add_parser("bench", help="engine speed: synthetic six-leg circuit and neuroWalknet, fast vs naive")
    p.add_argument("--circuit", action="append", help="also benchmark this circuit file (repeatable)")
    p.add_argument("--synthetic-only", action="store_true", help="only the synthetic circuit")
    p.add_argument("--ticks", type=int, default=200, help="control ticks per timing (default 200)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--closed-loop", action="store_true", help="closed-loop real-time factor with the robot")
    p.add_argument("--sweep", action="store_true",
                   help="sweep throughput: runs/min of 4 walks with 1 and 2 workers, 16 frozen points batched or not")
    p.add_argument("--sweep-duration", type=float, default=30.0, metavar="S",
                   help="simulated seconds per run of --sweep (default 30)")
    p.add_argument("--sweep-repeats", type=int, default=2, metavar="N",
                   help="times each sweep of --sweep runs, alternating (default 2)")
    p.set_defaults(func=cmd_bench)

