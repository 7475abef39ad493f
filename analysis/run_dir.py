"""The run-directory format: writing it atomically, and loading it back.

Analysis never talks to the simulator: everything it knows about a run comes
from ``manifest.json`` and ``trace.npz`` in the run directory.  This module is
the single place that knows the file layout: it writes run directories (into a
hidden temporary folder renamed into place only when complete, with fixed zip
timestamps so identical runs give identical bytes), and it loads and validates
them, so metric code can assume consistent ``[T, ...]`` arrays.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
import uuid
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .jsonable import jsonable
from .topology import Topology, TopologyError

MANIFEST_NAME = "manifest.json"
TRACE_NAME = "trace.npz"
SUMMARY_NAME = "summary.json"
#: Written (with the reason) into a run directory whose run did not finish.
INCOMPLETE_NAME = "INCOMPLETE"

#: Schema of the manifests this version writes; version 1 (no topology) is still read.
MANIFEST_SCHEMA = "nwn.run.manifest/2"
#: Zip timestamp of every trace member (the zip epoch): bytes must not depend on the wall clock.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)
#: Deflate level of the trace members (see :func:`encode_npz`).
_ZIP_LEVEL = 1

#: Control interval assumed when neither ``t`` nor ``manifest['control_dt']`` exist.
DEFAULT_CONTROL_DT = 0.01

#: Arrays whose first axis is time and second axis (if any) is the leg.
_PER_LEG_ARRAYS = ("swing", "joint_pos", "motor_pos", "cmd_vel", "contact", "mn")
_TIME_ARRAYS = _PER_LEG_ARRAYS + ("body_pos", "body_rpy", "ground_height", "units")


class RunDirectoryError(Exception):
    """A run directory is missing, incomplete or unreadable."""


@dataclass(frozen=True)
class Run:
    """One run: its manifest and its control-rate trace arrays."""

    path: Path
    manifest: dict[str, Any]
    arrays: dict[str, np.ndarray]
    t: np.ndarray
    legs: tuple[str, ...]
    topology: Topology
    unit_names: tuple[str, ...] = field(default_factory=tuple)

    @property
    def mn_channels(self) -> tuple[str, ...]:
        """Names of the motor-neuron channels (axis 2 of ``mn``), from the manifest."""
        return self.topology.mn_channels

    @property
    def dt(self) -> float:
        """Control interval in s: median sample spacing (robust to jitter),
        rounded to 12 significant digits to drop float noise of ``k * dt`` axes."""
        if self.t.size >= 2:
            return float(f"{np.median(np.diff(self.t)):.12g}")
        return float(self.manifest.get("control_dt", DEFAULT_CONTROL_DT))

    @property
    def n_samples(self) -> int:
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """Covered time span including the last sample's interval."""
        if self.t.size == 0:
            return 0.0
        return float(self.t[-1] - self.t[0] + self.dt)

    def get(self, name: str) -> np.ndarray | None:
        """Array ``name`` or None when the runner did not record it."""
        return self.arrays.get(name)

    def leg_index(self, leg: str) -> int:
        try:
            return self.legs.index(leg)
        except ValueError:
            raise KeyError(f"leg {leg!r} not in run legs {self.legs}") from None

    def channel_index(self, channel: str) -> int:
        try:
            return self.mn_channels.index(channel)
        except ValueError:
            raise KeyError(f"motor-neuron channel {channel!r} not in {self.mn_channels}") from None

    @property
    def has_body_motion(self) -> bool:
        """True when the body actually moved or touched ground (not a frozen run)."""
        pos = self.get("body_pos")
        contact = self.get("contact")
        moved = pos is not None and pos.size > 0 and bool(np.ptp(pos, axis=0).max() > 1e-9)
        touched = contact is not None and bool(np.any(contact))
        return moved or touched

    def to_dataframe(self) -> Any:
        """Wide pandas table, one row per sample, one column per scalar signal.

        Column names are ``<array>_<leg>[_<joint|channel>]`` (e.g.
        ``swing_FL``, ``mn_HR_depressor``) and ``body_x`` … ``body_yaw``.
        Requires pandas, which is an optional dependency of analysis.
        """
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on environment
            raise ImportError("Run.to_dataframe() needs pandas (pip install pandas)") from exc
        columns: dict[str, np.ndarray] = {}
        joints = ("alpha", "beta", "gamma")
        for name in _PER_LEG_ARRAYS:
            arr = self.get(name)
            if arr is None:
                continue
            sub = self.mn_channels if name == "mn" else joints
            for li, leg in enumerate(self.legs):
                if arr.ndim == 2:
                    columns[f"{name}_{leg}"] = arr[:, li]
                else:
                    for k in range(arr.shape[2]):
                        label = sub[k] if k < len(sub) else str(k)
                        columns[f"{name}_{leg}_{label}"] = arr[:, li, k]
        for name, labels in (("body_pos", ("x", "y", "z")), ("body_rpy", ("roll", "pitch", "yaw"))):
            arr = self.get(name)
            if arr is not None:
                for k, label in enumerate(labels[: arr.shape[1]]):
                    columns[f"body_{label}"] = arr[:, k]
        units = self.get("units")
        if units is not None:
            for k, unit in enumerate(self.unit_names):
                columns[f"unit_{unit}"] = units[:, k]
        return pd.DataFrame(columns, index=pd.Index(self.t, name="t"))


