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

import json
import os
import shlex
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from analysis.bounded import JsonFileError, read_json
from analysis.outputs import RUN, SWEEP, atomic_write_text, check_target, claim, lock
from analysis.run_dir import SUMMARY_NAME, RunDirectoryError, read_manifest
from nwn.limits import MAX_WORKERS, check_count
from nwn.run.manifest import command_line
from nwn.run.orchestrate import RunSettings, resolve_run
from nwn.run.settings import RunSpec
from nwn.sweep.axes import (
    Axes,
    check_params,
    points,
)
from nwn.sweep.points import PreparedPoint, prepare_points
from nwn.sweep.record import RESULTS_CSV, SWEEP_FILE, Sweep
from nwn.sweep.store import (
    check_folder,
    clean_stale,
    kept_run,
    write_generated,
    write_json_atomic,
    write_run_files,
)
from nwn.sweep.table import markdown, summary_row, write_csv
from nwn.sweep.worker import PointTask, Task, TaskResult, analyse_run, remember
from nwn_dsl.errors import Location

__all__ = ["RESULTS_CSV", "RESULTS_MD", "SweepPlan", "SweepSpec", "batch_key", "group_tasks", "make_tasks", "open_loop",
           "plan_sweep", "run_sweep"]

_HERE = Location("nwn sweep")
RESULTS_MD = "results.md"
#: What the table's columns are, for walks (False) and for frozen-body runs (True).
_COLUMNS = {False: "Gait class, mean step period (s) and duty factor over the legs, net speed along the body "
                   "axis and whether the robot fell, over the analysis window.",
            True: "Periods (s) and phases (cycles, relative to FL, and right relative to left per segment) of "
                  "the depressor bursts (MN > 0)."}
#: Most copies in one engine batch.
MAX_BATCH = 64
T = TypeVar("T")


@dataclass(frozen=True)
class SweepSpec:
    """Everything a sweep is asked to do: the base run, the axes, the folder and how to execute.

    Attributes
    ----------
    base : RunSpec
        The run every point starts from (its velocity is ignored when velocity is an axis).
    axes : Axes
        What varies (:mod:`nwn.sweep.axes`).
    out : Path
        The sweep folder (one run directory per point, ``results.csv``, ``results.md``, ``sweep.json``).
    workers : int or None
        Worker processes (None: the cores); ignored with ``scheduler``.
    scheduler : str or None
        A Dask scheduler address, ``tcp://HOST:PORT``.
    batch : bool
        Run frozen-body points that share a compiled circuit as one engine batch.
    plots : bool
        Also draw each run's footfall and burst plots.
    force : bool
        Redo every run (default: keep complete, matching runs).
    metrics : tuple of str
        Extra columns: dotted ``summary.json`` paths.
    progress : bool
        A progress bar while the runs arrive.
    """

    base: RunSpec
    axes: Axes
    out: Path
    workers: int | None = None
    scheduler: str | None = None
    batch: bool = True
    plots: bool = False
    force: bool = False
    metrics: tuple[str, ...] = ()
    progress: bool = True


@dataclass(frozen=True)
class SweepPlan:
    """A sweep resolved before anything runs: its points, the runs it keeps and the tasks to run.

    Attributes
    ----------
    spec : SweepSpec
    settings : RunSettings
        The base settings.
    prepared : list of PreparedPoint
    kept : dict of str to dict
        Run name → summary of the complete runs kept (their point hash matches).
    tasks : list of Task
    workers : int
    """

    spec: SweepSpec
    settings: RunSettings
    prepared: list[PreparedPoint]
    kept: dict[str, Any]
    tasks: list[Task]
    workers: int

    @property
    def todo(self) -> list[PreparedPoint]:
        return [p for p in self.prepared if p.point.name not in self.kept]

    def table(self) -> str:
        """The points as a markdown table: axis values, kept or to run, single or in a batch."""
        mode = {pt.name: (f"batch of {len(t.points)}" if t.batch else "single") for t in self.tasks for pt in t.points}
        rows = [{"run": p.point.name, **p.point.row(self.spec.axes),
                 "status": "kept" if p.point.name in self.kept else "to run", "mode": mode.get(p.point.name, "-")}
                for p in self.prepared]
        return markdown(rows)

    def describe(self) -> str:
        """One line: how many points, kept, to run, in how many tasks, where."""
        batched = sum(len(t.points) for t in self.tasks if t.batch)
        where = f"Dask cluster {self.spec.scheduler}" if self.spec.scheduler else \
            f"{min(self.workers, max(len(self.tasks), 1))} worker(s)"
        return (f"{len(self.prepared)} runs, {len(self.kept)} kept, {len(self.todo)} to run in {len(self.tasks)} "
                f"tasks ({batched} in engine batches) on {where}")


