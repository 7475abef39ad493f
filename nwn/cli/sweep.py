"""``nwn sweep``: one experiment over parameter values (the logic is :mod:`nwn.sweep`)."""

from __future__ import annotations

import argparse

from nwn.experiment import POSTURES


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("circuit", nargs="?", default=None, help="circuit file (default: the neuroWalknet hexapod)")
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied after the experiment's (repeatable)")
    p.add_argument("--experiment", metavar="NAME", help="apply <circuit dir>/experiments/NAME.yaml")
    p.add_argument("--param", action="append", default=[], required=True, metavar="NAME=V1,V2,...",
                   help="swept parameter: global NAME=..., or instance NAME[FL,FR]=... (repeatable: a grid)")
    p.add_argument("--zip", action="store_true", help="vary several --param together instead of as a grid")
    p.add_argument("--duration", type=float, default=60.0, metavar="S", help="simulated seconds per run (default 60)")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep folder: one run directory per value + results")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="fixed global parameter override for every run (repeatable)")
    p.add_argument("--metric", action="append", default=[], metavar="PATH",
                   help="extra column: a dotted summary.json path, e.g. deafferented.legs.FL.retractor.period_mean")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="analysis window start (s); default: the analysis default (skip min(25%%, 10 s))")
    p.add_argument("--velocity", metavar="MV", help="velocity input (value or T:V,... steps)")
    p.add_argument("--body", choices=("hector", "frozen"), default=None,
                   help="default hector, frozen for knebel*/borgmann experiments")
    p.add_argument("--posture", choices=POSTURES, default="default",
                   help="initial posture; random draws one from --seed")
    p.add_argument("--seed", type=int, default=0, help="seed recorded in the manifests (default 0)")
    p.add_argument("--force", action="store_true", help="replace existing run directories and results")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table, only the result paths")


def register(sub) -> None:
    """Add ``sweep`` to the ``nwn`` subcommands."""
    from nwn.sweep import run_sweep

    p = sub.add_parser("sweep", help="run an experiment over parameter values and tabulate periods and phases")
    add_sweep_arguments(p)
    p.set_defaults(func=run_sweep)
