"""The ``nwn`` command line.

Every command turns bad input into a one-line-per-problem message on stderr and exit
status 2 — never a Python traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nwn_dsl.errors import CircuitError

from .common import parse_assignments

EXIT_INPUT = 2


def _add_circuit_arguments(p: argparse.ArgumentParser, circuit_required: bool = True) -> None:
    if circuit_required:
        p.add_argument("circuit", help="circuit file (the one with 'circuit: NAME')")
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied on top, in the order given (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="override a global parameter (repeatable)")


def _compile(ns: argparse.Namespace):
    from nwn_dsl.api import compile_circuit

    return compile_circuit(ns.circuit, ns.overlay, parse_assignments(ns.set_params) or None)


# ----------------------------------------------------------------------------- commands


def cmd_validate(ns: argparse.Namespace) -> int:
    compiled = _compile(ns)
    s = compiled.summary()
    n_inst = len(s["instances"])
    print(f"{ns.circuit}: ok — {s['units']} units ({n_inst} instances), {s['synapses']} synapses, "
          f"{s['conditions']} conditions, {s['injections']} injections, {s['outputs']} outputs; "
          f"hash {s['hash'][:12]}")
    return 0


def cmd_info(ns: argparse.Namespace) -> int:
    compiled = _compile(ns)
    s = compiled.summary()
    s["files"] = compiled.files
    s["overlays"] = compiled.overlays
    if ns.json:
        s["injection_order"] = compiled.inj_names
        print(json.dumps(s, indent=2))
        return 0
    print(f"circuit {s['name']}  (hash {s['hash']})")
    print(f"  files: {len(s['files'])}; overlays: {', '.join(s['overlays']) or 'none'}")
    print(f"  units: {s['units']}  by kind: " + ", ".join(f"{k} {v}" for k, v in s["units_by_kind"].items() if v))
    print("  by sign: " + ", ".join(f"{k} {v}" for k, v in s["units_by_sign"].items()))
    print(f"  synapses: {s['synapses']} ({s['synapses_excitatory']} excitatory, {s['synapses_inhibitory']} "
          f"inhibitory, {s['modulated_synapses']} with per-step weights)")
    print(f"  conditions: {s['conditions']} declared, {s['conditions_active']} active after parameter "
          f"switches, {s['condition_instances']} instance statements")
    print(f"  injections: {s['injections']}; outputs: {s['outputs']}; inputs: {s['inputs']}")
    print("  modules: " + ", ".join(f"{m} x{n}" for m, n in s["modules"].items()))
    print("  instances: " + ", ".join(s["instances"]))
    print("  bytecode per phase: " + ", ".join(f"{p} {n}" for p, n in s["instructions"].items()))
    return 0


def cmd_diagram(ns: argparse.Namespace) -> int:
    from nwn_dsl import diagram

    try:
        path, renderer = diagram.export(ns.circuit, ns.out, ns.format, module=ns.module, instance=ns.instance,
                                        overlays=ns.overlay)
    except ValueError as exc:
        raise CircuitError(str(exc)) from None
    print(f"wrote {path} ({ns.format}, {renderer})")
    return 0


def cmd_bench(ns: argparse.Namespace) -> int:
    from nwn.bench import format_results, run_benchmarks

    if ns.closed_loop:
        from nwn.bench_loop import run_closed_loop_benchmark

        return run_closed_loop_benchmark(ns)
    circuits = list(ns.circuit or [])
    if not circuits and not ns.synthetic_only:
        default = Path(__file__).resolve().parents[2] / "circuits" / "neurowalknet" / "hexapod.yaml"
        if default.is_file():
            circuits.append(default)
    results = run_benchmarks([Path(c) for c in circuits], ticks=ns.ticks)
    print(json.dumps(results, indent=2) if ns.json else format_results(results))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="nwn", description="Declarative neural circuits for insect walking.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("validate", help="check a circuit; one-line summary or the errors")
    _add_circuit_arguments(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("info", help="units, synapses, conditions, modules and the content hash")
    _add_circuit_arguments(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("diagram", help="export a diagram (dot, graphml, svg, png)")
    _add_circuit_arguments(p)
    group = p.add_mutually_exclusive_group()
    group.add_argument("--module", help="only one module (its first instance)")
    group.add_argument("--instance", help="only one instance, e.g. FL")
    p.add_argument("--format", choices=["dot", "graphml", "svg", "png"], required=True)
    p.add_argument("--out", required=True, help="output file")
    p.set_defaults(func=cmd_diagram)

    p = sub.add_parser("bench", help="engine speed: synthetic six-leg circuit and neuroWalknet, fast vs naive")
    p.add_argument("--circuit", action="append", help="also benchmark this circuit file (repeatable)")
    p.add_argument("--synthetic-only", action="store_true", help="only the synthetic circuit")
    p.add_argument("--ticks", type=int, default=200, help="control ticks per timing (default 200)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--closed-loop", action="store_true", help="closed-loop real-time factor with the robot")
    p.set_defaults(func=cmd_bench)

    _add_optional_commands(sub)
    return parser


def _add_optional_commands(sub) -> None:
    """Commands implemented by the simulate, analysis and benchmark packages."""
    from .analyze import add_analyze_arguments, run_analyze

    p = sub.add_parser("analyze", help="recompute summary.json and plots of a run directory")
    add_analyze_arguments(p)
    p.set_defaults(func=run_analyze)

    try:
        from .run import register_commands
    except ImportError:
        register_commands = None
    if register_commands is not None:
        register_commands(sub)

    try:
        from nwn.sweep import add_sweep_arguments, run_sweep
    except ImportError:
        return
    p = sub.add_parser("sweep", help="run an experiment over parameter values and tabulate periods and phases")
    add_sweep_arguments(p)
    p.set_defaults(func=run_sweep)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    ns = parser.parse_args(argv)
    try:
        return int(ns.func(ns) or 0)
    except CircuitError as exc:
        for problem in exc.problems:
            print(str(problem), file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"nwn: error: {exc}", file=sys.stderr)
        return EXIT_INPUT


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["main", "build_parser", "parse_assignments"]
