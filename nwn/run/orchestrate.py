"""One experiment end to end: compile, resolve the settings, build the body, run, write, analyse.

The CLI, the demo, sweeps, figures, the benchmarks and the tests all go through
:func:`run_experiment`, so a run directory always records the same manifest fields however it
was produced. Settings are resolved as :mod:`nwn.run.settings` describes.
"""

from __future__ import annotations

import datetime as dt
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from analysis.run_dir import MANIFEST_SCHEMA, check_target, write_run_dir
from nwn.run.manifest import build_manifest
from nwn.run.settings import (
    SOURCE_COMMAND_LINE,
    VELOCITY_INPUT,
    ExperimentConfig,
    NwnWarning,
    Setting,
    check_velocity,
    resolve_settings,
)
from nwn_dsl.cache import compile_cached
from nwn_dsl.errors import CircuitError, Location
from nwn_dsl.library import find_root

__all__ = ["ExperimentConfig", "RunSettings", "VELOCITY_INPUT", "make_body", "resolve_run", "run_experiment"]

_HERE = Location("nwn run")


class RunSettings:
    """The resolved settings of one run, with their sources (see :mod:`nwn.run.settings`)."""

    def __init__(self, compiled, config: ExperimentConfig) -> None:
        from simulate.runner import Schedule

        self.all: dict[str, Setting] = resolve_settings(compiled.run_settings, config.overrides())
        if "body" not in self.all:
            raise CircuitError("no body to run on: the circuit's run: block names none; pass --body", _HERE)
        velocity = self.all.get("velocity")
        if velocity is None:
            self.velocity = Schedule.parse(float(compiled.init[compiled.index(VELOCITY_INPUT)]))
            self.all["velocity"] = Setting(self.velocity.to_json(), f"initial value of input '{VELOCITY_INPUT}'")
        else:
            value = velocity.value
            self.velocity = Schedule.from_text(value) if isinstance(value, str) else Schedule.parse(value)
            self.all["velocity"] = Setting(self.velocity.to_json(), velocity.source)
        check_velocity(list(self.velocity.points), _value_range(compiled))
        self.body: str = str(self.all["body"].value)
        self.posture: str = str(self.all["posture"].value)
        self.duration: float = float(self.all["duration"].value)
        t_start = self.all.get("analysis.t_start")
        self.t_start: float | None = None if t_start is None else float(t_start.value)
        if self.t_start is not None and not 0 <= self.t_start < self.duration:
            where = f"analysis window start {self.t_start:g} s ({t_start.source}) is outside the run " \
                    f"(0 .. {self.duration:g} s)"
            if t_start.source == SOURCE_COMMAND_LINE:
                raise CircuitError(where, _HERE)
            warnings.warn(f"{where}: the run is analysed with the default window", NwnWarning, stacklevel=2)
            self.t_start = None
            self.all["analysis.t_start"] = Setting(None, f"default (the run is shorter than {t_start.source})")

    def to_json(self) -> dict[str, dict[str, Any]]:
        return {key: s.to_json() for key, s in self.all.items()}


def _value_range(compiled) -> tuple[float, float] | None:
    bounds = (compiled.dynamics or {}).get("range")
    return (float(bounds[0]), float(bounds[1])) if bounds else None


def _library_roots(circuit: Path) -> list[Path]:
    """Where a circuit's own bodies may be: its circuits root and the folder above it.

    A library copied with ``nwn circuits --copy DIR`` keeps ``DIR/neurowalknet/`` beside
    ``DIR/bodies/``, so the copy runs on its own (editable) body descriptions.
    """
    root = find_root(circuit)
    return [root, root.parent]


def make_body(settings: RunSettings, config: ExperimentConfig):
    """The body the settings name, at their posture."""
    from simulate.bodies.registry import make_body as build

    try:
        return build(settings.body, settings.posture, physics_dt=config.physics_dt, gui=config.gui, seed=config.seed,
                     roots=_library_roots(Path(config.circuit)))
    except ValueError as exc:
        raise CircuitError(f"{exc} (body from {settings.all['body'].source}, posture from "
                           f"{settings.all['posture'].source})", _HERE) from None


def _stopped(exc, config: ExperimentConfig, settings: RunSettings, compiled, out, started: str) -> CircuitError:
    """Write the incomplete run directory of a run whose state became non-finite; the error to raise."""
    from analysis.run_dir import write_incomplete_run_dir

    overrides = ", ".join(f"{k}={v:g}" for k, v in config.params.items()) or "none"
    reason = f"{exc}; parameters set for this run (--set): {overrides}"
    manifest = {"schema": MANIFEST_SCHEMA, "experiment": config.experiment, "circuit": str(config.circuit),
                "circuit_hash": compiled.content_hash(), "overlays": [str(o) for o in config.overlays],
                "param_overrides": dict(config.params), "settings": settings.to_json(), "seed": config.seed,
                "started": started, "failure": {"unit": exc.unit, "t": exc.t, "declared_at": exc.declared_at}}
    path = write_incomplete_run_dir(out, manifest, reason, force=True)
    return CircuitError(f"{reason} (run directory {path} is marked incomplete)", _HERE)


def resolve_run(config: ExperimentConfig):
    """Compile the circuit and resolve its settings: ``(compiled, settings)``, before any simulation."""
    compiled = compile_cached(config.circuit, [str(o) for o in config.overlays], config.params or None)
    return compiled, RunSettings(compiled, config)


def run_experiment(config: ExperimentConfig, out: str | Path, force: bool = False, quiet: bool = False,
                   hooks: Sequence[Callable[[Any], Any]] = (),
                   plots: bool = False) -> tuple[Path, dict[str, Any], dict[str, Any]]:
    """Run ``config`` and write the run directory ``out``; return (path, manifest, summary).

    ``hooks`` are factories called with the body, returning per-tick callbacks (video frames).
    ``plots`` also draws the footfall and burst plots into the run directory (``nwn analyze``
    draws them later as well); without it only the manifest, trace and summary are written.
    """
    from analysis.summary import analyze_run
    from simulate.runner import NonFiniteState, Runner

    check_target(out, force)
    started = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    compiled, settings = resolve_run(config)
    body = make_body(settings, config)
    try:
        tick_hooks = [make(body) for make in hooks]
        runner = Runner(compiled, body, {VELOCITY_INPUT: settings.velocity}, record=config.record, hooks=tick_hooks)
        result = runner.run(settings.duration, seed=config.seed, quiet=quiet)
        for hook in tick_hooks:
            getattr(hook, "close", lambda: None)()
    except NonFiniteState as exc:
        raise _stopped(exc, config, settings, compiled, out, started) from None
    finally:
        body.close()
    summary: dict[str, Any] = {}

    def _analyze(run, folder: Path) -> dict[str, Any]:
        summary.update(analyze_run(run, folder, t_start=settings.t_start, plots=plots))
        return summary

    manifest = build_manifest(config, settings, compiled, body, result, started)
    path = write_run_dir(out, manifest, result.trace, force=force, analyze=_analyze)
    return path, manifest, summary
