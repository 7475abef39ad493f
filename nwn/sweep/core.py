"""``nwn sweep``: one experiment over a grid of velocities, parameters, seeds and overlays, tabulated.

A hypothesis is usually "what if this were different": the sweep runs the experiment once per
point of the grid (:mod:`nwn.sweep.axes`), keeps every run directory (so each row can be
re-analysed, compared and plotted), and writes ``results.csv`` / ``results.md`` with the per-leg
burst periods and phases of each run and ``sweep.json`` with the points.

- **Execution** (:mod:`nwn.sweep.execution`): ``--workers N`` processes (default: the cores), or a
  Dask cluster with ``--scheduler tcp://HOST:PORT``. Workers stream each run directory back;
  only this process writes into the sweep folder.
- **Batching**: frozen-body points that share a compiled circuit (they differ in velocity or
  seed) run as one engine batch; ``--no-batch`` runs them one by one. Traces are identical.
- **Resume**: running the same command again keeps every complete run directory whose manifest
  records the point's configuration hash and redoes the others; ``--force`` redoes all.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from analysis.run_dir import MANIFEST_NAME, SUMMARY_NAME
from nwn.cli.common import config_from_args
from nwn.run.manifest import command_line
from nwn.run.orchestrate import RunSettings, resolve_run
from nwn.run.settings import ExperimentConfig
from nwn.sweep.axes import (
    Axes,
    check_params,
    grid,
    parse_overlay_set,
    parse_param,
    parse_seeds,
    parse_velocities,
    points,
)
from nwn.sweep.points import PreparedPoint, prepare_points
from nwn.sweep.store import (
    SWEEP_FILE,
    check_folder,
    clean_stale,
    kept_run,
    write_json_atomic,
    write_run_files,
)
from nwn.sweep.table import markdown, summary_row, write_csv
from nwn.sweep.worker import PointTask, Task, TaskResult, analyse_run, remember
from nwn_dsl.errors import CircuitError, Location

__all__ = ["grid", "make_tasks", "parse_param", "run_sweep"]

_HERE = Location("nwn sweep")
RESULTS_CSV = "results.csv"
RESULTS_MD = "results.md"
#: What the table's columns are, for walks (False) and for frozen-body runs (True).
_COLUMNS = {False: "Gait class, mean step period (s) and duty factor over the legs, net speed along the body "
                   "axis and whether the robot fell, over the analysis window.",
            True: "Periods (s) and phases (cycles, relative to FL, and right relative to left per segment) of "
                  "the depressor bursts (MN > 0)."}
#: Most copies in one engine batch.
MAX_BATCH = 64


def _axes(ns: argparse.Namespace) -> Axes:
    return Axes(params=tuple(parse_param(text) for text in ns.param), zipped=ns.zip,
                velocities=parse_velocities(ns.velocity), seeds=parse_seeds(ns.seeds),
                overlays=parse_overlay_set(ns.overlay_set))


def _base_config(ns: argparse.Namespace, axes: Axes) -> ExperimentConfig:
    fields = {"physics_dt": None, "record": [], "gui": False, **vars(ns)}
    fields["velocity"] = None if axes.velocities is not None else ns.velocity
    try:
        return config_from_args(argparse.Namespace(**fields))
    except CircuitError as exc:
        raise CircuitError("; ".join(p.message for p in exc.problems), _HERE) from None


def _settings_resolver(base: ExperimentConfig, compiled) -> Callable[[ExperimentConfig, tuple], RunSettings]:
    """Run settings of a point from its overlays' ``run:`` blocks (one compilation per overlay list) and flags."""
    from nwn_dsl.cache import compile_cached

    circuits = {tuple(base.overlays): compiled}

    def resolve(config: ExperimentConfig, overlays: tuple) -> RunSettings:
        if overlays not in circuits:
            circuits[overlays] = compile_cached(config.circuit, [str(o) for o in overlays], base.params or None)
        return RunSettings(circuits[overlays], config)

    return resolve


def _open_loop(body: str) -> bool:
    """Frozen bodies ignore their commands: their points can share an engine batch."""
    from simulate.bodies.registry import FROZEN

    return body.partition(":")[0] == FROZEN


def _batch_key(p: PreparedPoint) -> tuple | None:
    """Points with equal keys may share an engine batch (None: never batched).

    Swept parameters (global, or per leg through a generated overlay) are left out: they
    usually change only numbers the engine keeps per copy. The worker compiles the points and
    batches those whose circuits agree (:func:`simulate.batch_runner.batch_groups`).
    """
    s = p.settings
    if not _open_loop(s.body):
        return None
    overlays = tuple(str(o) for o in p.config.overlays if str(o) not in p.generated)
    return (str(p.config.circuit), overlays, s.duration, s.body, s.posture, p.config.physics_dt,
            tuple(p.config.record))


