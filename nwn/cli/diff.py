"""``nwn diff``: what overlays change in the compiled circuit (see :mod:`nwn_dsl.diff`).

Argument order matters for ``-o``. Every ``-o OVERLAY`` before ``--against`` belongs to the
first circuit, every ``-o`` after it to the second::

    nwn diff hexapod.yaml -o experiments/backward.yaml            # base vs base + backward
    nwn diff hexapod.yaml -o backward.yaml --against hexapod.yaml -o backward.yaml -o inverted.yaml
                                                                  # what inverted.yaml adds to backward

argparse calls option actions in command-line order, so the ``-o`` action looks at whether
``--against`` has been seen yet and files the overlay on that side.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from nwn.errors import UsageError
from nwn_dsl.errors import Location, printable
from nwn_dsl.inputs import input_file_problem

__all__ = ["register"]

_HERE = Location("nwn diff")
FORMATS = ("text", "json", "svg", "png")


class _SideOverlay(argparse.Action):
    """``-o``: append to the first circuit's overlays, or to the second's once ``--against`` was given."""

    def __call__(self, parser, namespace, values, option_string=None):
        dest = "against_overlays" if getattr(namespace, "against", None) is not None else "overlays"
        getattr(namespace, dest).append(values)


def _check_arguments(ns: argparse.Namespace) -> None:
    """Counts within their limits and every file a readable regular file, before anything is read."""
    from nwn_dsl.diff import MAX_FOCUS_HOPS

    if ns.focus is not None and not 0 <= ns.focus <= MAX_FOCUS_HOPS:
        raise UsageError(f"--focus must be a number of hops from 0 to {MAX_FOCUS_HOPS}, got {ns.focus}", _HERE)
    if ns.limit is not None and ns.limit < 0:
        raise UsageError(f"--limit must be a number of lines >= 0, got {ns.limit}", _HERE)
    for label, path in [("circuit", ns.circuit), ("--against circuit", ns.against)] + \
            [("overlay", o) for o in ns.overlays + ns.against_overlays]:
        problem = None if path is None else input_file_problem(path)
        if problem is not None:
            raise UsageError(f"{label} file {path} does not exist" if problem.missing
                             else f"{label} file {path}: {problem}", _HERE)


def _sides(ns: argparse.Namespace) -> dict:
    if ns.against is None:
        return {"a": {"circuit": ns.circuit, "overlays": []}, "b": {"circuit": ns.circuit, "overlays": ns.overlays}}
    return {"a": {"circuit": ns.circuit, "overlays": ns.overlays},
            "b": {"circuit": ns.against, "overlays": ns.against_overlays}}


def cmd_diff(ns: argparse.Namespace) -> int:
    from nwn_dsl.diff import diff_files

    _check_arguments(ns)
    if ns.against is None and not ns.overlays:
        print("note: no overlays and no --against: the circuit is compared with itself", file=sys.stderr)
    a, b, diff = diff_files(ns.circuit, ns.overlays, ns.against, ns.against_overlays)
    if ns.format == "text":
        _emit(diff.text(limit=ns.limit), ns.out)
    elif ns.format == "json":
        from nwn_dsl import compile_graph

        doc = {**_sides(ns), **diff.to_dict()}
        doc["a"]["hash"] = compile_graph(a).content_hash()
        doc["b"]["hash"] = compile_graph(b).content_hash()
        _emit(json.dumps(doc, indent=2) + "\n", ns.out)
    else:
        _draw(ns, a, b, diff)
    return 0


def _emit(text: str, out: str | None) -> None:
    if out:
        Path(out).write_text(text, encoding="utf-8")
        print(printable(f"wrote {out}"), file=sys.stderr)
    else:
        sys.stdout.write(text)


def _draw(ns: argparse.Namespace, a, b, diff) -> None:
    from nwn_dsl import diagram
    from nwn_dsl.diff import focus, highlight_graph

    instances = list(b.graph.get("instances", {})) or list(a.graph.get("instances", {}))
    instance = ns.instance or next(iter(diff.instances()), None) or next(iter(instances), None)
    if instance is None:
        raise UsageError("the circuit has no module instances to draw", _HERE)
    if instance not in instances and instance not in a.graph.get("instances", {}):
        raise UsageError(f"no instance '{instance}'; instances: {', '.join(instances)}", _HERE)
    out = Path(ns.out or f"diff.{ns.format}")
    graph = highlight_graph(a, b, diff, instance)
    if ns.focus is not None:
        graph = focus(graph, ns.focus)
    renderer = diagram.render(graph, out, ns.format, ns.renderer)
    here = [c for c in diff.changes if c.instance == instance]
    print(printable(f"wrote {out} ({ns.format}, {renderer}): instance {instance}, {len(here)} of {len(diff)} "
                    f"changes; {diff.summary()}"))


def register(sub) -> None:
    """Add ``diff`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("diff", help="what overlays (or a second circuit) change in the compiled circuit",
                       description="Compare CIRCUIT with CIRCUIT + overlays, or CIRCUIT [+ overlays] with "
                       "--against CIRCUIT2 [+ overlays]. -o options after --against belong to CIRCUIT2.")
    p.add_argument("circuit", help="circuit file")
    p.add_argument("-o", "--overlay", action=_SideOverlay, metavar="OVERLAY",
                   help="overlay file (repeatable); before --against for CIRCUIT, after it for CIRCUIT2")
    p.add_argument("--against", metavar="CIRCUIT2", help="compare with this circuit instead of the bare CIRCUIT")
    p.add_argument("--format", choices=FORMATS, default="text", help="text (default), json, svg or png")
    p.add_argument("--out", metavar="FILE", help="output file (default: stdout for text/json, diff.svg / diff.png)")
    p.add_argument("--instance", help="instance drawn by svg/png (default: the first one with changes)")
    p.add_argument("--focus", type=int, nargs="?", const=1, default=None, metavar="HOPS",
                   help="svg/png: draw only the changed parts and units within HOPS connections (default 1)")
    p.add_argument("--renderer", choices=("auto", "graphviz", "matplotlib"), default="auto",
                   help="diagram renderer for svg/png (default auto: Graphviz when installed)")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="text: at most N lines per category")
    p.set_defaults(func=cmd_diff, overlays=[], against_overlays=[])
