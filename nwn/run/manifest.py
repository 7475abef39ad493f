"""The manifest of a run: everything needed to reproduce it and to read its arrays.

Besides what was run (circuit files and hashes, overlays, parameters, resolved settings with
their sources, seed, versions, the scene with its file's SHA-256, the disturbances), it records
what the analysis reads instead of keeping tables of its own: the run's topology (legs with side
and segment, amputated legs, the motor-neuron channel and joint names and how the burst analysis
reads the channels) and the body's robustness criteria and leg kinematics. The record type,
:class:`analysis.manifest.Manifest`, belongs to the run-directory format.
"""

from __future__ import annotations

import platform
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from analysis.bounded import JsonFileError
from analysis.manifest import BodyRecord, CircuitFile, CircuitRecord, Manifest
from analysis.topology import BurstRoles, Topology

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
    """SHA-256 of a regular file's content, read in chunks (a FIFO or device named by a manifest
    is an error, not a hang).

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    str
        64 hex digits.

    Raises
    ------
    analysis.bounded.JsonFileError
        ``path`` is not a regular file.
    """
    from analysis.bounded import sha256_file

    return sha256_file(path)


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
            continue
        try:
            changed = file_digest(path) != entry.sha256
        except (OSError, JsonFileError):  # not a regular file (a FIFO, a device): not the one that ran
            changed = True
        if changed:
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
        Its recordings give the legs, the motor channels and how the burst analysis reads them.
    body : Body
        Its description gives each leg's side and segment, the layout and the joint names; its
        amputation the legs that were cut.

    Returns
    -------
    Topology
    """
    recordings = compiled.recordings or {}
    legs = tuple(recordings.get("instances", []))
    signals = recordings.get("signals", {})
    channels = tuple(signals.get(MOTOR_SIGNAL, {}).get("channels") or ())
    bursts = recordings.get("bursts")
    roles = BurstRoles.from_json(bursts if bursts and bursts.get("signal") == MOTOR_SIGNAL else None, channels)
    description = body.description
    placed = {leg: description.legs[leg] for leg in legs if leg in description.legs}
    layout = description.layout
    joints = next((tuple(d.joints) for d in placed.values()), ())
    amputated = {leg: cut for leg, cut in (getattr(body, "amputation", None) or {}).items() if leg in legs}
    return Topology(legs, {leg: d.side for leg, d in placed.items()}, {leg: d.segment for leg, d in placed.items()},
                    tuple(layout.sides), tuple(layout.segments), channels, tuple(layout.plot_order), joints,
                    amputated=amputated, bursts=roles)


def _body_world(body) -> dict:
    """What the analysis needs of the body beyond its legs: its amputation, criteria and joint chains."""
    from simulate.bodies.chains import kinematic_chains
    from simulate.bodies.posture import base_posture

    description = body.description
    robustness = description.robustness
    chains = kinematic_chains(description, base_posture(description, body.posture), getattr(body, "removed", None))
    return {"amputation": dict(getattr(body, "amputation", None) or {}),
            "robustness": robustness.model_dump() if robustness is not None else {},
            "kinematics": chains}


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
            sensors=len(body.sensor_names), commands=len(body.command_names), **_body_world(body)),
        scene=settings.world.scene.to_json(),
        world=settings.world.to_json(),
        topology=run_topology(compiled, body).to_json(),
        neural={"dt": compiled.dt, "steps_per_tick": compiled.steps_per_tick},
        recorded_units=tuple(config.record),
        versions=versions(),
        command_line=tuple(command_line()),
        started=started,
        timing=result.timing.to_dict(result.duration),
        video=config.video,
    )
