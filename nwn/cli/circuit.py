"""``nwn validate``, ``nwn info`` and ``nwn diagram``: commands that read a circuit without running it."""

from __future__ import annotations

import argparse
import json
import textwrap
from pathlib import Path

from nwn.run.settings import DEFAULT_CIRCUIT
from nwn_dsl.errors import CircuitError, Location, printable

from .common import add_circuit_argument, circuit_path, parse_assignments

__all__ = ["register"]

_DIAGRAM = Location("nwn diagram")


def _add_circuit_arguments(p: argparse.ArgumentParser) -> None:
    add_circuit_argument(p)
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied on top, in the order given (repeatable)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="override a global parameter (repeatable)")


def _compile(ns: argparse.Namespace):
    from nwn_dsl.api import compile_circuit

    ns.circuit = str(circuit_path(ns.circuit))
    return compile_circuit(ns.circuit, ns.overlay, parse_assignments(ns.set_params) or None)


def _say(text: str) -> None:
    """Print a line that quotes names and descriptions from files (control characters escaped)."""
    print(printable(text))


# ----------------------------------------------------------------------------- commands


def cmd_validate(ns: argparse.Namespace) -> int:
    compiled = _compile(ns)
    s = compiled.summary()
    n_inst = len(s["instances"])
    _say(f"{ns.circuit}: ok — {s['units']} units ({n_inst} instances), {s['synapses']} synapses, "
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
    _say(f"circuit {s['name']}  (hash {s['hash']})")
    _say(f"  files: {len(s['files'])}; overlays: {', '.join(s['overlays']) or 'none'}")
    _say(f"  units: {s['units']}  by kind: " + ", ".join(f"{k} {v}" for k, v in s["units_by_kind"].items() if v))
    _say("  by sign: " + ", ".join(f"{k} {v}" for k, v in s["units_by_sign"].items()))
    _say(f"  synapses: {s['synapses']} ({s['synapses_excitatory']} excitatory, {s['synapses_inhibitory']} "
          f"inhibitory, {s['modulated_synapses']} with per-step weights)")
    _say(f"  conditions: {s['conditions']} declared, {s['conditions_active']} active after parameter "
          f"switches, {s['condition_instances']} instance statements")
    _say(f"  injections: {s['injections']}; outputs: {s['outputs']}; inputs: {s['inputs']}")
    _say("  modules: " + ", ".join(f"{m} x{n}" for m, n in s["modules"].items()))
    _say("  instances: " + ", ".join(s["instances"]))
    _say("  bytecode per phase: " + ", ".join(f"{p} {n}" for p, n in s["instructions"].items()))
    return 0


def cmd_diagram(ns: argparse.Namespace) -> int:
    from nwn_dsl import diagram

    if ns.hops is not None and ns.focus is None:
        raise CircuitError("--hops needs --focus UNIT (the unit whose neighbourhood is drawn)", _DIAGRAM)
    try:
        path, renderer = diagram.export(str(circuit_path(ns.circuit)), ns.out, ns.format, module=ns.module,
                                        instance=ns.instance, overlays=ns.overlay, focus=ns.focus,
                                        hops=1 if ns.hops is None else ns.hops, collapse=ns.collapse,
                                        params=parse_assignments(ns.set_params) or None)
    except ValueError as exc:
        raise CircuitError(str(exc), _DIAGRAM) from None
    _say(f"wrote {path} ({ns.format}, {renderer})")
    return 0


def cmd_circuits(ns: argparse.Namespace) -> int:
    """List the packaged circuits with their experiments and hypotheses, and the scenes, or copy them out."""
    from nwn.circuits import copy_circuits
    from nwn_dsl.library import library_circuits, library_root
    from simulate.world.registry import scene_files
    from simulate.world.scene import load_scene

    if ns.copy:
        copies = copy_circuits(Path(ns.copy))
        _say(f"copied {len(copies)} files of {library_root()} to {ns.copy}; validate the copy with "
             f"`nwn validate {Path(ns.copy) / DEFAULT_CIRCUIT}`")
        return 0
    circuits = library_circuits()
    scenes = {name: load_scene(path) for name, path in sorted(scene_files().items())}
    if ns.json:
        listed = [{"name": name, "description": scene.description, "file": str(scene.path)}
                  for name, scene in scenes.items()]
        print(json.dumps([{"path": str(c.path), "name": c.name, "description": c.description,
                           "experiments": list(c.experiments), "hypotheses": list(c.hypotheses), "scenes": listed}
                          for c in circuits], indent=2))
        return 0
    root = library_root()
    _say(f"packaged circuits in {root}:")
    for c in circuits:
        _say(f"  {c.path.relative_to(root)}  (circuit {c.name})")
        _say(f"    {textwrap.shorten(c.description, 100)}")
        _say(f"    experiments ({len(c.experiments)}): {', '.join(c.experiments) or '-'}")
        _say(f"    hypotheses ({len(c.hypotheses)}): {', '.join(c.hypotheses) or '-'}")
    print(f"scenes ({len(scenes)}; nwn run --scene NAME):")
    for name, scene in scenes.items():
        _say(f"  {name:<14} {textwrap.shorten(scene.description, 90)}")
    print("copy them for editing with `nwn circuits --copy DIR`")
    return 0


def register(sub) -> None:
    """Add ``circuits``, ``validate``, ``info`` and ``diagram`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("circuits", help="list the packaged circuits, experiments and hypotheses; --copy DIR")
    p.add_argument("--copy", metavar="DIR", help="copy the packaged circuits to DIR for editing (same layout)")
    p.add_argument("--json", action="store_true", help="machine-readable list")
    p.set_defaults(func=cmd_circuits)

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
    group.add_argument("--focus", metavar="UNIT", help="only the neighbourhood of one unit (a flat name such as "
                       "FL.state.swing, or a recorded signal INSTANCE.SIGNAL such as FL.swing)")
    p.add_argument("--hops", type=int, default=None, metavar="N",
                   help="with --focus: connections upstream and downstream (default 1)")
    p.add_argument("--collapse", choices=["groups"], default=None,
                   help="groups: one node per group, the connections between groups summed")
    p.add_argument("--format", choices=["dot", "graphml", "svg", "png"], required=True)
    p.add_argument("--out", required=True, help="output file")
    p.set_defaults(func=cmd_diagram)

