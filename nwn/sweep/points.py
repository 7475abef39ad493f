"""From a sweep point to the run configuration, and the hash that says a run is still valid.

The point hash covers everything that determines a run: the content (SHA-256) of every circuit
and overlay file, the parameter overrides, the resolved run settings (body, posture, velocity
schedule, duration: from the command line or the ``run:`` blocks), seed, physics step and
recorded units. Paths are not part of it, so a sweep folder can be moved; editing any file the
circuit reads invalidates the runs that read it. The analysis window is not part of it: a kept
run is re-summarised when the window changes.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import yaml

from nwn.run.manifest import file_digest
from nwn.run.settings import RunSpec
from nwn.sweep.axes import Axes, Point
from simulate.runner import Schedule

__all__ = ["PreparedPoint", "compile_key", "point_hash", "prepare_points"]

SCHEMA = "nwn.sweep.point/1"
OVERLAY_DIR = "overlays"


@dataclass(frozen=True)
class PreparedPoint:
    """A point with its run configuration, resolved settings, generated overlay and hash.

    Attributes
    ----------
    point : Point
    config : RunSpec
    settings : RunSettings
    generated : dict of str to str
        Path → text of the instance-parameter overlay written for it (none for global parameters).
    hash : str
        :func:`point_hash`.
    """

    point: Point
    config: RunSpec
    settings: Any
    generated: dict[str, str]
    hash: str


def instance_overlay(axes: Axes, point: Point, compiled) -> dict | None:
    """The overlay that sets the point's instance parameters (None if all swept params are global)."""
    columns: dict[str, list[float]] = {}
    table = compiled.instance_params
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


def point_hash(config: RunSpec, settings, circuit_digests: list[str], generated: dict[str, str]) -> str:
    """SHA-256 of the run-determining configuration of a point (see the module docstring).

    Parameters
    ----------
    config : RunSpec
    settings : RunSettings
    circuit_digests : list of str
        SHA-256 of every circuit and overlay file.
    generated : dict of str to str
        Generated overlays' text.

    Returns
    -------
    str
    """
    overlays = [_digest_text(generated[str(o)]) if str(o) in generated else file_digest(o) for o in config.overlays]
    data = {
        "schema": SCHEMA, "circuit": circuit_digests, "overlays": overlays,
        "params": sorted(config.params.items()), "velocity": settings.velocity.to_json(),
        "duration": settings.duration, "seed": config.seed, "body": settings.body, "posture": settings.posture,
        "physics_dt": config.physics_dt, "record": list(config.record), "experiment": config.experiment,
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def compile_key(config: RunSpec) -> tuple:
    """What the compiled circuit of a run depends on: points with equal keys share one compilation.

    Parameters
    ----------
    config : RunSpec

    Returns
    -------
    tuple
    """
    return (str(config.circuit), tuple(str(o) for o in config.overlays), tuple(sorted(config.params.items())))


def prepare_points(base: RunSpec, axes: Axes, pts: list[Point], compiled, out: Path,
                   resolve: Callable[[RunSpec, tuple], Any]) -> list[PreparedPoint]:
    """The run configuration, settings and hash of every point; nothing is written (see ``generated``).

    Parameters
    ----------
    base : RunSpec
    axes : Axes
    pts : list of Point
    compiled : CompiledCircuit
        The base circuit.
    out : pathlib.Path
        The sweep folder (generated overlays go to ``out/overlays/``).
    resolve : callable
        ``resolve(config, overlays)`` gives a point's run settings: they depend on the ``run:``
        blocks of its overlays (the generated instance overlays have none, so they are left out).

    Returns
    -------
    list of PreparedPoint
    """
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
        settings = resolve(config, tuple(o for o in overlays if str(o) not in generated))
        prepared.append(PreparedPoint(point, config, settings, generated,
                                      point_hash(config, settings, digests, generated)))
    return prepared
