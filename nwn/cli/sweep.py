"""``nwn sweep``: one experiment over velocities, parameters, seeds and overlays (the logic is :mod:`nwn.sweep`)."""

from __future__ import annotations

import argparse

from nwn.experiment import POSTURES


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("circuit", nargs="?", default=None, help="circuit file (default: the neuroWalknet hexapod)")
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied after the experiment's (repeatable)")
    p.add_argument("--experiment", metavar="NAME", help="apply <circuit dir>/experiments/NAME.yaml")
    axes = p.add_argument_group("axes (at least one; several form a grid)")
    axes.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2,...",
                      help="swept parameter: global NAME=..., or instance NAME[FL,FR]=... (repeatable: a grid)")
    axes.add_argument("--zip", action="store_true", help="vary several --param together instead of as a grid")
    axes.add_argument("--velocity", metavar="MV", help="velocity axis V1,V2,... (mV); a single value or "
                      "T:V,... steps is the fixed input of every run")
    axes.add_argument("--seeds", metavar="N-M|N,M,...", help="ensemble axis: the runs' seeds (e.g. 0-7 or 1,5,9)")
    axes.add_argument("--overlay-set", metavar="A.yaml,B.yaml,none",
                      help="hypothesis axis: one extra overlay per value ('none': without)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S", help="simulated seconds per run (default 60)")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep folder: one run directory per point + results")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="fixed global parameter override for every run (repeatable)")
    p.add_argument("--metric", action="append", default=[], metavar="PATH",
                   help="extra column: a dotted summary.json path, e.g. deafferented.legs.FL.retractor.period_mean")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="analysis window start (s); default: the analysis default (skip min(25%%, 10 s))")
    p.add_argument("--body", choices=("hector", "frozen"), default=None,
                   help="default hector, frozen for knebel*/borgmann experiments")
    p.add_argument("--posture", choices=POSTURES, default=None,
                   help="initial posture (default: start for hector, default for the frozen body); random draws "
                   "one per run from its seed (with --seeds: an ensemble of start postures)")
    p.add_argument("--seed", type=int, default=0, help="seed of every run without --seeds (default 0)")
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
    from nwn.sweep import run_sweep

    return run_sweep(ns)


def register(sub) -> None:
    """Add ``sweep`` to the ``nwn`` subcommands."""
    p = sub.add_parser("sweep", help="run an experiment over a grid of velocities, parameters, seeds and overlays")
    add_sweep_arguments(p)
    p.set_defaults(func=cmd_sweep)
