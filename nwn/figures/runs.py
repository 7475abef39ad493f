"""The runs behind the figures: configuration, reuse of matching run directories, parallel execution.

Every run goes through :func:`nwn.run.orchestrate.run_experiment`, so its directory is an ordinary
run directory (manifest, trace, summary). A directory is reused when its manifest records the
same circuit hash, overlay files, parameter overrides, resolved settings (body, posture,
velocity, duration, analysis window) and seed as the run would now have, and its body
description file is unchanged; otherwise it is simulated again.
Runs execute in worker processes.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analysis.manifest import Manifest
from nwn.errors import UsageError
from nwn.run.manifest import file_digest
from nwn.run.settings import RunSpec
from nwn_dsl.errors import CircuitError, Location, display_path

from .catalog import Catalog, RunEntry

__all__ = ["RunOutcome", "RunPlan", "describe", "execute", "matches", "plan_runs", "run_dir"]

_HERE = Location("nwn figures")
RUNS_DIR = "runs"


@dataclass(frozen=True)
class RunPlan:
    """One run to have on disk: its owner figure, name, configuration and whether it can run.

    Attributes
    ----------
    figure, name : str
    config : RunSpec or None
    missing : str or None
        Why it cannot run (an unknown experiment).
    key : str
        ``"<figure>/<name>"``.
    """

    figure: str
    name: str
    config: RunSpec | None
    missing: str | None = None

    @property
    def key(self) -> str:
        return f"{self.figure}/{self.name}"


@dataclass(frozen=True)
class RunOutcome:
    """What happened to a run.

    Attributes
    ----------
    key : str
    status : str
        ``ran``, ``reused``, ``missing`` (cannot be run) or ``failed``.
    seconds : float
    message : str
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
    figure, name : str

    Returns
    -------
    pathlib.Path
    """
    return out / RUNS_DIR / figure / name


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


def plan_runs(catalog: Catalog, circuit: Path, figures: Sequence[str], quick: bool) -> list[RunPlan]:
    """The distinct runs the chosen figures need (shared runs once, under their owner).

    Parameters
    ----------
    catalog : Catalog
    circuit : pathlib.Path
    figures : sequence of str
    quick : bool

    Returns
    -------
    list of RunPlan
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
            plan = RunPlan(owner, entry.name, config, missing)
            plans[plan.key] = plan
    return list(plans.values())


def _expected(config: RunSpec) -> dict[str, Any]:
    """What the manifest of this configuration would record now (compiles the circuit)."""
    from nwn.run.orchestrate import resolve_run

    compiled, settings = resolve_run(config)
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
    return Path(path).is_file() and file_digest(path) == digest


def matches(path: Path, config: RunSpec) -> bool:
    """Whether ``path`` is a complete, verified run directory of exactly this configuration.

    Compared: circuit hash, overlay files (SHA-256), parameter overrides, velocity schedule,
    duration, seed and body (kind, posture, SHA-256 of the description).

    Parameters
    ----------
    path : pathlib.Path
    config : RunSpec

    Returns
    -------
    bool
    """
    from analysis.run_dir import SUMMARY_NAME, RunDirectoryError, read_manifest

    try:
        manifest = read_manifest(path)
    except RunDirectoryError:
        return False
    if not isinstance(manifest, Manifest) or SUMMARY_NAME not in manifest.files or not _body_unchanged(manifest):
        return False
    return _recorded(manifest) == _expected(config)


def _run_one(plan: RunPlan, out: Path) -> RunOutcome:
    """Worker: reuse or simulate one run (raises nothing; failures become an outcome)."""
    from nwn.run.orchestrate import run_experiment

    start = time.perf_counter()
    target = run_dir(out, plan.figure, plan.name)
    if plan.config is None:
        return RunOutcome(plan.key, "missing", 0.0, plan.missing or "")
    try:
        if matches(target, plan.config):
            return RunOutcome(plan.key, "reused", time.perf_counter() - start)
        run_experiment(plan.config, target, force=True, quiet=True)
    except (CircuitError, FloatingPointError, OSError) as exc:
        return RunOutcome(plan.key, "failed", time.perf_counter() - start, str(exc).splitlines()[0])
    return RunOutcome(plan.key, "ran", time.perf_counter() - start)


def default_workers() -> int:
    return os.cpu_count() or 1


def execute(plans: Sequence[RunPlan], out: Path, workers: int | None = None, quiet: bool = False,
            report: Callable[[RunOutcome], None] | None = None) -> dict[str, RunOutcome]:
    """Run (or reuse) every plan, ``workers`` at a time; longest first, so the pool stays busy.

    Parameters
    ----------
    plans : sequence of RunPlan
    out : pathlib.Path
    workers : int, optional
    quiet : bool, optional
    report : callable, optional
        Called with each :class:`RunOutcome` as it comes.

    Returns
    -------
    dict of str to RunOutcome

    Raises
    ------
    UsageError
        ``workers`` below 1.
    """
    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be at least 1, got {workers}", _HERE)
    n = workers or default_workers()
    order = sorted(plans, key=lambda p: -(p.config.duration if p.config else 0.0))
    outcomes: dict[str, RunOutcome] = {}
    bar = None if quiet else _bar(len(order))
    try:
        if n == 1:
            for plan in order:
                _done(_run_one(plan, out), outcomes, bar, report)
        else:
            with ProcessPoolExecutor(max_workers=n) as pool:
                futures = [pool.submit(_run_one, plan, out) for plan in order]
                for future in as_completed(futures):
                    _done(future.result(), outcomes, bar, report)
    finally:
        if bar is not None:
            bar.close()
    return outcomes


def describe(outcome: RunOutcome) -> str:
    """One progress line.

    Parameters
    ----------
    outcome : RunOutcome

    Returns
    -------
    str

    Examples
    --------
    >>> describe(RunOutcome("fig3/v50", "ran", 41.2))
    'fig3/v50: ran (41.2 s)'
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

    return tqdm(total=total, unit="run", desc="figure runs", file=sys.stderr, leave=False)
