"""From a sweep point to the run configuration, and the hash that says a run is still valid.

The point hash covers everything that determines a run: the content (SHA-256) of every circuit
and overlay file, the parameter overrides, the velocity schedule, duration, seed, body,
posture, physics step and recorded units. Paths are not part of it, so a sweep folder can be
moved; editing any file the circuit reads invalidates the runs that read it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, replace
from pathlib import Path

import yaml

from simulate.runner import Schedule

from .experiment import ExperimentConfig
from .rundir import file_digest
from .sweep_axes import Axes, Point

__all__ = ["PreparedPoint", "compile_key", "point_hash", "prepare_points"]

SCHEMA = "nwn.sweep.point/1"
OVERLAY_DIR = "overlays"


@dataclass(frozen=True)
class PreparedPoint:
    """A point with its run configuration, generated overlay (path → text) and hash."""

    point: Point
    config: ExperimentConfig
    generated: dict[str, str]
    hash: str


def instance_overlay(axes: Axes, point: Point, compiled) -> dict | None:
    """The overlay that sets the point's instance parameters (None if all swept params are global)."""
    columns: dict[str, list[float]] = {}
    table = compiled.graph.graph.get("instance_params", {})
    for p, value in zip(axes.params, point.values):
        if not p.legs:
            continue
        column = columns.setdefault(p.name, [float(table[leg][p.name]) for leg in table])
        for leg in p.legs:
            column[list(table).index(leg)] = float(value)
    if not columns:
        return None
    return {"nwn": 1, "overlay": point.name, "description": "written by nwn sweep for one point of the sweep",
            "instances": {"params": columns}}


def _digest_text(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def point_hash(config: ExperimentConfig, circuit_digests: list[str], generated: dict[str, str]) -> str:
    """SHA-256 of the run-determining configuration (see the module docstring)."""
    overlays = [_digest_text(generated[str(o)]) if str(o) in generated else file_digest(o) for o in config.overlays]
    data = {
        "schema": SCHEMA, "circuit": circuit_digests, "overlays": overlays,
        "params": sorted(config.params.items()),
        "velocity": config.velocity.to_json() if config.velocity is not None else None,
        "duration": config.duration, "seed": config.seed, "body": config.body, "posture": config.posture,
        "physics_dt": config.physics_dt, "record": list(config.record), "experiment": config.experiment,
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def compile_key(config: ExperimentConfig) -> tuple:
    """What the compiled circuit of a run depends on: points with equal keys share one compilation."""
    return (str(config.circuit), tuple(str(o) for o in config.overlays), tuple(sorted(config.params.items())))


def prepare_points(base: ExperimentConfig, axes: Axes, pts: list[Point], compiled, out: Path) -> list[PreparedPoint]:
    """The run configuration and hash of every point (nothing is written: see ``generated``)."""
    digests = [file_digest(f) for f in compiled.files]
    prepared = []
    for point in pts:
        params = dict(base.params)
        params.update({p.name: float(v) for p, v in zip(axes.params, point.values) if not p.legs})
        overlays = list(base.overlays) + ([point.overlay] if point.overlay is not None else [])
        generated: dict[str, str] = {}
        overlay = instance_overlay(axes, point, compiled)
        if overlay is not None:
            path = out / OVERLAY_DIR / f"{point.name}.yaml"
            generated[str(path)] = yaml.safe_dump(overlay, sort_keys=False)
            overlays.append(path)
        config = replace(base, params=params, overlays=overlays,
                         velocity=Schedule.parse(point.velocity) if point.velocity is not None else base.velocity,
                         seed=point.seed if point.seed is not None else base.seed)
        prepared.append(PreparedPoint(point, config, generated, point_hash(config, digests, generated)))
    return prepared
