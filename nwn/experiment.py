"""One experiment end to end: compile, build the body, run, write the run directory, analyse.

The CLI, the demo, the benchmarks and the tests all go through :func:`run_experiment`, so a
run directory always records the same manifest fields however it was produced.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nwn_dsl.cache import compile_cached
from nwn_dsl.errors import CircuitError, Location
from simulate.runner import Runner, RunResult, Schedule, TickHook

from .rundir import check_target, command_line, file_digest, versions, write_run_dir

BODIES = ("hector", "frozen")
#: Global input driven by ``velocity=``.
VELOCITY_INPUT = "velocity"


@dataclass
class ExperimentConfig:
    """Everything that determines a run (and goes into its manifest)."""

    circuit: Path
    overlays: list[Path] = field(default_factory=list)
    params: dict[str, float] = field(default_factory=dict)
    velocity: Schedule | None = None
    duration: float = 30.0
    seed: int | None = 0
    body: str = "hector"
    posture: str = "start"
    physics_dt: float | None = None
    record: list[str] = field(default_factory=list)
    experiment: str | None = None
    gui: bool = False


def make_body(config: ExperimentConfig):
    """The body named by ``config.body``."""
    from simulate.bodies.frozen import FrozenBody
    from simulate.bodies.hector import PyBulletHector

    try:
        if config.body == "frozen":
            return FrozenBody(posture=config.posture, seed=config.seed)
        if config.body == "hector":
            return PyBulletHector(posture=config.posture, physics_dt=config.physics_dt, gui=config.gui,
                                  seed=config.seed)
    except ValueError as exc:
        raise CircuitError(str(exc), Location("nwn run")) from None
    raise CircuitError(f"unknown body '{config.body}'; choose one of {', '.join(BODIES)}", Location("nwn run"))


def default_velocity(compiled) -> Schedule:
    """The velocity unit's initial value: the circuit's own default."""
    return Schedule.parse(float(compiled.init[compiled.index(VELOCITY_INPUT)]))


def build_manifest(config: ExperimentConfig, compiled, body, result: RunResult, started: str) -> dict[str, Any]:
    """The manifest: what was run, with what, and how fast."""
    from simulate.bodies.description import DEFAULT_PATH

    graph = compiled.graph.graph
    timing = result.timing.to_dict(result.duration)
    description = getattr(body, "description", None)
    return {
        "schema": "nwn.run.manifest/1",
        "experiment": config.experiment,
        "circuit": {
            "path": str(config.circuit),
            "name": graph.get("name"),
            "files": [{"path": f, "sha256": file_digest(f)} for f in compiled.files],
            "overlays": [{"path": str(f), "sha256": file_digest(f)} for f in compiled.overlays],
            "hash": compiled.content_hash(),
        },
        "circuit_hash": compiled.content_hash(),
        "params": dict(graph.get("params", {})),
        "instance_params": dict(graph.get("instance_params", {})),
        "param_overrides": dict(config.params),
        "inputs": {name: s.to_json() for name, s in result.schedules.items()},
        "velocity_schedule": result.schedules[VELOCITY_INPUT].to_json() if VELOCITY_INPUT in result.schedules
        else None,
        "duration": result.duration,
        "n_ticks": result.n_ticks,
        "seed": config.seed,
        "body": {
            "kind": config.body,
            "posture": config.posture,
            "physics_dt": getattr(body, "physics_dt", None),
            "control_dt": body.control_dt,
            "description": str(DEFAULT_PATH) if description is not None else None,
            "description_sha256": file_digest(DEFAULT_PATH) if description is not None else None,
            "sensors": len(body.sensor_names),
            "commands": len(body.command_names),
        },
        "control_dt": body.control_dt,
        "neural": {"dt": compiled.dt, "steps_per_tick": compiled.steps_per_tick},
        "recorded_units": list(config.record),
        "versions": versions(),
        "command_line": command_line(),
        "started": started,
        "timing": timing,
        "real_time_factor": timing["real_time_factor"],
    }


def run_experiment(config: ExperimentConfig, out: str | Path, force: bool = False, quiet: bool = False,
                   hooks: Sequence[Callable[[Any], TickHook]] = ()) -> tuple[Path, dict[str, Any], dict[str, Any]]:
    """Run ``config`` and write the run directory ``out``; return (path, manifest, summary).

    ``hooks`` are factories called with the body, returning per-tick callbacks (video frames).
    """
    from analysis import analyze

    check_target(out, force)
    started = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    compiled = compile_cached(config.circuit, [str(o) for o in config.overlays], config.params or None)
    body = make_body(config)
    try:
        velocity = config.velocity or default_velocity(compiled)
        tick_hooks = [make(body) for make in hooks]
        runner = Runner(compiled, body, {VELOCITY_INPUT: velocity}, record=config.record, hooks=tick_hooks)
        result = runner.run(config.duration, seed=config.seed, quiet=quiet)
        for hook in tick_hooks:
            getattr(hook, "close", lambda: None)()
    finally:
        body.close()
    summary: dict[str, Any] = {}

    def _analyze(tmp: Path) -> None:
        summary.update(analyze(tmp, quiet=True))

    manifest = build_manifest(config, compiled, body, result, started)
    path = write_run_dir(out, manifest, result.trace, force=force, analyze=_analyze)
    if isinstance(summary.get("run"), dict):
        summary["run"]["path"] = str(path)
    return path, manifest, summary
