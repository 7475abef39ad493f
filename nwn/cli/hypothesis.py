"""``nwn hypothesis``: every figure for the base circuit and under a hypothesis, compared (:mod:`nwn.hypothesis`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from .common import circuit_path, overlay_path
from .figures import ids_argument

__all__ = ["register"]


def cmd_hypothesis(ns: argparse.Namespace) -> int:
    from analysis.compare import Bootstrap
    from nwn.hypothesis.core import HypothesisSpec, run_hypothesis

    spec = HypothesisSpec(overlays=(overlay_path(ns.hypothesis), *(overlay_path(o) for o in ns.overlay)),
                          out=Path(ns.out), circuit=circuit_path(ns.circuit),
                          only=tuple(ns.only) if ns.only else None, seeds=ns.seeds, workers=ns.workers,
                          scheduler=ns.scheduler, base=Path(ns.base) if ns.base else None, quick=ns.quick,
                          bootstrap=Bootstrap(n=ns.bootstrap, seed=ns.seed), progress=not ns.quiet)
    data = run_hypothesis(spec)
    s = data["summary"]
    print(f"hypothesis: {s['changed']} of {s['claims']} claims change (base holds {s['base_held']}, "
          f"hypothesis {s['hypothesis_held']}); {Path(ns.out) / 'hypothesis.json'}, {Path(ns.out) / 'index.html'}")
    for text in s["broken"]:
        print(f"  broken: {text}")
    for text in s["gained"]:
        print(f"  gained: {text}")
    return 0


def register(sub) -> None:
    """Add ``hypothesis`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("hypothesis", help="what a hypothesis changes across every figure's claims, with intervals")
    p.add_argument("hypothesis", metavar="HYP.yaml", help="the hypothesis: an overlay applied on top of each "
                   "figure run's experiment (each run keeps its figure's settings)")
    p.add_argument("circuit", nargs="?", default=None, help="circuit file (default: the neuroWalknet hexapod; its "
                   "folder holds figures.yaml)")
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="MORE.yaml",
                   help="a further overlay applied after the hypothesis (repeatable)")
    p.add_argument("--only", type=ids_argument, default=None, metavar="IDS", help="comma-separated figure ids")
    p.add_argument("--seeds", type=int, default=0, metavar="N",
                   help="N random start postures per walking run, for both sides: every difference gets a "
                   "bootstrap 95%% interval (default 0)")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder: hypothesis.json, index.html, base/ and hypothesis/")
    p.add_argument("--base", metavar="FIGDIR", help="an nwn figures folder for the base runs (its matching runs "
                   "are reused; default DIR/base)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="runs in parallel processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask cluster instead")
    p.add_argument("--bootstrap", type=int, default=2000, metavar="N", help="bootstrap resamples (default 2000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    p.add_argument("--quick", action="store_true", help="short runs for a smoke test; every claim is marked quick")
    p.add_argument("--quiet", action="store_true", help="no progress output, only the result lines")
    p.set_defaults(func=cmd_hypothesis)