def _read_manifest(path: Path) -> dict[str, Any]:
    file = path / MANIFEST_NAME
    if not file.exists():
        return {}
    try:
        manifest = json.loads(file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RunDirectoryError(f"{file}: unreadable manifest ({exc})") from exc
    if not isinstance(manifest, dict):
        raise RunDirectoryError(f"{file}: manifest is not a JSON object")
    return manifest


def _read_trace(path: Path) -> dict[str, np.ndarray]:
    file = path / TRACE_NAME
    if not file.is_file():
        raise RunDirectoryError(f"{path}: no {TRACE_NAME} (not a run directory?)")
    try:
        with np.load(file, allow_pickle=False) as npz:
            return {name: np.asarray(npz[name]) for name in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise RunDirectoryError(f"{file}: corrupt trace ({exc})") from exc


def _strings(arr: np.ndarray | None) -> tuple[str, ...] | None:
    if arr is None:
        return None
    return tuple(x.decode() if isinstance(x, bytes) else str(x) for x in arr.ravel().tolist())


def _validate(arrays: dict[str, np.ndarray], n_t: int, n_legs: int, file: Path) -> None:
    for name in _TIME_ARRAYS:
        arr = arrays.get(name)
        if arr is None:
            continue
        if arr.ndim == 0 or arr.shape[0] != n_t:
            raise RunDirectoryError(
                f"{file}: {name} has shape {arr.shape}, expected {n_t} samples on axis 0"
            )
        if name in _PER_LEG_ARRAYS and (arr.ndim < 2 or arr.shape[1] != n_legs):
            raise RunDirectoryError(
                f"{file}: {name} has shape {arr.shape}, expected {n_legs} legs on axis 1"
            )


def load_run(path: str | Path) -> Run:
    """Load and validate a run directory; raise RunDirectoryError if unusable."""
    root = Path(path)
    if not root.is_dir():
        raise RunDirectoryError(f"{root}: run directory does not exist")
    manifest = _read_manifest(root)
    if manifest.get("completed") is False:
        raise RunDirectoryError(f"{root}: the run did not finish ({manifest.get('stop_reason', 'no reason given')})")
    return make_run(root, manifest, _read_trace(root))


def make_run(path: str | Path, manifest: dict[str, Any], trace: dict[str, np.ndarray]) -> Run:
    """Validate a run given its manifest and trace arrays (as :func:`load_run` reads them).

    A run still in memory (being written) is analysed through this without reading its files
    back: the arrays are the ones written, and the manifest should be the parsed JSON text
    that was written (:func:`encode_json`), so the result is the same as :func:`load_run`'s.
    ``trace`` is not modified.
    """
    root = Path(path)
    arrays = {name: np.asarray(value) for name, value in trace.items()}
    trace_file = root / TRACE_NAME

    try:
        topology = Topology.from_json(manifest.get("topology"))
    except TopologyError as exc:
        raise RunDirectoryError(f"{root / MANIFEST_NAME}: {exc}") from None
    legs = _strings(arrays.pop("legs", None)) or topology.legs
    if tuple(legs) != topology.legs:
        raise RunDirectoryError(f"{trace_file}: legs {legs} differ from the manifest's topology {topology.legs}")
    unit_names = _strings(arrays.pop("unit_names", None)) or ()
    channels = topology.mn_channels
    for name in ("swing", "contact"):
        if name in arrays:
            arrays[name] = arrays[name].astype(bool)

    if "t" in arrays:
        t = np.asarray(arrays.pop("t"), dtype=float).ravel()
    else:
        lengths = {a.shape[0] for n, a in arrays.items() if n in _TIME_ARRAYS and a.ndim}
        if len(lengths) != 1:
            raise RunDirectoryError(f"{trace_file}: no time axis 't' and no consistent length")
        dt = float(manifest.get("control_dt", DEFAULT_CONTROL_DT))
        t = np.arange(lengths.pop()) * dt
    if t.size == 0:
        raise RunDirectoryError(f"{trace_file}: trace is empty")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise RunDirectoryError(f"{trace_file}: time axis 't' is not strictly increasing")
    _validate(arrays, t.size, len(legs), trace_file)
    mn = arrays.get("mn")
    if mn is not None and (mn.ndim != 3 or mn.shape[2] != len(channels)):
        raise RunDirectoryError(
            f"{trace_file}: mn has shape {mn.shape}, expected {len(channels)} channels {channels}"
        )
    if (
        "units" in arrays
        and arrays["units"].ndim == 2
        and len(unit_names) != arrays["units"].shape[1]
    ):
        raise RunDirectoryError(f"{trace_file}: unit_names does not match units columns")
    return Run(
        path=root,
        manifest=manifest,
        arrays=arrays,
        t=t,
        legs=legs,
        topology=topology,
        unit_names=unit_names,
    )


# ----------------------------------------------------------------------------- writing


def check_target(out: str | Path, force: bool) -> Path:
    """Fail early (before simulating) when ``out`` exists and ``force`` is off, or cannot be written.

    A missing parent folder is created when the run directory is written; the nearest existing
    ancestor must accept a file now (a read-only file system or folder is refused here).
    """
    target = Path(out)
    if target.exists() and not force:
        raise RunDirectoryError(f"{target} already exists (use --force to replace it)")
    if target.exists() and not target.is_dir():
        raise RunDirectoryError(f"{target} exists and is not a directory")
    ancestor = target.absolute().parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise RunDirectoryError(f"cannot write {target}: {ancestor} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as exc:
        raise RunDirectoryError(f"cannot write {target}: {ancestor} does not accept files "
                                f"({exc.strerror or exc})") from None
    return target


def encode_npz(arrays: dict[str, np.ndarray]) -> bytes:
    """The bytes of a deterministic, compressed ``.npz`` (members in the given order, fixed timestamps).

    Members are deflated at level :data:`_ZIP_LEVEL`, the fastest: a frozen-body trace is mostly
    runs of equal values, which it shrinks about 60-fold (the default level: 100-fold, at twice
    the cost); a walk's float arrays shrink by a quarter at any level. ``numpy.load`` reads the
    result like any ``np.savez_compressed`` file.
    """
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=_ZIP_LEVEL) as zf:
        for name, value in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(value), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getbuffer(), compresslevel=_ZIP_LEVEL)
    return out.getvalue()


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write :func:`encode_npz` of ``arrays`` to ``path``."""
    Path(path).write_bytes(encode_npz(arrays))


def encode_json(data: Any) -> bytes:
    """The bytes of a run directory's JSON file (manifest, summary): strict, indented, one final newline."""
    return (json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n").encode("utf-8")


def publish_run_dir(target: Path, fill: Callable[[Path], Any]) -> Path:
    """Build a run directory in a hidden temporary folder beside ``target``, then rename it into place.

    ``fill(tmp)`` writes the files. An existing ``target`` is replaced only once the new one is
    complete; on any failure (a full disk, Ctrl-C) the temporary folder is removed and the old
    directory, if any, is put back, so nothing half-written ever has the run's name.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    tag = uuid.uuid4().hex[:8]
    tmp = target.parent / f".{target.name}.tmp-{tag}"
    old = target.parent / f".{target.name}.old-{tag}"
    try:
        tmp.mkdir()
        fill(tmp)
        if target.exists():
            os.replace(target, old)
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old.exists() and not target.exists():
            os.replace(old, target)
        raise
    shutil.rmtree(old, ignore_errors=True)
    return target


def _write_manifest(folder: Path, manifest: dict[str, Any]) -> None:
    (folder / MANIFEST_NAME).write_bytes(encode_json(manifest))


#: ``analyze(run, folder)`` of :func:`run_dir_files` and :func:`write_run_dir`: the summary of
#: ``run``; it may write further files (plots) into ``folder`` and list them in ``files``.
Analyze = Callable[[Run, Path], dict[str, Any]]


def run_dir_files(target: str | Path, manifest: dict[str, Any], trace: dict[str, np.ndarray],
                  analyze: Analyze | None = None, folder: Path | None = None) -> dict[str, bytes]:
    """The files of a run directory, by name, as bytes: manifest, trace and (with ``analyze``) summary.

    The summary is computed from the data in memory (nothing is read back from disk) for a run
    whose final path is ``target``; ``folder`` is where ``analyze`` may write plots (those are
    not among the returned files). The files are those :func:`write_run_dir` writes.
    """
    manifest_bytes = encode_json(manifest)
    files = {MANIFEST_NAME: manifest_bytes, TRACE_NAME: encode_npz(trace)}
    if analyze is not None:
        run = make_run(target, json.loads(manifest_bytes), trace)
        files[SUMMARY_NAME] = encode_json(analyze(run, Path(folder) if folder is not None else Path(target)))
    return files


def write_run_dir(out: str | Path, manifest: dict[str, Any], trace: dict[str, np.ndarray], force: bool = False,
                  analyze: Analyze | None = None) -> Path:
    """Write a complete run directory at ``out`` atomically; return its path.

    ``analyze(run, tmp_dir)`` returns the summary (part of the run): it sees the run with its
    final path, and writes any plots into the temporary folder before the rename; summary.json
    is written last. An existing ``out`` is replaced only with ``force``.
    """
    target = check_target(out, force)

    def fill(tmp: Path) -> None:
        files = run_dir_files(target, manifest, trace, analyze, folder=tmp)
        for name in sorted(files, key=lambda n: n == SUMMARY_NAME):
            (tmp / name).write_bytes(files[name])

    return publish_run_dir(target, fill)


def write_incomplete_run_dir(out: str | Path, manifest: dict[str, Any], reason: str, force: bool = False) -> Path:
    """Write a run directory that says it is incomplete: a manifest with ``completed: false`` and
    the reason, and no trace, so no reader mistakes it for a finished run."""
    def fill(tmp: Path) -> None:
        (tmp / INCOMPLETE_NAME).write_text(reason + "\n", encoding="utf-8")
        _write_manifest(tmp, {**manifest, "completed": False, "stop_reason": reason})

    return publish_run_dir(check_target(out, force), fill)
