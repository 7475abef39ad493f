"""The manifest of a run: everything needed to reproduce it and to read its arrays.

Besides what was run (circuit files and hashes, overlays, parameters, resolved settings with
their sources, seed, versions), it records the run's topology (legs with side and segment, the
motor-neuron channel and joint names), which the analysis reads instead of keeping tables of its
own. The record type, :class:`analysis.manifest.Manifest`, belongs to the run-directory format.
"""

from __future__ import annotations

import hashlib
import platform
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from analysis.manifest import BodyRecord, CircuitFile, CircuitRecord, Manifest
from analysis.topology import Topology

__all__ = ["build_manifest", "changed_files", "command_line", "file_digest", "run_topology", "versions"]

#: Manifest key → distribution name of every package whose version the manifest records.
_VERSIONED = {"numpy": "numpy", "scipy": "scipy", "numba": "numba", "pybullet": "pybullet", "nwn": "nwn-toolkit",
              "networkx": "networkx", "pydantic": "pydantic", "matplotlib": "matplotlib"}
#: Recorded signal whose channels are the motor-neuron channels of ``mn[t, leg, k]``.
MOTOR_SIGNAL = "mn"


def versions() -> dict[str, str | None]:
    """Python and package versions for the manifest (a fresh copy; looked up once per process).

    Returns
    -------
    dict of str to str or None
        None for a package that is not installed.

    Examples
    --------
    >>> sorted(versions())[:3]
    ['matplotlib', 'networkx', 'numba']
    """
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
    """SHA-256 of a file's content.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    str
        64 hex digits.
    """
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def changed_files(manifest: Manifest) -> list[str]:
    """Circuit and overlay files of a run that are missing now or whose content differs from the
    recorded digest (what a page built from the files again must say).

    Parameters
    ----------
    manifest : Manifest

    Returns
    -------
    list of str
        ``PATH (missing)`` or ``PATH (changed since the run)`` per such file.
    """
    out = []
    for entry in (*manifest.circuit.files, *manifest.circuit.overlays):
        path = Path(entry.path)
        if not path.is_file():
            out.append(f"{path} (missing)")
        elif file_digest(path) != entry.sha256:
            out.append(f"{path} (changed since the run)")
    return out


def command_line() -> list[str]:
    """The command that started this process, as recorded in manifests (``nwn run ...``).

    Returns
    -------
    list of str
    """
    return [Path(sys.argv[0]).name, *sys.argv[1:]]


def run_topology(compiled, body) -> Topology:
    """The legs of the run (the circuit's recorded instances), placed by the body description.

    Parameters
    ----------
    compiled : CompiledCircuit
    body : Body
        Its description gives each leg's side and segment, the layout and the joint names.

    Returns
    -------
    Topology
    """
    legs = tuple((compiled.recordings or {}).get("instances", []))
    signals = (compiled.recordings or {}).get("signals", {})
    channels = tuple(signals.get(MOTOR_SIGNAL, {}).get("channels") or ())
    description = body.description
    placed = {leg: description.legs[leg] for leg in legs if leg in description.legs}
    layout = description.layout
    joints = next((tuple(d.joints) for d in placed.values()), ())
    return Topology(legs, {leg: d.side for leg, d in placed.items()}, {leg: d.segment for leg, d in placed.items()},
                    tuple(layout.sides), tuple(layout.segments), channels, tuple(layout.plot_order), joints)


def build_manifest(config, settings, compiled, body, result, started: str) -> Manifest:
    """The manifest of a finished run: what was run, with what, on which legs, and how fast.

    Its ``files`` are recorded when the run directory is written
    (:func:`analysis.run_dir.run_dir_files`).

    Parameters
    ----------
    config : RunSpec
    settings : RunSettings
    compiled : CompiledCircuit
    body : Body
    result : RunResult
    started : str
        ISO time the run started.

    Returns
    -------
    Manifest
    """
    description_path = getattr(body, "description_path", None)
    return Manifest(
        experiment=config.experiment,
        circuit=CircuitRecord(
            path=str(config.circuit), name=compiled.name,
            files=tuple(CircuitFile(path=f, sha256=file_digest(f)) for f in compiled.files),
            overlays=tuple(CircuitFile(path=str(f), sha256=file_digest(f)) for f in compiled.overlays),
            hash=compiled.content_hash()),
        params=dict(compiled.params),
        instance_params=dict(compiled.instance_params),
        param_overrides=dict(config.params),
        settings=settings.to_json(),
        analysis={"t_start": settings.t_start},
        inputs={name: s.to_json() for name, s in result.schedules.items()},
        duration=result.duration,
        n_ticks=result.n_ticks,
        seed=config.seed,
        body=BodyRecord(
            kind=settings.body, posture=settings.posture, posture_angles=getattr(body, "posture_angles", None),
            physics_dt=getattr(body, "physics_dt", None), control_dt=body.control_dt,
            description=str(description_path) if description_path else None,
            description_sha256=file_digest(description_path) if description_path else None,
            sensors=len(body.sensor_names), commands=len(body.command_names)),
        topology=run_topology(compiled, body).to_json(),
        neural={"dt": compiled.dt, "steps_per_tick": compiled.steps_per_tick},
        recorded_units=tuple(config.record),
        versions=versions(),
        command_line=tuple(command_line()),
        started=started,
        timing=result.timing.to_dict(result.duration),
        video=config.video,
    )
