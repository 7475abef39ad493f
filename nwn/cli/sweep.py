"""``nwn sweep``: one experiment over velocities, parameters, seeds and overlays (logic: :mod:`nwn.sweep.core`)."""

from __future__ import annotations

import argparse

from .common import add_setting_arguments


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    add_setting_arguments(p)
    axes = p.add_argument_group("axes (at least one; several form a grid): --velocity V1,V2,... is an axis too "
                                "(a single value or T:V,... steps is the fixed input of every run)")
    axes.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2,...",
                      help="swept parameter: global NAME=..., or instance NAME[FL,FR]=... (repeatable: a grid)")
    axes.add_argument("--zip", action="store_true", help="vary several --param together instead of as a grid")
    axes.add_argument("--seeds", metavar="N-M|N,M,...", help="ensemble axis: the runs' seeds (e.g. 0-7 or 1,5,9; "
                      "with --posture random, an ensemble of start postures)")
    axes.add_argument("--overlay-set", metavar="A.yaml,B.yaml,none",
                      help="hypothesis axis: one extra overlay per value ('none': without)")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep folder: one run directory per point + results")
    p.add_argument("--metric", action="append", default=[], metavar="PATH",
                   help="extra column: a dotted summary.json path, e.g. deafferented.legs.FL.retractor.period_mean")
    run = p.add_argument_group("execution")
    run.add_argument("--workers", type=int, default=None, metavar="N",
                     help="worker processes (default: the number of cores)")
    run.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                     help="run on this Dask cluster instead (needs the dask extra; runs stream back here)")
    run.add_argument("--no-batch", action="store_true",
                     help="run frozen-body points one by one instead of as one engine batch")
    run.add_argument("--plots", action="store_true", help="also draw each run's footfall and burst plots")
    run.add_argument("--dry-run", action="store_true", help="list the points and their run names; run nothing")
    run.add_argument("--force", action="store_true", help="redo every run (default: keep complete, matching runs)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table, only the result paths")


def cmd_sweep(ns: argparse.Namespace) -> int:
    from nwn.sweep.core import run_sweep

    return run_sweep(ns)


def register(sub) -> None:
    """Add ``sweep`` to the ``nwn`` subcommands."""
    p = sub.add_parser("sweep", help="run an experiment over a grid of velocities, parameters, seeds and overlays")
    add_sweep_arguments(p)
    p.set_defaults(func=cmd_sweep)
