"""The manifest of a run: everything needed to reproduce it and to read its arrays.

Besides what was run (circuit files and hashes, overlays, parameters, resolved settings with
their sources, seed, versions), it records the run's topology (legs with side and segment, the
motor-neuron channel names), which the analysis reads instead of keeping tables of its own.
"""

from __future__ import annotations

import hashlib
import platform
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

from analysis.run_dir import MANIFEST_SCHEMA
from analysis.topology import Topology

__all__ = ["build_manifest", "command_line", "file_digest", "run_topology", "versions"]

#: Manifest key → distribution name of every package whose version the manifest records.
_VERSIONED = {"numpy": "numpy", "scipy": "scipy", "numba": "numba", "pybullet": "pybullet", "nwn": "nwn-toolkit",
              "networkx": "networkx", "pydantic": "pydantic", "matplotlib": "matplotlib"}
#: Recorded signal whose channels are the motor-neuron channels of ``mn[t, leg, k]``.
MOTOR_SIGNAL = "mn"


def versions() -> dict[str, str | None]:
    """Python and package versions for the manifest (a fresh copy; looked up once per process)."""
    return dict(_versions())


@lru_cache(maxsize=1)
def _versions() -> dict[str, str | None]:
    """Reading the installed distributions' metadata costs ~20 ms: a sweep worker does it once."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name, distribution in _VERSIONED.items():
        try:
            out[name] = metadata.version(distribution)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def file_digest(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def command_line() -> list[str]:
    return [Path(sys.argv[0]).name, *sys.argv[1:]]


def run_topology(compiled, body) -> Topology:
    """The legs of the run (the circuit's recorded instances) placed by the body description."""
    legs = tuple((compiled.recordings or {}).get("instances", []))
    signals = (compiled.recordings or {}).get("signals", {})
    channels = tuple(signals.get(MOTOR_SIGNAL, {}).get("channels") or ())
    description = body.description
    placed = {leg: description.legs[leg] for leg in legs if leg in description.legs}
    layout = description.layout
    return Topology(legs, {leg: d.side for leg, d in placed.items()}, {leg: d.segment for leg, d in placed.items()},
                    tuple(layout.sides), tuple(layout.segments), channels, tuple(layout.plot_order))


def build_manifest(config, settings, compiled, body, result, started: str) -> dict[str, Any]:
    """The manifest: what was run, with what, on which legs, and how fast."""
    timing = result.timing.to_dict(result.duration)
    description_path = getattr(body, "description_path", None)
    topology = run_topology(compiled, body)
    circuit_hash = compiled.content_hash()
    return {
        "schema": MANIFEST_SCHEMA,
        "completed": True,
        "experiment": config.experiment,
        "circuit": {
            "path": str(config.circuit),
            "name": compiled.name,
            "files": [{"path": f, "sha256": file_digest(f)} for f in compiled.files],
            "overlays": [{"path": str(f), "sha256": file_digest(f)} for f in compiled.overlays],
            "hash": circuit_hash,
        },
        "circuit_hash": circuit_hash,
        "params": dict(compiled.params),
        "instance_params": dict(compiled.instance_params),
        "param_overrides": dict(config.params),
        "settings": settings.to_json(),
        "analysis": {"t_start": settings.t_start},
        "inputs": {name: s.to_json() for name, s in result.schedules.items()},
        "velocity_schedule": settings.velocity.to_json(),
        "duration": result.duration,
        "n_ticks": result.n_ticks,
        "seed": config.seed,
        "body": {
            "kind": settings.body,
            "posture": settings.posture,
            "posture_angles": getattr(body, "posture_angles", None),
            "physics_dt": getattr(body, "physics_dt", None),
            "control_dt": body.control_dt,
            "description": str(description_path) if description_path else None,
            "description_sha256": file_digest(description_path) if description_path else None,
            "sensors": len(body.sensor_names),
            "commands": len(body.command_names),
        },
        "topology": topology.to_json(),
        "mn_channels": list(topology.mn_channels),
        "control_dt": body.control_dt,
        "neural": {"dt": compiled.dt, "steps_per_tick": compiled.steps_per_tick},
        "recorded_units": list(config.record),
        "versions": versions(),
        "command_line": command_line(),
        "started": started,
        "timing": timing,
        "real_time_factor": timing["real_time_factor"],
    }