def _settings_resolver(base: RunSpec, compiled) -> Callable[[RunSpec, tuple], RunSettings]:
    """Run settings of a point from its overlays' ``run:`` blocks (one compilation per overlay list) and flags."""
    from nwn_dsl.cache import compile_cached

    circuits = {tuple(base.overlays): compiled}

    def resolve(config: RunSpec, overlays: tuple) -> RunSettings:
        if overlays not in circuits:
            circuits[overlays] = compile_cached(config.circuit, [str(o) for o in overlays], base.params or None)
        return RunSettings(circuits[overlays], config)

    return resolve


def open_loop(body: str) -> bool:
    """Frozen bodies ignore their commands: their points can share an engine batch.

    Parameters
    ----------
    body : str
        A resolved body name: ``frozen``, ``frozen:<description>`` or a walking body.

    Returns
    -------
    bool
        True for a frozen body.

    Examples
    --------
    >>> open_loop("frozen"), open_loop("frozen:hector"), open_loop("hector")
    (True, True, False)
    """
    from simulate.bodies.registry import FROZEN

    return body.partition(":")[0] == FROZEN


def batch_key(config: RunSpec, settings: RunSettings, generated: Mapping[str, str] | None = None) -> tuple | None:
    """Runs with equal keys may share an engine batch (None: never batched).

    Parameters set per run (global, or per leg through a generated overlay, ``generated``) are
    left out: they usually change only numbers the engine keeps per copy. The worker compiles
    the runs and batches those whose circuits agree (:func:`simulate.batch_runner.batch_groups`).

    Parameters
    ----------
    config : RunSpec
        The run.
    settings : RunSettings
        Its resolved settings (body, posture, duration).
    generated : mapping of str to str, optional
        The generated overlays (path → content) of per-leg parameters, left out of the key.

    Returns
    -------
    tuple or None
        Circuit file, other overlays, duration, body, posture, physics step and recorded units;
        None for a body that is not frozen.
    """
    if not open_loop(settings.body):
        return None
    overlays = tuple(str(o) for o in config.overlays if str(o) not in (generated or {}))
    return (str(config.circuit), overlays, settings.duration, settings.body, settings.posture, config.physics_dt,
            tuple(config.record))


def _batch_key(p: PreparedPoint) -> tuple | None:
    return batch_key(p.config, p.settings, p.generated)


def _chunks(items: list, parts: int) -> list[list]:
    bounds = [round(len(items) * k / parts) for k in range(parts + 1)]
    return [items[a:b] for a, b in zip(bounds, bounds[1:]) if b > a]


