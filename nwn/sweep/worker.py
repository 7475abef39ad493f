"""What a sweep worker does with one task: simulate its points and return the run directories.

A task is one point, or a group of frozen-body points that share a compiled circuit and run as
one engine batch. The worker makes the files of each run directory (manifest, trace, summary)
in memory with the ordinary writer's encoders (plots, when asked, in a scratch folder) and
returns their contents: the client writes them into the sweep folder (:mod:`nwn.sweep.store`). The same function runs
in the client process, in a process-pool worker or on a Dask worker, so the bytes are the same
whichever way a sweep runs.

The inputs (circuit and overlay files) must be readable at the same paths on every worker, as
they are on one machine or with a shared checkout; the overlays the sweep generates travel with
the task and are written where they are missing.
"""

from __future__ import annotations

import datetime as dt
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analysis.manifest import SweepRecord
from analysis.run_dir import run_dir_files
from nwn.errors import NwnWarning
from nwn.run.manifest import build_manifest
from nwn.run.orchestrate import make_body
from nwn.run.settings import RunSettings, RunSpec
from nwn.sweep.points import compile_key
from nwn_dsl.cache import compile_cached
from nwn_dsl.errors import CircuitError
from simulate.batch_runner import BatchFloatingPointError, batch_groups, run_open_loop_batch
from simulate.runner import Runner

__all__ = ["PointTask", "Task", "TaskResult", "analyse_run", "remember", "run_task", "warm_up"]

#: Compiled circuits kept per process (points with equal compile keys share one).
_CACHE_SIZE = 8
_compiled_cache: dict[tuple, Any] = {}


@dataclass
class PointTask:
    """One point to simulate.

    Attributes
    ----------
    name : str
        Its run-directory name.
    config : RunSpec
    sweep : dict or None
        The manifest's ``sweep`` block (None for a run that is not a sweep point, e.g. a figure's run).
    target : str
        The run directory's final path (recorded in its summary).
    """

    name: str
    config: RunSpec
    sweep: dict[str, Any] | None
    target: str


@dataclass
class Task:
    """Points run together (``batch``: as one engine batch if they allow it).

    Attributes
    ----------
    points : list of PointTask
    batch : bool
    plots : bool
    command_line : list of str
        The client's command, for the manifests.
    generated : dict of str to str
        Generated overlays (path → text) the worker writes before compiling.
    """

    points: list[PointTask]
    batch: bool
    plots: bool
    command_line: list[str]
    generated: dict[str, str] = field(default_factory=dict)


@dataclass
class TaskResult:
    """What a task produced.

    Attributes
    ----------
    runs : dict of str to dict of str to bytes
        Run name → file name → content (the client writes them).
    errors : dict of str to str
        Run name → message, for the points that failed.
    batched : int
        Points simulated in engine batches.
    """

    runs: dict[str, dict[str, bytes]]
    errors: dict[str, str]
    batched: int = 0


def remember(config: RunSpec, compiled) -> None:
    """Keep ``compiled`` as this process's compilation of ``config`` (the client's base circuit).

    Forked workers then find it instead of compiling again.

    Parameters
    ----------
    config : RunSpec
    compiled : CompiledCircuit
    """
    if len(_compiled_cache) >= _CACHE_SIZE:
        _compiled_cache.pop(next(iter(_compiled_cache)))
    _compiled_cache[compile_key(config)] = compiled


def _compiled(config: RunSpec):
    key = compile_key(config)
    if key not in _compiled_cache:
        remember(config, compile_cached(config.circuit, [str(o) for o in config.overlays], config.params or None))
    return _compiled_cache[key]


def _materialize(generated: dict[str, str]) -> None:
    for path, text in generated.items():
        p = Path(path)
        if not p.is_file() or p.read_text(encoding="utf-8") != text:
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text, encoding="utf-8")


def _runner(point: PointTask) -> tuple[Runner, RunSettings]:
    compiled = _compiled(point.config)
    with warnings.catch_warnings():
        # the client warned about these settings when it planned the sweep
        warnings.simplefilter("ignore", NwnWarning)
        settings = RunSettings(compiled, point.config)
    body = make_body(settings, point.config)
    return Runner(compiled, body, settings.inputs, record=point.config.record), settings


