"""One experiment end to end: compile, resolve the settings, build the body, run, write, analyse.

The CLI, the demo, sweeps, figures, the benchmarks and the tests all go through
:func:`run_experiment`, so a run directory always records the same manifest fields however it
was produced. Settings are resolved as :mod:`nwn.run.settings` describes.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from analysis.manifest import FailureRecord, StoppedManifest
from analysis.run_dir import check_target, write_run_dir
from nwn.errors import UsageError
from nwn.run.manifest import build_manifest
from nwn.run.record import Run
from nwn.run.settings import RunSettings, RunSpec
from nwn_dsl.cache import compile_cached
from nwn_dsl.errors import CircuitError, Location
from nwn_dsl.library import find_root

__all__ = ["make_body", "resolve_run", "run_experiment"]

_HERE = Location("nwn run")


def _library_roots(circuit: Path) -> list[Path]:
    """Where a circuit's own bodies may be: its circuits root and the folder above it.

    A library copied with ``nwn circuits --copy DIR`` keeps ``DIR/neurowalknet/`` beside
    ``DIR/bodies/``, so the copy runs on its own (editable) body descriptions.
    """
    root = find_root(circuit)
    return [root, root.parent]


def make_body(settings: RunSettings, config: RunSpec):
    """The body the settings name, at their posture.

    Parameters
    ----------
    settings : RunSettings
    config : RunSpec
        Its physics step, seed and GUI flag.

    Returns
    -------
    Body

    Raises
    ------
    UsageError
        An unknown body or posture (with the choices).
    """
    from simulate.bodies.registry import make_body as build

    try:
        return build(settings.body, settings.posture, physics_dt=config.physics_dt, gui=config.gui, seed=config.seed,
                     roots=_library_roots(Path(config.circuit)))
    except ValueError as exc:
        raise UsageError(f"{exc} (body from {settings.all['body'].source}, posture from "
                           f"{settings.all['posture'].source})", _HERE) from None


def _stopped(exc, config: RunSpec, settings: RunSettings, compiled, out, started: str) -> CircuitError:
    """Write the incomplete run directory of a run whose state became non-finite; the error to raise."""
    from analysis.run_dir import write_incomplete_run_dir

    overrides = ", ".join(f"{k}={v:g}" for k, v in config.params.items()) or "none"
    reason = f"{exc}; parameters set for this run (--set): {overrides}"
    manifest = StoppedManifest(
        stop_reason=reason, experiment=config.experiment, circuit=str(config.circuit),
        circuit_hash=compiled.content_hash(), overlays=tuple(str(o) for o in config.overlays),
        param_overrides=dict(config.params), settings=settings.to_json(), seed=config.seed, started=started,
        failure=FailureRecord(unit=exc.unit, t=exc.t,
                              declared_at=None if exc.declared_at is None else str(exc.declared_at)))
    path = write_incomplete_run_dir(out, manifest, force=True)
    return UsageError(f"{reason} (run directory {path} is marked incomplete)", _HERE)


def resolve_run(config: RunSpec):
    """Compile the circuit and resolve its settings, before any simulation.

    Parameters
    ----------
    config : RunSpec

    Returns
    -------
    (CompiledCircuit, RunSettings)

    Raises
    ------
    CircuitError
        The circuit or an overlay is invalid.
    UsageError
        Settings that cannot be run.
    """
    compiled = compile_cached(config.circuit, [str(o) for o in config.overlays], config.params or None)
    return compiled, RunSettings(compiled, config)


def run_experiment(config: RunSpec, out: str | Path, force: bool = False, quiet: bool = False,
                   hooks: Sequence[Callable[[Any], Any]] = (), plots: bool = False) -> Run:
    """Run ``config`` and write the run directory ``out``; return its :class:`~nwn.run.record.Run`.

    Parameters
    ----------
    config
        What to run (:func:`nwn.run.settings.make_spec` builds one from plain values).
    out
        The run directory to write (it must not exist unless ``force``).
    force
        Replace an existing run directory at ``out``.
    quiet
        No progress bar.
    hooks
        Factories called with the body, returning per-tick callbacks (video frames).
    plots
        Also draw the footfall and burst plots into the run directory (``nwn analyze`` draws
        them later as well); without it only the manifest, trace and summary are written.

    Returns
    -------
    Run
        The record of the run directory written, its summary already in memory.

    Raises
    ------
    CircuitError
        The circuit or an overlay is invalid.
    UsageError
        A setting cannot be run, or the network's state became non-finite (the run directory
        is then written and marked incomplete, with the reason).
    """
    from analysis.summary import analyze_run
    from simulate.runner import NonFiniteState, Runner

    check_target(out, force)
    started = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    compiled, settings = resolve_run(config)
    body = make_body(settings, config)
    try:
        tick_hooks = [make(body) for make in hooks]
        runner = Runner(compiled, body, settings.inputs, record=config.record, hooks=tick_hooks)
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
    return Run(write_run_dir(out, manifest, result.trace, force=force, analyze=_analyze), summary)
