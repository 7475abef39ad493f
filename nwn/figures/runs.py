"""The runs behind the figures: configuration, reuse of matching run directories, execution.

Every run is an ordinary run directory (manifest, trace, summary) made by the sweep executor
(:mod:`nwn.sweep.execution`: worker processes or a Dask cluster; frozen-body runs of one circuit
share an engine batch), which streams its files back to this process. A directory is reused
when its manifest records the same circuit hash, overlay files, parameter overrides, resolved
settings (body, posture, velocity, duration, analysis window) and seed as the run would now
have, and its body description file is unchanged; otherwise it is simulated again.

With extra overlays (a hypothesis, ``nwn figures -o HYP.yaml``) each run keeps the settings it
has without them: they are resolved for the figure's own run and pinned, so a hypothesis
changes the circuit, never the conditions it is measured under. Replicates (``seeds``) are the
walking runs again from random start postures, one per seed.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from analysis.bounded import JsonFileError
from analysis.manifest import Manifest
from nwn.errors import UsageError
from nwn.run.manifest import file_digest
from nwn.run.settings import RunSpec
from nwn_dsl.errors import CircuitError, Location, display_path

from .catalog import Catalog, RunEntry

__all__ = ["RANDOM_POSTURE", "RUNS_DIR", "SEEDS_DIR", "RunJob", "RunOutcome", "RunPlan", "describe", "execute",
           "jobs_for", "matches", "plan_runs", "replicate_dir", "replicate_plans", "run_dir"]

_HERE = Location("nwn figures")
RUNS_DIR = "runs"
#: Folder of the replicate runs (``--seeds``) beside ``runs/``.
SEEDS_DIR = "seeds"
#: The posture a replicate starts from (drawn from its seed by the body description).
RANDOM_POSTURE = "random"


@dataclass(frozen=True)
class RunPlan:
    """One run to have on disk: its owner figure, name, configuration and whether it can run.

    ``replicate`` is the seed of a replicate from a random start posture (None: the figure's run).

    Attributes
    ----------
    figure : str
        The figure that owns the run (a run shared by ``ref`` is planned under its owner).
    name : str
        The run's name in the catalogue.
    config : RunSpec or None
        What to run; None when it cannot be run.
    missing : str or None
        Why it cannot be run (e.g. its experiment file is absent).
    replicate : int or None
        The seed of a replicate, or None.

    Examples
    --------
    >>> RunPlan("fig7", "b50", None).key, RunPlan("fig7", "b50", None, replicate=2).key
    ('fig7/b50', 'fig7/b50#seed=2')
    """

    figure: str
    name: str
    config: RunSpec | None
    missing: str | None = None
    replicate: int | None = None

    @property
    def key(self) -> str:
        """``fig7/b50``, or ``fig7/b50#seed=2`` for a replicate."""
        base = f"{self.figure}/{self.name}"
        return base if self.replicate is None else f"{base}#seed={self.replicate}"


@dataclass(frozen=True)
class RunJob:
    """A plan and the run directory it is written to; ``key`` names it among all jobs of one call.

    Attributes
    ----------
    plan : RunPlan
    target : pathlib.Path
        The run directory.
    key : str
        The plan's key, prefixed to tell several figures folders apart (:func:`jobs_for`).
    """

    plan: RunPlan
    target: Path
    key: str


@dataclass(frozen=True)
class RunOutcome:
    """What happened to a run: ``ran``, ``reused``, ``missing`` (cannot be run) or ``failed``.

    Attributes
    ----------
    key : str
        The job's key.
    status : str
        ``"ran"``, ``"reused"``, ``"missing"`` or ``"failed"``.
    seconds : float
        The run's recorded total time when it ran; the time to verify it when reused; else 0.
    message : str
        Why it is missing or failed (one line); empty otherwise.
    """

    key: str
    status: str
    seconds: float = 0.0
    message: str = ""


def run_dir(out: Path, figure: str, name: str) -> Path:
    """``DIR/runs/<figure>/<run>``.

    Parameters
    ----------
    out : pathlib.Path
        The figures folder.
    figure, name : str
        The owner figure and the run's name.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> run_dir(Path("figs"), "fig7", "b50").as_posix()
    'figs/runs/fig7/b50'
    """
    return out / RUNS_DIR / figure / name


def replicate_dir(out: Path, figure: str, name: str, seed: int) -> Path:
    """``DIR/seeds/<figure>/<run>/seed-<k>``: a replicate of a figure's run from a random start.

    Parameters
    ----------
    out : pathlib.Path
        The figures folder.
    figure, name : str
        The owner figure and the run's name.
    seed : int
        The replicate's seed.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> replicate_dir(Path("figs"), "fig7", "b50", 2).as_posix()
    'figs/seeds/fig7/b50/seed-2'
    """
    return out / SEEDS_DIR / figure / name / f"seed-{seed}"


def _config(circuit: Path, entry: RunEntry, duration: float) -> tuple[RunSpec | None, str | None]:
    from simulate.runner import Schedule

    overlays: list[Path] = []
    if entry.experiment:
        path = circuit.parent / "experiments" / f"{entry.experiment}.yaml"
        if not path.is_file():
            return None, f"experiment '{entry.experiment}' does not exist ({display_path(path)} is absent)"
        overlays.append(path)
    overlays += [circuit.parent / o for o in entry.overlays]
    velocity = None if entry.velocity is None else Schedule.from_text(str(entry.velocity))
    return RunSpec(circuit=circuit, overlays=overlays, params=dict(entry.set), velocity=velocity,
                   duration=duration, seed=0, body=entry.body, posture=entry.posture,
                   experiment=entry.experiment), None


def _pinned(config: RunSpec, overlays: Sequence[Path]) -> RunSpec:
    """``config`` with ``overlays`` applied last and every setting it resolves to without them pinned."""
    from nwn.run.orchestrate import resolve_run

    _, settings = resolve_run(config)
    return replace(config, overlays=[*config.overlays, *overlays], body=settings.body, posture=settings.posture,
                   velocity=settings.velocity, duration=settings.duration,
                   t_start=settings.t_start if settings.t_start is not None else config.t_start)


def plan_runs(catalog: Catalog, circuit: Path, figures: Sequence[str], quick: bool,
              overlays: Sequence[Path] = ()) -> list[RunPlan]:
    """The distinct runs the chosen figures need (shared runs once, under their owner).

    ``overlays`` (a hypothesis) are applied after each run's own, with its settings pinned.

    Parameters
    ----------
    catalog : Catalog
        The figure catalogue.
    circuit : pathlib.Path
        The circuit file; experiments and overlays are looked up beside it.
    figures : sequence of str
        The figure ids (of the catalogue).
    quick : bool
        Shorten each run to its ``quick_duration`` (else the catalogue's).
    overlays : sequence of pathlib.Path, optional
        Extra overlays applied last to every run that can run.

    Returns
    -------
    list of RunPlan
        In the order first needed; a plan whose experiment file is absent has no ``config``.

    Raises
    ------
    CircuitError
        A run's ``ref`` is unknown or points at another ref, or (with ``overlays``) the circuit
        with them does not compile.
    UsageError
        With ``overlays``, settings that cannot be run.
    """
    plans: dict[str, RunPlan] = {}
    for fig_id in figures:
        for ref in catalog.figures[fig_id].runs:
            owner, entry = catalog.run(fig_id, ref.name)
            if f"{owner}/{entry.name}" in plans:
                continue
            assert entry.duration is not None  # the catalogue guarantees it for non-ref runs
            duration = min(entry.duration, entry.quick_duration or catalog.quick_duration) if quick else entry.duration
            config, missing = _config(circuit, entry, duration)
            if config is not None and overlays:
                config = _pinned(config, overlays)
            plan = RunPlan(owner, entry.name, config, missing)
            plans[plan.key] = plan
    return list(plans.values())


def walking(config: RunSpec) -> bool:
    """True when the run's body walks (is not open loop): its start posture changes the walk."""
    from nwn.run.orchestrate import resolve_run
    from nwn.sweep.core import open_loop

    _, settings = resolve_run(config)
    return not open_loop(settings.body)


def replicate_plans(plans: Sequence[RunPlan], seeds: Iterable[int]) -> list[RunPlan]:
    """Every walking plan again from a random start posture, once per seed (frozen runs have none).

    Parameters
    ----------
    plans : sequence of RunPlan
        The figures' runs; plans without a ``config`` are skipped.
    seeds : iterable of int

    Returns
    -------
    list of RunPlan
        Copies with ``posture="random"``, the seed in ``config.seed`` and ``replicate``.

    Raises
    ------
    CircuitError, UsageError
        A plan's configuration cannot be resolved (to tell whether its body walks).
    """
    seeds = list(seeds)
    out = []
    for plan in plans:
        if plan.config is None or not seeds or not walking(plan.config):
            continue
        out += [replace(plan, config=replace(plan.config, posture=RANDOM_POSTURE, seed=k), replicate=k)
                for k in seeds]
    return out


def jobs_for(plans: Sequence[RunPlan], out: Path, prefix: str = "") -> list[RunJob]:
    """The jobs of ``plans`` in the figures folder ``out`` (keys prefixed, to tell several folders apart).

    Parameters
    ----------
    plans : sequence of RunPlan
    out : pathlib.Path
        The figures folder: figure runs go to :func:`run_dir`, replicates to :func:`replicate_dir`.
    prefix : str, optional
        Put before each plan's key.

    Returns
    -------
    list of RunJob

    Examples
    --------
    >>> [(j.target.as_posix(), j.key) for j in jobs_for([RunPlan("fig7", "b50", None)], Path("h"), "hyp:")]
    [('h/runs/fig7/b50', 'hyp:fig7/b50')]
    """
    return [RunJob(p, run_dir(out, p.figure, p.name) if p.replicate is None else
                   replicate_dir(out, p.figure, p.name, p.replicate), prefix + p.key) for p in plans]


def _expected(config: RunSpec, compiled, settings) -> dict[str, Any]:
    """What the manifest of this configuration would record now."""
    return {
        "circuit_hash": compiled.content_hash(),
        "overlays": [file_digest(o) for o in config.overlays],
        "param_overrides": {k: float(v) for k, v in config.params.items()},
        "settings": settings.to_json(),
        "seed": config.seed,
    }


def _recorded(manifest: Manifest) -> dict[str, Any]:
    return {
        "circuit_hash": manifest.circuit_hash,
        "overlays": [o.sha256 for o in manifest.circuit.overlays],
        "param_overrides": dict(manifest.param_overrides),
        "settings": manifest.to_json()["settings"],
        "seed": manifest.seed,
    }


def _body_unchanged(manifest: Manifest) -> bool:
    """The body description the run used still has the recorded SHA-256 (or the body has none)."""
    path, digest = manifest.body.description, manifest.body.description_sha256
    if not path:
        return True
    try:
        return Path(path).is_file() and file_digest(path) == digest
    except (OSError, JsonFileError):  # not a regular file: not the one the run used
        return False


def _matches(path: Path, config: RunSpec, compiled, settings) -> bool:
    from analysis.run_dir import SUMMARY_NAME, RunDirectoryError, read_manifest

    try:
        manifest = read_manifest(path)
    except RunDirectoryError:
        return False
    if not isinstance(manifest, Manifest) or SUMMARY_NAME not in manifest.files or not _body_unchanged(manifest):
        return False
    return _recorded(manifest) == _expected(config, compiled, settings)


def matches(path: Path, config: RunSpec) -> bool:
    """True when ``path`` is a complete, verified run directory of exactly this configuration.

    Complete: its manifest lists a summary. Verified: the manifest records the circuit hash,
    overlay digests, parameter overrides, resolved settings and seed ``config`` has now, and the
    body description file it names is unchanged.

    Parameters
    ----------
    path : pathlib.Path
        A run directory (or a path that is not one: False).
    config : RunSpec

    Returns
    -------
    bool

    Raises
    ------
    CircuitError, UsageError
        ``config`` itself cannot be resolved.
    """
    from nwn.run.orchestrate import resolve_run

    compiled, settings = resolve_run(config)
    return _matches(path, config, compiled, settings)


def default_workers() -> int:
    from nwn.sweep.execution import available_cores

    return available_cores()


@dataclass(frozen=True)
class _Pending:
    job: RunJob
    settings: Any


def _triage(jobs: Sequence[RunJob]) -> tuple[list[RunOutcome], list[_Pending]]:
    """Outcomes of the jobs that need no simulation (missing, reused, unresolvable) and the rest."""
    from nwn.run.orchestrate import resolve_run

    done, todo = [], []
    for job in jobs:
        start = time.perf_counter()
        if job.plan.config is None:
            done.append(RunOutcome(job.key, "missing", 0.0, job.plan.missing or ""))
            continue
        try:
            compiled, settings = resolve_run(job.plan.config)
        except CircuitError as exc:
            done.append(RunOutcome(job.key, "failed", 0.0, str(exc).splitlines()[0]))
            continue
        if _matches(job.target, job.plan.config, compiled, settings):
            done.append(RunOutcome(job.key, "reused", time.perf_counter() - start))
        else:
            todo.append(_Pending(job, settings))
    return done, todo


def _tasks(todo: Sequence[_Pending], workers: int, batch: bool) -> list:
    from nwn.run.manifest import command_line
    from nwn.sweep.core import batch_key, group_tasks
    from nwn.sweep.worker import PointTask, Task

    cmd = command_line()

    def make(items: list[_Pending], batched: bool) -> Task:
        return Task([PointTask(p.job.key, p.job.plan.config, None, str(p.job.target)) for p in items], batched,
                    False, cmd)

    def key(p: _Pending) -> tuple | None:
        return batch_key(p.job.plan.config, p.settings) if batch else None

    return group_tasks(todo, key, workers, make)


def _seconds(files: dict[str, bytes]) -> float:
    from analysis.run_dir import MANIFEST_NAME

    try:
        return float(json.loads(files[MANIFEST_NAME])["timing"]["total_s"])
    except (KeyError, TypeError, ValueError):
        return 0.0


def execute(jobs: Sequence[RunJob], workers: int | None = None, quiet: bool = False,
            report: Callable[[RunOutcome], None] | None = None, scheduler: str | None = None,
            batch: bool = True) -> dict[str, RunOutcome]:
    """Reuse or simulate every job, ``workers`` processes at a time (or on the Dask cluster ``scheduler``).

    Longest runs first, so the pool stays busy; frozen-body runs of one circuit run as one
    engine batch unless ``batch`` is False. Each run directory is written here, atomically, as
    its files arrive.

    Returns
    -------
    dict
        Job key → :class:`RunOutcome`.

    Raises
    ------
    UsageError
        Fewer than one worker, or a scheduler address that is not one.
    """
    from nwn.sweep.execution import dask_workers, run_tasks
    from nwn.sweep.store import clean_stale, write_run_files

    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be at least 1, got {workers}", _HERE)
    n = dask_workers(scheduler) if scheduler is not None else (workers or default_workers())
    outcomes: dict[str, RunOutcome] = {}
    bar = None if quiet else _bar(len(jobs))
    try:
        done, todo = _triage(jobs)
        for outcome in done:
            _done(outcome, outcomes, bar, report)
        todo.sort(key=lambda p: -(p.job.plan.config.duration or 0.0))
        for p in todo:
            clean_stale(p.job.target.parent, [p.job.target.name])
        targets = {p.job.key: p.job.target for p in todo}
        results = run_tasks(_tasks(todo, n, batch), n, scheduler)
        try:
            for result in results:
                for key, files in result.runs.items():
                    write_run_files(targets[key], files)
                    _done(RunOutcome(key, "ran", _seconds(files)), outcomes, bar, report)
                for key, message in result.errors.items():
                    _done(RunOutcome(key, "failed", 0.0, message.splitlines()[0]), outcomes, bar, report)
        except KeyboardInterrupt:
            close = getattr(results, "close", None)
            if close is not None:
                close()
            raise
    finally:
        if bar is not None:
            bar.close()
    return outcomes


def describe(outcome: RunOutcome) -> str:
    """One progress line: ``fig3/v50: ran (41.2 s)``.

    Parameters
    ----------
    outcome : RunOutcome

    Returns
    -------
    str
        The key, status and seconds, then the message when there is one.

    Examples
    --------
    >>> describe(RunOutcome("fig3/v50", "ran", 41.23))
    'fig3/v50: ran (41.2 s)'
    >>> describe(RunOutcome("fig3/b0", "missing", message="experiment 'x' does not exist"))
    "fig3/b0: missing (0.0 s): experiment 'x' does not exist"
    """
    text = f"{outcome.key}: {outcome.status} ({outcome.seconds:.1f} s)"
    return f"{text}: {outcome.message}" if outcome.message else text


def _done(outcome: RunOutcome, outcomes: dict[str, RunOutcome], bar, report) -> None:
    outcomes[outcome.key] = outcome
    if bar is not None:
        bar.write(describe(outcome), file=sys.stderr)
        bar.update(1)
    if report is not None:
        report(outcome)


def _bar(total: int):
    from tqdm import tqdm

    tqdm.monitor_interval = 0  # no monitor thread: the process pool forks this process
    return tqdm(total=total, unit="run", desc="figure runs", file=sys.stderr, leave=False)

