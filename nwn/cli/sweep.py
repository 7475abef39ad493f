"""``nwn sweep``: one experiment over parameter values (the logic is :mod:`nwn.sweep`)."""

from __future__ import annotations

import argparse

from .common import add_setting_arguments


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    add_setting_arguments(p)
    p.add_argument("--param", action="append", default=[], required=True, metavar="NAME=V1,V2,...",
                   help="swept parameter: global NAME=..., or instance NAME[FL,FR]=... (repeatable: a grid)")
    p.add_argument("--zip", action="store_true", help="vary several --param together instead of as a grid")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep folder: one run directory per value + results")
    p.add_argument("--metric", action="append", default=[], metavar="PATH",
                   help="extra column: a dotted summary.json path, e.g. deafferented.legs.FL.retractor.period_mean")
    p.add_argument("--force", action="store_true", help="replace existing run directories and results")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table, only the result paths")


def register(sub) -> None:
    """Add ``sweep`` to the ``nwn`` subcommands."""
    from nwn.sweep import run_sweep

    p = sub.add_parser("sweep", help="run an experiment over parameter values and tabulate periods and phases")
    add_sweep_arguments(p)
    p.set_defaults(func=run_sweep)
