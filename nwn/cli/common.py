"""Helpers shared by the command modules: ``--set`` parsing and the run configuration."""

from __future__ import annotations

import argparse
from pathlib import Path

from nwn.experiment import ExperimentConfig
from nwn_dsl.errors import CircuitError, Location
from simulate.runner import Schedule


def parse_assignments(items: list[str]) -> dict[str, float]:
    """``["a=1", "b=2.5"]`` → ``{"a": 1.0, "b": 2.5}`` (raises CircuitError on bad input)."""
    result: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise CircuitError(f"--set expects NAME=VALUE, got '{item}'")
        try:
            result[name.strip()] = float(value)
        except ValueError:
            raise CircuitError(f"--set {name}: '{value}' is not a number") from None
    return result



#: Experiments whose overlays say "freeze the joints": they default to the frozen body.
FROZEN_EXPERIMENT_PREFIXES = ("knebel", "borgmann")
_HERE = Location("nwn run")


def default_circuit() -> Path:
    """The reference circuit, next to the installed package (the repository checkout)."""
    return Path(__file__).resolve().parents[2] / "circuits" / "neurowalknet" / "hexapod.yaml"


def experiment_overlay(circuit: Path, name: str) -> Path:
    """``<circuit dir>/experiments/NAME.yaml``, or an error listing the available names."""
    folder = circuit.parent / "experiments"
    path = folder / f"{name}.yaml"
    if path.is_file():
        return path
    available = sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []
    raise CircuitError(f"unknown experiment '{name}'; available: {', '.join(available) or 'none'} (in {folder})",
                       _HERE)


def config_from_args(ns: argparse.Namespace) -> ExperimentConfig:
    try:
        params = parse_assignments(ns.set_params)
    except CircuitError as exc:
        raise CircuitError("; ".join(p.message for p in exc.problems), _HERE) from None
    circuit = Path(ns.circuit) if ns.circuit else default_circuit()
    if not circuit.is_file():
        raise CircuitError(f"circuit file {circuit} does not exist", _HERE)
    overlays: list[Path] = []
    if ns.experiment:
        overlays.append(experiment_overlay(circuit, ns.experiment))
    overlays += [Path(o) for o in ns.overlay]
    body = ns.body
    if body is None:
        frozen = ns.experiment and ns.experiment.startswith(FROZEN_EXPERIMENT_PREFIXES)
        body = "frozen" if frozen else "hector"
    posture = ns.posture or ("default" if body == "frozen" else "start")
    if ns.duration <= 0:
        raise CircuitError(f"--duration must be positive, got {ns.duration}", _HERE)
    if ns.physics_dt is not None and ns.physics_dt <= 0:
        raise CircuitError(f"--physics-dt must be positive, got {ns.physics_dt}", _HERE)
    return ExperimentConfig(
        circuit=circuit, overlays=overlays, params=params,
        velocity=Schedule.from_text(ns.velocity) if ns.velocity is not None else None,
        duration=ns.duration, seed=ns.seed, body=body, posture=posture, physics_dt=ns.physics_dt,
        record=list(ns.record), experiment=ns.experiment, gui=ns.gui)


