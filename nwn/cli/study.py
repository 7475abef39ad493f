"""``nwn sensitivity`` and ``nwn search``: studies of a circuit's parameters (logic: :mod:`nwn.study`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nwn_dsl.errors import CircuitError, Location

__all__ = ["register"]


def _study_file(text: str) -> Path:
    path = Path(text)
    if not path.is_file():
        raise CircuitError("file not found (a study file does not exist here)", Location(str(path)))
    return path


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("study", metavar="STUDY.yaml", help="the study file: runs, parameters with ranges, metrics")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (rerunning the command resumes it)")
    p.add_argument("--circuit", default=None, metavar="FILE", help="circuit file (default: the study's)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the points on this Dask cluster instead")
    p.add_argument("--no-batch", action="store_true", help="run frozen-body points one by one, not as a batch")
    p.add_argument("--quiet", action="store_true", help="no progress output, only the result lines")


def cmd_sensitivity(ns: argparse.Namespace) -> int:
    from nwn.sensitivity.core import SensitivitySpec, run_sensitivity

    spec = SensitivitySpec(study=_study_file(ns.study), out=Path(ns.out),
                           circuit=Path(ns.circuit) if ns.circuit else None, workers=ns.workers,
                           scheduler=ns.scheduler, batch=not ns.no_batch, progress=not ns.quiet)
    data = run_sensitivity(spec)
    for o in data["outputs"]:
        print(f"{o['name']}: dominant {', '.join(o['dominant']) or 'none'} (ranking {', '.join(o['ranking'][:4])}"
              f"{', ...' if len(o['ranking']) > 4 else ''})")
    print(f"sensitivity: {data['samples']} samples, {len(data['outputs'])} outputs; {Path(ns.out) / 'index.html'}")
    for error in data["errors"]:
        print(f"sensitivity: {error}", file=sys.stderr)
    return 0


def cmd_search(ns: argparse.Namespace) -> int:
    from nwn.search.core import SearchSpec, run_search

    spec = SearchSpec(study=_study_file(ns.study), out=Path(ns.out), circuit=Path(ns.circuit) if ns.circuit else None,
                      workers=ns.workers, scheduler=ns.scheduler, batch=not ns.no_batch, progress=not ns.quiet,
                      trials=ns.trials)
    data = run_search(spec)
    best = data.get("best")
    if best is None:
        print(f"search: no complete trial yet in {ns.out}")
        return 1
    values = ", ".join(f"{k}={v:.4g}" for k, v in best["params"].items())
    out = Path(ns.out)
    print(f"search: best objective {best['value']:.4g} (trial {best['number']}: {values}) after "
          f"{data['complete']} trials; overlay {out / data['files']['overlay']}; {out / 'index.html'}")
    return 0


def register(sub) -> None:
    """Add ``sensitivity`` and ``search`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("sensitivity", help="which parameters govern each metric of a study (SALib: Morris or Sobol)")
    _common(p)
    p.set_defaults(func=cmd_sensitivity)
    p = sub.add_parser("search", help="search a study's parameter ranges for an objective (Optuna; resumable)")
    _common(p)
    p.add_argument("--trials", type=int, default=None, metavar="N", help="the trial budget (default: the study's)")
    p.set_defaults(func=cmd_search)
