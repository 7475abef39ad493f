"""``nwn sweep``: one experiment over velocities, parameters, seeds and overlays (logic: :mod:`nwn.sweep.core`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nwn.errors import UsageError
from nwn_dsl.errors import CircuitError, Location

from .common import add_setting_arguments, config_from_args

__all__ = ["register"]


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


def sweep_spec(ns: argparse.Namespace):
    """The sweep the flags ask for (:class:`nwn.sweep.core.SweepSpec`)."""
    from nwn.sweep.axes import Axes, parse_overlay_set, parse_param, parse_seeds, parse_velocities
    from nwn.sweep.core import SweepSpec

    axes = Axes(params=tuple(parse_param(text) for text in ns.param), zipped=ns.zip,
                velocities=parse_velocities(ns.velocity), seeds=parse_seeds(ns.seeds),
                overlays=parse_overlay_set(ns.overlay_set))
    fields = {"physics_dt": None, "record": [], "gui": False, **vars(ns)}
    fields["velocity"] = None if axes.velocities is not None else ns.velocity
    try:
        base = config_from_args(argparse.Namespace(**fields))
    except CircuitError as exc:
        raise UsageError("; ".join(p.message for p in exc.problems), Location("nwn sweep")) from None
    return SweepSpec(base=base, axes=axes, out=Path(ns.out), workers=ns.workers, scheduler=ns.scheduler,
                     batch=not ns.no_batch, plots=ns.plots, force=ns.force, metrics=tuple(ns.metric),
                     progress=not ns.quiet)


def cmd_sweep(ns: argparse.Namespace) -> int:
    from nwn.sweep.core import RESULTS_MD, plan_sweep, run_sweep
    from nwn.sweep.record import RESULTS_CSV

    plan = plan_sweep(sweep_spec(ns))
    if ns.dry_run:
        print(plan.table(), end="")
        print(f"sweep (dry run): {len(plan.prepared)} points, {len(plan.kept)} kept, {len(plan.todo)} to run "
              f"in {len(plan.tasks)} tasks; nothing written")
        return 0
    result = run_sweep(plan, log=lambda line: print(line, file=sys.stderr))
    if not ns.quiet:
        print(result.table(), end="")
    rate = f", {result.simulated / result.wall_s * 60:.1f} runs/min" if result.simulated and result.wall_s > 0 else ""
    in_batches = f", {result.batched} in engine batches" if result.batched else ""
    print(f"sweep: {len(result.rows)} runs in {result.path} ({result.simulated} simulated in {result.wall_s:.1f} s"
          f"{in_batches}{rate}, {result.kept} kept); table: {result.path / RESULTS_CSV}, {result.path / RESULTS_MD}")
    for name, message in result.errors.items():
        print(f"sweep: {name} failed: {message}", file=sys.stderr)
    return 2 if result.errors else 0


def register(sub) -> None:
    """Add ``sweep`` to the ``nwn`` subcommands.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The ``nwn`` parser's subcommands (:func:`nwn.cli.main.build_parser`).
    """
    p = sub.add_parser("sweep", help="run an experiment over a grid of velocities, parameters, seeds and overlays")
    add_sweep_arguments(p)
    p.set_defaults(func=cmd_sweep)