def group_tasks(todo: Sequence[T], key: Callable[[T], tuple | None], workers: int,
                make: Callable[[list[T], bool], Task]) -> list[Task]:
    """Group runs into tasks: batches of runs with one ``key`` (not None), or single runs, in ``todo`` order.

    A batch group is split into as many tasks as there are workers (so all of them work), and
    into pieces of at most :data:`MAX_BATCH` copies.

    Parameters
    ----------
    todo : sequence
        The runs (prepared points, or the figure runs of :mod:`nwn.figures.runs`).
    key : callable
        ``key(run)``: its batch key (:func:`batch_key`), or None to run it alone.
    workers : int
    make : callable
        ``make(runs, batched)`` builds one task.

    Returns
    -------
    list of Task
        In the order of their first run.

    Examples
    --------
    >>> group_tasks(["a1", "b", "a2", "a3"], lambda s: "a" if s[0] == "a" else None, 2, lambda runs, b: (runs, b))
    [(['a1', 'a2'], True), (['b'], False), (['a3'], False)]
    """
    groups: dict[Any, list[tuple[int, T]]] = {}
    tasks: list[tuple[int, Task]] = []
    for index, item in enumerate(todo):
        found = key(item)
        if found is None:
            tasks.append((index, make([item], False)))
        else:
            groups.setdefault(found, []).append((index, item))
    for group in groups.values():
        parts = max(min(workers, len(group)), -(-len(group) // MAX_BATCH))
        for chunk in _chunks(group, parts):
            tasks.append((chunk[0][0], make([item for _, item in chunk], len(chunk) > 1)))
    return [task for _, task in sorted(tasks, key=lambda t: t[0])]


def make_tasks(todo: Sequence[PreparedPoint], batch: bool, workers: int,
               make: Callable[[list[PreparedPoint], bool], Task]) -> list[Task]:
    """Group the points into tasks: batches of frozen points sharing a circuit, or single points
    (:func:`group_tasks`; ``batch`` False: every point alone).

    Parameters
    ----------
    todo : sequence of PreparedPoint
        The points to run.
    batch : bool
        Whether to batch at all (``--no-batch``: False).
    workers : int
    make : callable
        ``make(points, batched)`` builds one task.

    Returns
    -------
    list of Task
        In the order of their first point.
    """
    return group_tasks(todo, _batch_key if batch else (lambda p: None), workers, make)


def _task_factory(spec: SweepSpec, cmd: list[str]):
    def make(prepared: list[PreparedPoint], batch: bool) -> Task:
        pts = [PointTask(p.point.name, p.config, _sweep_block(p, spec), str(spec.out / p.point.name))
               for p in prepared]
        generated = {k: v for p in prepared for k, v in p.generated.items()}
        return Task(pts, batch, spec.plots, cmd, generated)

    return make


def _sweep_block(p: PreparedPoint, spec: SweepSpec) -> dict[str, Any]:
    return {"name": p.point.name, "index": p.point.index, "point_hash": p.hash,
            "values": p.point.row(spec.axes), "plots": bool(spec.plots)}


def _reanalyze(path: Path, p: PreparedPoint, plots: bool) -> dict[str, Any]:
    """The summary of a kept run, recomputed when this sweep asks for another window or for plots."""
    asked = p.settings.t_start
    try:
        manifest = read_manifest(path)
        summary = read_json(path / SUMMARY_NAME)
    except (RunDirectoryError, OSError, JsonFileError):  # changed since the plan: analysed again (or refused)
        return analyse_run(path, asked, plots)
    window = summary.get("window") if isinstance(summary, dict) else None
    if not isinstance(window, dict):
        return analyse_run(path, asked, plots)
    if asked == manifest.analysis.t_start and ((manifest.sweep is not None and manifest.sweep.plots) or not plots):
        return summary
    if asked is not None and asked == window.get("t_start") and not plots:
        return summary
    return analyse_run(path, asked, plots)


def _execute(plan: SweepPlan, log: Callable[[str], None]) -> tuple[dict, dict, int]:
    """Run the tasks, write every run as it arrives; return (summaries, errors) by run name and
    how many runs the workers simulated in engine batches."""
    from nwn.sweep.execution import run_tasks

    spec, total = plan.spec, len(plan.todo)
    summaries: dict[str, Any] = {}
    errors: dict[str, str] = {}
    batched = 0
    bar = None
    if spec.progress:
        from tqdm import tqdm

        tqdm.monitor_interval = 0  # no monitor thread: the process pool forks this process
        bar = tqdm(total=total, unit="run", desc="sweep", dynamic_ncols=True, file=sys.stderr)
    results = run_tasks(plan.tasks, plan.workers, spec.scheduler)
    try:
        for result in results:
            _store(result, spec.out, summaries, errors)
            batched += result.batched
            if bar is not None:
                bar.update(len(result.runs) + len(result.errors))
    except KeyboardInterrupt:
        close = getattr(results, "close", None)
        if close is not None:
            close()
        log(f"sweep: interrupted; {len(summaries)} runs of {total} written, the rest left no trace. "
            "Run the same command again to continue.")
        raise
    finally:
        if bar is not None:
            bar.close()
    return summaries, errors, batched


def _store(result: TaskResult, out: Path, summaries: dict, errors: dict) -> None:
    for name, files in result.runs.items():
        write_run_files(out / name, files)
        summaries[name] = json.loads(files[SUMMARY_NAME])
    errors.update(result.errors)


def _workers(spec: SweepSpec) -> int:
    from nwn.sweep.execution import available_cores, dask_workers

    if spec.scheduler is not None:
        return dask_workers(spec.scheduler)
    workers = available_cores() if spec.workers is None else spec.workers
    return check_count(workers, "--workers", MAX_WORKERS, where=_HERE)


def plan_sweep(spec: SweepSpec) -> SweepPlan:
    """Resolve the sweep without running anything: compile, check the axes, find the kept runs, make tasks.

    Raises
    ------
    UsageError
        An axis that names an unknown parameter or leg, a folder that is not a sweep folder.
    CircuitError
        The circuit or an overlay is invalid.
    """
    if spec.scheduler is not None:  # a scheduler that is not one fails before anything is compiled
        from nwn.sweep.execution import probe

        probe(spec.scheduler)
    base = spec.base
    compiled, settings = resolve_run(base)
    check_params(list(spec.axes.params), compiled)
    remember(base, compiled)
    prepared = prepare_points(base, spec.axes, points(spec.axes), compiled, spec.out,
                              _settings_resolver(base, compiled))
    check_folder(spec.out)
    kept: dict[str, Any] = {}
    if not spec.force:
        for p in prepared:
            summary = kept_run(spec.out / p.point.name, p.hash)
            if summary is not None:
                kept[p.point.name] = summary
    todo = [p for p in prepared if p.point.name not in kept]
    for p in todo:  # a user's file or folder where a run would go stops the sweep before it starts
        if os.path.lexists(spec.out / p.point.name):
            check_target(spec.out / p.point.name, RUN, force=True)
    workers = _workers(spec)
    tasks = make_tasks(todo, spec.batch, workers, _task_factory(spec, command_line()))
    return SweepPlan(spec, settings, prepared, kept, tasks, workers)


def run_sweep(spec: SweepSpec | SweepPlan, log: Callable[[str], None] | None = None) -> Sweep:
    """Run (or continue) a sweep: write the run directories and the results table.

    Parameters
    ----------
    spec
        What to sweep, or its plan (:func:`plan_sweep`).
    log
        Called with one line before the runs start, and after an interruption.

    Returns
    -------
    Sweep
        The sweep folder's record: its rows (axes and metrics), the runs, the errors.

    Raises
    ------
    UsageError, CircuitError
        As :func:`plan_sweep`.
    KeyboardInterrupt
        Interrupted: the runs written so far stay, the next call continues.
    """
    plan = spec if isinstance(spec, SweepPlan) else plan_sweep(spec)
    with lock(plan.spec.out):
        return _run_plan(plan, log or (lambda line: None))


def _run_plan(plan: SweepPlan, log: Callable[[str], None]) -> Sweep:
    """:func:`run_sweep` while this process holds the sweep folder's lock (:mod:`analysis.outputs`)."""
    spec, out = plan.spec, plan.spec.out
    check_folder(out)
    claim(out, SWEEP)
    clean_stale(out, [p.point.name for p in plan.prepared])
    for p in plan.todo:
        write_generated(out, p.generated)
    write_json_atomic(out / SWEEP_FILE, _sweep_json(spec.base, spec.axes, plan.prepared))
    log(f"sweep: {plan.describe()}")
    wall = time.perf_counter()
    summaries, errors, ran_batched = _execute(plan, log)
    wall = time.perf_counter() - wall
    kept = {name: _reanalyze(out / name, p, spec.plots) for p in plan.prepared
            if (name := p.point.name) in plan.kept}
    rows = _rows(plan.prepared, spec.axes, {**kept, **summaries}, errors, spec.metrics)
    _write_results(rows, out, spec.base, plan.settings)
    return Sweep(out, tuple(rows), dict(errors), simulated=len(summaries), kept=len(kept), batched=ran_batched,
                 wall_s=wall)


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


def _sweep_json(base: RunSpec, axes: Axes, prepared: list[PreparedPoint]) -> dict[str, Any]:
    return {"schema": "nwn.sweep/1", "command_line": command_line(), "experiment": base.experiment,
            "circuit": str(base.circuit), "axes": axes.columns(),
            "points": [{"run": p.point.name, "point_hash": p.hash, **p.point.row(axes)} for p in prepared]}


def _write_results(rows: list[dict[str, Any]], out: Path, base: RunSpec, settings: RunSettings) -> None:
    write_csv(rows, out / RESULTS_CSV)
    header = (f"# nwn sweep: {base.experiment or 'no experiment'}\n\n"
              f"Command: `{shlex.join(command_line())}`\n\n"
              f"Circuit {base.circuit}; overlays: {', '.join(str(o) for o in base.overlays) or 'none'}; "
              f"{settings.duration:g} s per run, body {settings.body}. "
              f"{_COLUMNS[open_loop(settings.body)]}\n\n")
    atomic_write_text(out / RESULTS_MD, header + markdown(rows))
