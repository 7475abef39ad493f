"""``nwn explore``: write the interactive page of a circuit (see :mod:`nwn.explore`)."""

from __future__ import annotations

import argparse
import sys

from nwn_dsl.errors import printable

from .common import add_circuit_argument, circuit_path, parse_assignments

__all__ = ["register"]


def cmd_explore(ns: argparse.Namespace) -> int:
    from nwn.explore import write_explorer

    circuit = circuit_path(ns.circuit) if ns.circuit or not ns.run else None
    page = write_explorer(ns.out, circuit, ns.overlay, parse_assignments(ns.set_params) or None, run=ns.run,
                          layout=ns.layout)
    for warning in page.warnings:
        print(printable(f"nwn explore: warning: {warning}"), file=sys.stderr)
    changes = f", {page.changes} changes marked" if page.changes else ""
    traces = f", {page.traces} traces" if ns.run else ""
    print(printable(f"wrote {page.path} ({page.bytes / 1024:.0f} KB): {page.units} units in {page.groups} groups, "
                    f"{page.connections} connections{changes}{traces}; layout {page.layout}"))
    return 0


def register(sub) -> None:
    """Add ``explore`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subcommands of the ``nwn`` parser.
    """
    p = sub.add_parser("explore", help="write an interactive page of a circuit: groups to open, search, unit panels",
                       description="One self-contained HTML page: the circuit as instances, groups and units; "
                       "search by name, label or number; each unit's inputs, outputs, conditions and where "
                       "they are declared; what overlays change; with --run, the run's recorded traces.")
    add_circuit_argument(p)
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied on top, in the order given (repeatable); its changes are marked")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="override a global parameter (repeatable)")
    p.add_argument("--run", metavar="RUN", help="run directory whose recorded traces go into the unit panels "
                   "(alone: the run's own circuit, overlays and parameters)")
    p.add_argument("--layout", choices=("auto", "graphviz", "grid"), default="auto",
                   help="positions from Graphviz (auto: when installed) or the grid of the diagrams' fallback")
    p.add_argument("--out", required=True, metavar="FILE.html", help="the page to write")
    p.set_defaults(func=cmd_explore)