def analyse_run(path: Path, t_start: float | None, plots: bool) -> dict[str, Any]:
    """Write (and return) the summary.json of a stored run; with ``plots`` also its footfall and burst plots.

    A sweep of many runs wants the table first: each plot costs more than the summary.

    Parameters
    ----------
    path : pathlib.Path
    t_start : float or None
    plots : bool

    Returns
    -------
    dict
        The summary.
    """
    from analysis.summary import analyze

    return analyze(path, t_start=t_start, quiet=True, plots=plots)


def _files(point: PointTask, task: Task, runner: Runner, settings: RunSettings, result,
           started: str) -> dict[str, bytes]:
    """The run directory's files as bytes, made in memory; plots (if asked) need a scratch folder."""
    from analysis.summary import analyze_run

    manifest = build_manifest(point.config, settings, runner.compiled, runner.body, result, started)
    update: dict[str, Any] = {"command_line": tuple(task.command_line)}
    if point.sweep is not None:
        update["sweep"] = SweepRecord(**point.sweep)
    manifest = manifest.model_copy(update=update)

    def analyze(run, folder: Path) -> dict[str, Any]:
        return analyze_run(run, folder, t_start=settings.t_start, plots=task.plots)

    if not task.plots:
        return run_dir_files(point.target, manifest, result.trace, analyze)
    with tempfile.TemporaryDirectory(prefix="nwn-sweep-") as tmp:
        return run_dir_files(point.target, manifest, result.trace, analyze, folder=Path(tmp))


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="seconds")


def _run_one(point: PointTask, task: Task, result: TaskResult) -> None:
    started = _now()
    try:
        runner, settings = _runner(point)
        try:
            run = runner.run(settings.duration, seed=point.config.seed, quiet=True)
        finally:
            runner.body.close()
        result.runs[point.name] = _files(point, task, runner, settings, run, started)
    except (CircuitError, FloatingPointError, ValueError) as exc:
        result.errors[point.name] = str(exc)


def _run_batches(task: Task, result: TaskResult) -> list[PointTask]:
    """Run the task's points in engine batches of points whose circuits allow one; return the
    points left to run one by one (alone in their group, or in a batch where a copy failed)."""
    started = _now()
    built = [_runner(p) for p in task.points]
    alone: list[PointTask] = []
    try:
        for group in batch_groups([runner for runner, _ in built]):
            points = [task.points[k] for k in group]
            runners = [built[k][0] for k in group]
            settings = [built[k][1] for k in group]
            if len(group) == 1 or len({s.duration for s in settings}) != 1:
                alone += points
                continue
            try:
                runs = run_open_loop_batch(runners, settings[0].duration, [p.config.seed for p in points])
            except BatchFloatingPointError:
                alone += points
                continue
            for point, runner, setting, run in zip(points, runners, settings, runs):
                result.runs[point.name] = _files(point, task, runner, setting, run, started)
            result.batched += len(group)
    finally:
        for runner, _ in built:
            runner.body.close()
    return alone


def warm_up(tasks: list[Task]) -> None:
    """Load in this process what the tasks' first runs would load.

    The body's modules and the engine's compiled kernels (from numba's disk cache) for each
    batch size of the tasks: a process pool forked afterwards shares them, instead of every
    worker loading its own.

    Parameters
    ----------
    tasks : list of Task
    """
    from simulate.engine import Engine

    if tasks:
        runner, _ = _runner(tasks[0].points[0])
        runner.body.close()
    sizes = {(compile_key(t.points[0].config), len(t.points) if t.batch else 1): t.points[0] for t in tasks}
    for (_, size), point in sizes.items():
        Engine(_compiled(point.config), batch=size).run(0)


def run_task(task: Task) -> TaskResult:
    """Simulate the task's points; errors of single points are reported, not raised.

    A batch whose copies cannot share an engine, or in which a copy goes non-finite, is run point
    by point instead, so every point gets the result (or error) it gets alone.

    Parameters
    ----------
    task : Task

    Returns
    -------
    TaskResult
    """
    _materialize(task.generated)
    result = TaskResult({}, {})
    singles = task.points
    if task.batch and len(task.points) > 1:
        try:
            singles = _run_batches(task, result)
        except (CircuitError, ValueError):
            result = TaskResult({}, {})
    for point in singles:
        _run_one(point, task, result)
    return result
