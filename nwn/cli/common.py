"""Arguments shared by the command modules, and the run configuration built from them.

Nothing here imports the engine, the bodies or matplotlib: the CLI modules import this at start-up.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from nwn.run.settings import ExperimentConfig, default_circuit, parse_assignments
from nwn_dsl.errors import CircuitError, Location

__all__ = ["add_circuit_argument", "add_setting_arguments", "config_from_args", "default_circuit",
           "experiment_overlay", "parse_assignments"]

_HERE = Location("nwn run")
def add_circuit_argument(p: argparse.ArgumentParser) -> None:
    """The optional circuit file positional, defaulting to the packaged neuroWalknet."""
    p.add_argument("circuit", nargs="?", default=None,
                   help="circuit file (the one with 'circuit: NAME'; default: the packaged neuroWalknet hexapod)")


def circuit_path(text: str | None) -> Path:
    """The circuit file named on the command line, or the default; a clear error if missing."""
    circuit = Path(text) if text else default_circuit()
    if not circuit.is_file():
        raise CircuitError("file not found (a circuit file does not exist here)", Location(str(circuit)))
    return circuit


def experiment_overlay(circuit: Path, name: str) -> Path:
    """``<circuit dir>/experiments/NAME.yaml``, or an error listing the available names."""
    folder = circuit.parent / "experiments"
    path = folder / f"{name}.yaml"
    if path.is_file():
        return path
    available = sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []
    raise CircuitError(f"unknown experiment '{name}'; available: {', '.join(available) or 'none'} (in {folder})",
                       _HERE)


def add_setting_arguments(p: argparse.ArgumentParser) -> None:
    """Circuit, overlays, parameters and the run settings that override the circuit's ``run:`` blocks."""
    add_circuit_argument(p)
    p.add_argument("-o", "--overlay", action="append", default=[], metavar="OVERLAY",
                   help="overlay file applied after the experiment's (repeatable)")
    p.add_argument("--experiment", metavar="NAME", help="apply <circuit dir>/experiments/NAME.yaml")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="set_params",
                   help="override a global parameter (repeatable)")
    p.add_argument("--velocity", metavar="MV", help="velocity input: a value, or T:V,T:V,... steps "
                   "(e.g. 0:0,2:30,20:0); default: the run: blocks, else the circuit's initial value")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="simulated seconds (default: the run: blocks, else 30)")
    p.add_argument("--body", default=None, metavar="NAME",
                   help="body: a description of circuits/bodies (hector) or frozen (joints held); "
                   "default: the run: blocks")
    p.add_argument("--posture", default=None, metavar="NAME",
                   help="start posture of the body description (default, start), or random (drawn from --seed); "
                   "default: the run: blocks")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="analysis window start in s (default: the run: blocks, else skip min(25%%, 10 s))")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the run (draws --posture random), recorded in the manifest (default 0)")


def config_from_args(ns: argparse.Namespace) -> ExperimentConfig:
    """The run configuration the arguments ask for; settings not given stay ``None`` (run blocks decide)."""
    from simulate.runner import Schedule

    try:
        params = parse_assignments(ns.set_params)
    except CircuitError as exc:
        raise CircuitError("; ".join(p.message for p in exc.problems), _HERE) from None
    circuit = circuit_path(ns.circuit)
    overlays: list[Path] = []
    if ns.experiment:
        overlays.append(experiment_overlay(circuit, ns.experiment))
    overlays += [Path(o) for o in ns.overlay]
    for overlay in overlays:
        if not overlay.is_file():
            raise CircuitError("file not found (an overlay file does not exist here)", Location(str(overlay)))
    duration = getattr(ns, "duration", None)
    if duration is not None and not 0 < duration < float("inf"):
        raise CircuitError(f"--duration must be a positive number of seconds, got {duration}", _HERE)
    physics_dt = getattr(ns, "physics_dt", None)
    if physics_dt is not None and not 0 < physics_dt < float("inf"):
        raise CircuitError(f"--physics-dt must be positive, got {physics_dt}", _HERE)
    t_start = getattr(ns, "t_start", None)
    if t_start is not None and not 0 <= t_start < float("inf"):
        raise CircuitError(f"--t-start must be a time >= 0 in s, got {t_start}", _HERE)
    if getattr(ns, "gui", False) and not os.environ.get("DISPLAY"):
        raise CircuitError("--gui needs a display (DISPLAY is not set); without it use --video FILE.mp4", _HERE)
    velocity = getattr(ns, "velocity", None)
    return ExperimentConfig(
        circuit=circuit, overlays=overlays, params=params,
        velocity=Schedule.from_text(velocity) if velocity is not None else None,
        duration=duration, seed=ns.seed, body=getattr(ns, "body", None), posture=getattr(ns, "posture", None),
        physics_dt=physics_dt, record=list(getattr(ns, "record", [])), experiment=ns.experiment,
        gui=getattr(ns, "gui", False), t_start=t_start)
