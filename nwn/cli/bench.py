"""``nwn bench``: engine speed, closed-loop real-time factor and the CLI overhead of a run.

Without options every figure of issue 11 is measured: the engine table (synthetic circuit and
neuroWalknet, fast against naive, single copy and batches), the closed loop at the body's
physics step and at the authors' reference step, and the overhead of a 3 s ``nwn run``.
``--sweep`` measures sweep throughput (nwn.bench.sweep).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .common import default_circuit

__all__ = ["register"]


def cmd_bench(ns: argparse.Namespace) -> int:
    from nwn.bench.engine import figures, format_figures, format_results, run_benchmarks

    if ns.sweep:
        return cmd_bench_sweep(ns)
    if ns.closed_loop:
        from nwn.bench.loop import closed_loop_benchmarks, format_timing

        results = closed_loop_benchmarks(ns.duration)
        print(json.dumps(results, indent=2) if ns.json else "\n".join(format_timing(t) for t in results))
        return 0
    circuits = list(ns.circuit or [])
    if not circuits and not ns.synthetic_only:
        circuits.append(default_circuit())
    engine = run_benchmarks([Path(c) for c in circuits], ticks=ns.ticks)
    if ns.engine or ns.synthetic_only:
        print(json.dumps(engine, indent=2) if ns.json else format_results(engine))
        return 0
    from nwn.bench.loop import format_timing, measure, variants
    from nwn.bench.startup import format_cli, measure_cli

    loops = [measure(ns.duration, **variant) for variant in variants()]
    cli = measure_cli()
    summary = figures(engine, loops, cli)
    if ns.json:
        print(json.dumps({"figures": summary, "engine": engine, "closed_loop": loops, "cli": cli}, indent=2))
    else:
        print("\n".join([format_results(engine), *(format_timing(t) for t in loops), format_cli(cli),
                         format_figures(summary)]))
    return 0


def cmd_bench_sweep(ns: argparse.Namespace) -> int:
    """``nwn bench --sweep``: sweep throughput (see nwn.bench.sweep)."""
    from nwn.bench.sweep import format_sweep_results, run_sweep_benchmark

    results = run_sweep_benchmark(ns.sweep_duration, ns.sweep_duration, ns.sweep_repeats)
    print(json.dumps(results, indent=2) if ns.json else format_sweep_results(results))
    return 0


def register(sub) -> None:
    """Add ``bench`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("bench", help="speed: neural engine (fast vs naive), closed loop, CLI overhead of a run")
    p.add_argument("--circuit", action="append", help="also benchmark this circuit file (repeatable)")
    p.add_argument("--synthetic-only", action="store_true", help="only the engine table of the synthetic circuit")
    p.add_argument("--engine", action="store_true", help="only the engine table")
    p.add_argument("--ticks", type=int, default=200, help="control ticks per engine timing (default 200)")
    p.add_argument("--duration", type=float, default=80.0, metavar="S",
                   help="simulated seconds of the closed-loop walk (default 80)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--closed-loop", action="store_true", help="only the closed-loop real-time factor")
    p.add_argument("--sweep", action="store_true",
                   help="sweep throughput: runs/min of 4 walks with 1 and 2 workers, 16 frozen points batched or not")
    p.add_argument("--sweep-duration", type=float, default=30.0, metavar="S",
                   help="simulated seconds per run of --sweep (default 30)")
    p.add_argument("--sweep-repeats", type=int, default=2, metavar="N",
                   help="times each sweep of --sweep runs, alternating (default 2)")
    p.set_defaults(func=cmd_bench)