def _chunks(items: list, parts: int) -> list[list]:
    bounds = [round(len(items) * k / parts) for k in range(parts + 1)]
    return [items[a:b] for a, b in zip(bounds, bounds[1:]) if b > a]


def make_tasks(todo: Sequence[PreparedPoint], batch: bool, workers: int,
               make: Callable[[list[PreparedPoint], bool], Task]) -> list[Task]:
    """Group the points into tasks: batches of frozen points sharing a circuit, or single points.

    A batch group is split into as many tasks as there are workers (so all of them work), and
    into pieces of at most :data:`MAX_BATCH` copies. ``make(points, batch)`` builds one task.
    """
    groups: dict[Any, list[PreparedPoint]] = {}
    tasks: list[tuple[int, Task]] = []
    for p in todo:
        key = _batch_key(p) if batch else None
        if key is None:
            tasks.append((p.point.index, make([p], False)))
        else:
            groups.setdefault(key, []).append(p)
    for group in groups.values():
        parts = max(min(workers, len(group)), -(-len(group) // MAX_BATCH))
        for chunk in _chunks(group, parts):
            tasks.append((chunk[0].point.index, make(chunk, len(chunk) > 1)))
    return [task for _, task in sorted(tasks, key=lambda t: t[0])]


def _task_factory(ns: argparse.Namespace, axes: Axes, out: Path):
    cmd = command_line()

    def make(prepared: list[PreparedPoint], batch: bool) -> Task:
        pts = [PointTask(p.point.name, p.config, _sweep_block(p, axes, ns), str(out / p.point.name))
               for p in prepared]
        generated = {k: v for p in prepared for k, v in p.generated.items()}
        return Task(pts, batch, ns.plots, cmd, generated)

    return make


def _sweep_block(p: PreparedPoint, axes: Axes, ns: argparse.Namespace) -> dict[str, Any]:
    return {"name": p.point.name, "index": p.point.index, "point_hash": p.hash,
            "values": p.point.row(axes), "plots": bool(ns.plots)}


def _reanalyze(path: Path, p: PreparedPoint, plots: bool) -> dict[str, Any]:
    """The summary of a kept run, recomputed when this sweep asks for another window or for plots."""
    manifest = json.loads((path / MANIFEST_NAME).read_text(encoding="utf-8"))
    summary = json.loads((path / SUMMARY_NAME).read_text(encoding="utf-8"))
    asked = p.settings.t_start
    window = (manifest.get("analysis") or {}).get("t_start")
    if asked == window and (manifest.get("sweep", {}).get("plots") or not plots):
        return summary
    if asked is not None and asked == (summary.get("window") or {}).get("t_start") and not plots:
        return summary
    return analyse_run(path, asked, plots)


def _dry_run(prepared: list[PreparedPoint], kept: dict[str, Any], tasks: list[Task], axes: Axes) -> None:
    mode = {pt.name: (f"batch of {len(t.points)}" if t.batch else "single") for t in tasks for pt in t.points}
    rows = [{"run": p.point.name, **p.point.row(axes),
             "status": "kept" if p.point.name in kept else "to run", "mode": mode.get(p.point.name, "-")}
            for p in prepared]
    print(markdown(rows), end="")
    print(f"sweep (dry run): {len(prepared)} points, {len(kept)} kept, {len(prepared) - len(kept)} to run "
          f"in {len(tasks)} tasks; nothing written")


def _execute(tasks: list[Task], total: int, ns: argparse.Namespace, out: Path) -> tuple[dict, dict, int]:
    """Run the tasks, write every run as it arrives; return (summaries, errors) by run name and
    how many runs the workers simulated in engine batches."""
    from nwn.sweep.execution import run_tasks

    summaries: dict[str, Any] = {}
    errors: dict[str, str] = {}
    batched = 0
    bar = None
    if not ns.quiet:
        from tqdm import tqdm

        tqdm.monitor_interval = 0  # no monitor thread: the process pool forks this process
        bar = tqdm(total=total, unit="run", desc="sweep", dynamic_ncols=True, file=sys.stderr)
    results = run_tasks(tasks, ns.workers, ns.scheduler)
    try:
        for result in results:
            _store(result, out, summaries, errors)
            batched += result.batched
            if bar is not None:
                bar.update(len(result.runs) + len(result.errors))
    except KeyboardInterrupt:
        close = getattr(results, "close", None)
        if close is not None:
            close()
        print(f"\nsweep: interrupted; {len(summaries)} runs of {total} written, the rest left no trace. "
              "Run the same command again to continue.", file=sys.stderr)
        raise SystemExit(130) from None
    finally:
        if bar is not None:
            bar.close()
    return summaries, errors, batched


def _store(result: TaskResult, out: Path, summaries: dict, errors: dict) -> None:
    for name, files in result.runs.items():
        write_run_files(out / name, files)
        summaries[name] = json.loads(files[SUMMARY_NAME])
    errors.update(result.errors)


def _workers(ns: argparse.Namespace) -> int:
    from nwn.sweep.execution import available_cores, dask_workers

    if ns.scheduler is not None:
        return dask_workers(ns.scheduler)
    if ns.workers is None:
        ns.workers = available_cores()
    if ns.workers < 1:
        raise CircuitError(f"--workers must be at least 1, got {ns.workers}", _HERE)
    return ns.workers


def run_sweep(ns: argparse.Namespace) -> int:
    """Run (or continue) the sweep, write the run directories and the results table; print the table."""
    axes = _axes(ns)
    base = _base_config(ns, axes)
    compiled, settings = resolve_run(base)
    check_params(list(axes.params), compiled)
    remember(base, compiled)
    out = Path(ns.out)
    prepared = prepare_points(base, axes, points(axes), compiled, out, _settings_resolver(base, compiled))
    check_folder(out, ns.force)
    kept: dict[str, Any] = {}
    if not ns.force:
        for p in prepared:
            summary = kept_run(out / p.point.name, p.hash)
            if summary is not None:
                kept[p.point.name] = summary
    todo = [p for p in prepared if p.point.name not in kept]
    workers = _workers(ns)
    tasks = make_tasks(todo, not ns.no_batch, workers, _task_factory(ns, axes, out))
    if ns.dry_run:
        _dry_run(prepared, kept, tasks, axes)
        return 0
    out.mkdir(parents=True, exist_ok=True)
    clean_stale(out, [p.point.name for p in prepared])
    for p in todo:
        for path, text in p.generated.items():
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            Path(path).write_text(text, encoding="utf-8")
    write_json_atomic(out / SWEEP_FILE, _sweep_json(base, axes, prepared))
    where = f"Dask cluster {ns.scheduler}" if ns.scheduler else f"{min(workers, max(len(tasks), 1))} worker(s)"
    batched = sum(len(t.points) for t in tasks if t.batch)
    print(f"sweep: {len(prepared)} runs, {len(kept)} kept, {len(todo)} to run in {len(tasks)} tasks "
          f"({batched} in engine batches) on {where}", file=sys.stderr)
    wall = time.perf_counter()
    summaries, errors, ran_batched = _execute(tasks, len(todo), ns, out)
    wall = time.perf_counter() - wall
    for p in prepared:
        if p.point.name in kept:
            kept[p.point.name] = _reanalyze(out / p.point.name, p, ns.plots)
    rows = _rows(prepared, axes, {**kept, **summaries}, errors, ns.metric)
    table = _write_results(rows, out, base, settings, ns)
    if not ns.quiet:
        print(table, end="")
    rate = f", {len(summaries) / wall * 60:.1f} runs/min" if summaries and wall > 0 else ""
    in_batches = f", {ran_batched} in engine batches" if ran_batched else ""
    print(f"sweep: {len(rows)} runs in {out} ({len(summaries)} simulated in {wall:.1f} s{in_batches}{rate}, "
          f"{len(kept)} kept); "
          f"table: {out / RESULTS_CSV}, {out / RESULTS_MD}")
    for name, message in errors.items():
        print(f"sweep: {name} failed: {message}", file=sys.stderr)
    return 2 if errors else 0


def _rows(prepared: list[PreparedPoint], axes: Axes, summaries: dict, errors: dict,
          metrics: Sequence[str]) -> list[dict[str, Any]]:
    rows = []
    for p in prepared:
        row: dict[str, Any] = {"run": p.point.name, **p.point.row(axes)}
        if p.point.name in summaries:
            row.update(summary_row(summaries[p.point.name], metrics))
        else:
            row["error"] = errors.get(p.point.name, "not run")
        rows.append(row)
    return rows


def _sweep_json(base: ExperimentConfig, axes: Axes, prepared: list[PreparedPoint]) -> dict[str, Any]:
    return {"schema": "nwn.sweep.core/1", "command_line": command_line(), "experiment": base.experiment,
            "circuit": str(base.circuit), "axes": axes.columns(),
            "points": [{"run": p.point.name, "point_hash": p.hash, **p.point.row(axes)} for p in prepared]}


def _write_results(rows: list[dict[str, Any]], out: Path, base: ExperimentConfig, settings: RunSettings,
                   ns: argparse.Namespace) -> str:
    write_csv(rows, out / RESULTS_CSV)
    table = markdown(rows)
    header = (f"# nwn sweep: {ns.experiment or 'no experiment'}\n\n"
              f"Command: `{shlex.join(command_line())}`\n\n"
              f"Circuit {base.circuit}; overlays: {', '.join(str(o) for o in base.overlays) or 'none'}; "
              f"{settings.duration:g} s per run, body {settings.body}. "
              f"{_COLUMNS[_open_loop(settings.body)]}\n\n")
    (out / RESULTS_MD).write_text(header + table, encoding="utf-8")
    return table
