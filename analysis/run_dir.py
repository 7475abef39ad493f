"""The run-directory format: writing it atomically, and loading it back verified.

Analysis never talks to the simulator: everything it knows about a run comes
from ``manifest.json`` and ``trace.npz`` in the run directory.  This module is
the single place that knows the file layout: it writes run directories (into a
hidden temporary folder renamed into place only when complete, with fixed zip
timestamps so identical runs give identical bytes, the manifest last with the size
and SHA-256 of every other file), and it loads them back only when every recorded
file is there as written, so metric code can assume a complete run and consistent
``[T, ...]`` arrays.
"""

from __future__ import annotations

import hashlib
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
from .manifest import MANIFEST_SCHEMA, FileRecord, Manifest, ManifestError, StoppedManifest, parse_manifest
from .topology import Topology, TopologyError

__all__ = [
    "INCOMPLETE_NAME",
    "MANIFEST_NAME",
    "MANIFEST_SCHEMA",
    "SUMMARY_NAME",
    "TRACE_NAME",
    "Run",
    "RunDirectoryError",
    "check_target",
    "encode_json",
    "encode_npz",
    "load_run",
    "make_run",
    "publish_run_dir",
    "read_manifest",
    "read_run_file",
    "record_files",
    "run_dir_files",
    "write_files",
    "write_incomplete_run_dir",
    "write_npz",
    "write_run_dir",
]

MANIFEST_NAME = "manifest.json"
TRACE_NAME = "trace.npz"
SUMMARY_NAME = "summary.json"
#: Written (with the reason) into a run directory whose run did not finish.
INCOMPLETE_NAME = "INCOMPLETE"

#: Zip timestamp of every trace member (the zip epoch): bytes must not depend on the wall clock.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)
#: Deflate level of the trace members (see :func:`encode_npz`).
_ZIP_LEVEL = 1

#: Arrays whose first axis is time and second axis (if any) is the leg.
_PER_LEG_ARRAYS = ("swing", "joint_pos", "motor_pos", "cmd_vel", "contact", "mn")
_TIME_ARRAYS = _PER_LEG_ARRAYS + ("body_pos", "body_rpy", "units")


class RunDirectoryError(Exception):
    """A run directory is missing, incomplete, changed or unreadable; the message says which file and why.

    Examples
    --------
    >>> try:
    ...     load_run("tests/data/no_such_run")
    ... except RunDirectoryError as exc:
    ...     print(exc)
    tests/data/no_such_run: run directory does not exist
    """


@dataclass(frozen=True)
class Run:
    """One run, as the analysis reads it: its verified manifest and its control-rate trace arrays.

    Attributes
    ----------
    path : pathlib.Path
        The run directory.
    manifest : Manifest
        The typed manifest record.
    arrays : dict of str to numpy.ndarray
        The trace arrays but ``t``, ``legs`` and ``unit_names`` (docs/analysis.md lists them:
        ``swing`` [T, legs], ``mn`` [T, legs, channels], ``joint_pos`` [T, legs, joints], ...).
    t : numpy.ndarray, shape (T,)
        Sample times (s), strictly increasing.
    legs : tuple of str
        Axis 1 of the per-leg arrays.
    topology : Topology
        Legs, sides, segments, channel and joint names (from the manifest).
    unit_names : tuple of str
        Columns of ``units`` (units recorded on request).

    Examples
    --------
    >>> run = load_run("tests/data/walk_small")
    >>> run.dt, run.n_samples, run.mn_channels[:2], run.get("video") is None
    (0.01, 300, ('protractor', 'retractor'), True)
    >>> run.to_dataframe()[["swing_FL", "mn_FL_depressor"]].shape
    (300, 2)
    """

    path: Path
    manifest: Manifest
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
        return float(self.manifest.control_dt)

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
        joints = self.topology.joint_names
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


def _read_json(file: Path) -> Any:
    try:
        return json.loads(file.read_bytes())
    except FileNotFoundError:
        raise RunDirectoryError(f"{file.parent}: no {file.name} (not a run directory, or one still being written)") \
            from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise RunDirectoryError(f"{file}: unreadable ({exc})") from None


def _digest(data: bytes) -> FileRecord:
    return FileRecord(size=len(data), sha256=hashlib.sha256(data).hexdigest())


def _check_name(root: Path, name: str) -> None:
    if Path(name).name != name or name == MANIFEST_NAME:
        raise RunDirectoryError(f"{root / MANIFEST_NAME}: files lists {name[:80]!r}, not a file of the run")


def _mismatch(root: Path, name: str, size: int, record: FileRecord) -> RunDirectoryError:
    return RunDirectoryError(f"{root}: {name} is not the file the run wrote ({size} bytes, recorded {record.size} "
                             "with another SHA-256): the run directory is incomplete or was changed; run it again")


def _missing(root: Path, name: str) -> RunDirectoryError:
    return RunDirectoryError(f"{root}: {name} is missing (the run directory is incomplete; run it again)")


def _verify(root: Path, manifest: Manifest) -> None:
    """Every file the manifest records is a regular file of the recorded size and SHA-256."""
    if (root / INCOMPLETE_NAME).exists():
        raise RunDirectoryError(f"{root}: the run is marked incomplete ({INCOMPLETE_NAME}); run it again")
    for name, record in manifest.files.items():
        _check_name(root, name)
        file = root / name
        if file.is_symlink() or not file.is_file():
            raise _missing(root, name)
        size = file.stat().st_size
        if size != record.size or _file_digest(file) != record.sha256:
            raise _mismatch(root, name, size, record)


def read_run_file(path: str | Path, name: str, manifest: Manifest) -> bytes:
    """The bytes of one file of a complete run, checked against its record in ``manifest``.

    Raises
    ------
    RunDirectoryError
        The run is marked incomplete, or the file is not recorded, missing or changed.
    """
    root = Path(path)
    if (root / INCOMPLETE_NAME).exists():
        raise RunDirectoryError(f"{root}: the run is marked incomplete ({INCOMPLETE_NAME}); run it again")
    record = manifest.files.get(name)
    if record is None:
        raise RunDirectoryError(f"{root}: the manifest records no {name} (not a complete run directory)")
    _check_name(root, name)
    file = root / name
    if file.is_symlink() or not file.is_file():
        raise _missing(root, name)
    if file.stat().st_size != record.size:
        raise _mismatch(root, name, file.stat().st_size, record)
    data = file.read_bytes()
    if len(data) != record.size or hashlib.sha256(data).hexdigest() != record.sha256:
        raise _mismatch(root, name, len(data), record)
    return data


def _file_digest(file: Path) -> str:
    sha = hashlib.sha256()
    with open(file, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest()


def read_manifest(path: str | Path, verify: bool = True) -> Manifest | StoppedManifest:
    """The manifest record of a run directory; with ``verify``, only if the run's files are as written.

    Parameters
    ----------
    path
        The run directory.
    verify
        Check that no ``INCOMPLETE`` marker is there and that every file the manifest records
        has its recorded size and SHA-256 (a complete run only).

    Returns
    -------
    Manifest or StoppedManifest
        The record (:class:`StoppedManifest` for a run that did not finish).

    Raises
    ------
    RunDirectoryError
        No manifest, a manifest of another version or shape (the message names the field), or
        a recorded file missing or changed.
    """
    root = Path(path)
    file = root / MANIFEST_NAME
    try:
        manifest = parse_manifest(_read_json(file), str(file))
    except ManifestError as exc:
        raise RunDirectoryError(str(exc)) from None
    if verify and isinstance(manifest, Manifest):
        _verify(root, manifest)
    return manifest


def _read_trace(path: Path, manifest: Manifest) -> dict[str, np.ndarray]:
    data = read_run_file(path, TRACE_NAME, manifest)
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            return {name: np.asarray(npz[name]) for name in npz.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise RunDirectoryError(f"{path / TRACE_NAME}: corrupt trace ({exc})") from exc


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
    """Load a complete run directory, its trace verified against the manifest.

    The trace (what the analysis reads) must have the size and SHA-256 the manifest records;
    the derived files (summary, plots) are checked where they are read (:func:`read_run_file`),
    and all of them by :func:`read_manifest`.

    Parameters
    ----------
    path
        The run directory (``manifest.json``, ``trace.npz``, ...).

    Returns
    -------
    Run
        The manifest record and the validated trace arrays.

    Raises
    ------
    RunDirectoryError
        The folder is not a complete run directory of this version: no manifest, a run that did
        not finish, a file missing, truncated or changed since the run wrote it, or arrays that
        disagree with the manifest's topology.

    Examples
    --------
    >>> from analysis.run_dir import load_run
    >>> run = load_run("tests/data/walk_small")
    >>> run.legs, run.manifest.body.kind, run.get("swing").shape
    (('FL', 'FR', 'ML', 'MR', 'HL', 'HR'), 'hector', (300, 6))
    """
    root = Path(path)
    if not root.is_dir():
        raise RunDirectoryError(f"{root}: run directory does not exist")
    manifest = read_manifest(root, verify=False)
    if isinstance(manifest, StoppedManifest):
        raise RunDirectoryError(f"{root}: the run did not finish ({manifest.stop_reason})")
    return make_run(root, manifest, _read_trace(root, manifest))


def make_run(path: str | Path, manifest: Manifest, trace: dict[str, np.ndarray]) -> Run:
    """Validate a run given its manifest and trace arrays, as :func:`load_run` reads them.

    A run still in memory (being written) is analysed through this without reading its files
    back: the arrays are the ones written, so the result is the same as :func:`load_run`'s.

    Parameters
    ----------
    path : str or pathlib.Path
        The run directory (need not exist yet).
    manifest : Manifest
    trace : dict of str to numpy.ndarray
        The trace arrays (not modified).

    Returns
    -------
    Run

    Raises
    ------
    RunDirectoryError
        The arrays disagree with the manifest's topology (legs, channels) or with each other
        (lengths), or the time axis is empty or not increasing.
    """
    root = Path(path)
    arrays = {name: np.asarray(value) for name, value in trace.items()}
    trace_file = root / TRACE_NAME

    try:
        topology = manifest.topology.to_topology()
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
        t = np.arange(lengths.pop()) * float(manifest.control_dt)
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

    Parameters
    ----------
    out : str or pathlib.Path
        The run directory to be written.
    force : bool
        Whether an existing directory may be replaced.

    Returns
    -------
    pathlib.Path
        ``out`` as a path.

    Raises
    ------
    RunDirectoryError
        ``out`` exists (without ``force``) or is not a directory, or its folder accepts no files.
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
    """The bytes of a deterministic, compressed ``.npz``: members in the given order, fixed timestamps.

    Members are deflated at level :data:`_ZIP_LEVEL`, the fastest: a frozen-body trace is mostly
    runs of equal values, which it shrinks about 60-fold (the default level: 100-fold, at twice
    the cost); a walk's float arrays shrink by a quarter at any level. ``numpy.load`` reads the
    result like any ``np.savez_compressed`` file.

    Parameters
    ----------
    arrays : dict of str to numpy.ndarray
        Written without pickles (object arrays are refused).

    Returns
    -------
    bytes

    Examples
    --------
    Identical arrays give identical bytes, whenever they are written:

    >>> import io
    >>> import numpy as np
    >>> data = encode_npz({"t": np.arange(3) * 0.01})
    >>> data == encode_npz({"t": np.arange(3) * 0.01}), np.load(io.BytesIO(data))["t"].tolist()
    (True, [0.0, 0.01, 0.02])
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
    """Write :func:`encode_npz` of ``arrays`` to ``path``.

    Parameters
    ----------
    path : pathlib.Path
    arrays : dict of str to numpy.ndarray
    """
    Path(path).write_bytes(encode_npz(arrays))


def encode_json(data: Any) -> bytes:
    r"""The bytes of a run directory's JSON file (manifest, summary): strict, indented, one final newline.

    Parameters
    ----------
    data : object
        Passed through :func:`analysis.jsonable.jsonable` (NaN becomes null).

    Returns
    -------
    bytes

    Examples
    --------
    >>> encode_json({"phase": float("nan")})
    b'{\n  "phase": null\n}\n'
    """
    return (json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n").encode("utf-8")


def publish_run_dir(target: Path, fill: Callable[[Path], Any]) -> Path:
    """Build a run directory in a hidden temporary folder beside ``target``, then rename it into place.

    An existing ``target`` is replaced only once the new one is complete; on any failure (a full
    disk, Ctrl-C) the temporary folder is removed and the old directory, if any, is put back, so
    nothing half-written ever has the run's name.

    Parameters
    ----------
    target : pathlib.Path
        The run directory.
    fill : callable
        ``fill(tmp)`` writes the files into the temporary folder.

    Returns
    -------
    pathlib.Path
        ``target``.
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


#: ``analyze(run, folder)`` of :func:`run_dir_files` and :func:`write_run_dir`: the summary of
#: ``run``; it may write further files (plots) into ``folder`` and list them in ``files``.
Analyze = Callable[[Run, Path], dict[str, Any]]


def _with_files(manifest: Manifest, files: dict[str, bytes]) -> bytes:
    """The manifest's bytes, recording the size and SHA-256 of ``files`` (every other file of the run)."""
    record = {name: _digest(data) for name, data in sorted(files.items()) if name != MANIFEST_NAME}
    return encode_json(manifest.model_copy(update={"files": record}).to_json())


def run_dir_files(target: str | Path, manifest: Manifest, trace: dict[str, np.ndarray],
                  analyze: Analyze | None = None, folder: Path | None = None) -> dict[str, bytes]:
    """The files of a run directory, by name, as bytes; the manifest last, recording all the others.

    The summary is computed from the data in memory (nothing is read back from disk) for a run
    whose final path is ``target``; the files are those :func:`write_run_dir` writes.

    Parameters
    ----------
    target : str or pathlib.Path
        The run's final path.
    manifest : Manifest
        Its ``files`` are filled in here.
    trace : dict of str to numpy.ndarray
    analyze : callable, optional
        ``analyze(run, folder)`` returns the summary; it may draw plots into ``folder`` and list
        them in the summary's ``files``. None: no summary.
    folder : pathlib.Path, optional
        A scratch folder for the plots.

    Returns
    -------
    dict of str to bytes
        ``trace.npz``, ``summary.json`` and plots (with ``analyze``), ``manifest.json``.
    """
    files = {TRACE_NAME: encode_npz(trace)}
    if analyze is not None:
        run = make_run(target, manifest, trace)
        scratch = Path(folder) if folder is not None else None
        summary = analyze(run, scratch if scratch is not None else Path(target))
        for name in summary.get("files", []):
            if name != SUMMARY_NAME and scratch is not None and (scratch / name).is_file():
                files[name] = (scratch / name).read_bytes()
        files[SUMMARY_NAME] = encode_json(summary)
    files[MANIFEST_NAME] = _with_files(manifest, files)
    return files


def write_run_dir(out: str | Path, manifest: Manifest, trace: dict[str, np.ndarray], force: bool = False,
                  analyze: Analyze | None = None) -> Path:
    """Write a complete run directory at ``out`` atomically.

    Parameters
    ----------
    out : str or pathlib.Path
    manifest : Manifest
    trace : dict of str to numpy.ndarray
        The trace arrays (docs/analysis.md).
    force : bool, optional
        Replace an existing ``out``.
    analyze : callable, optional
        ``analyze(run, tmp_dir)`` returns the summary; it sees the run with its final path and may
        draw plots into the temporary folder before the rename.

    Returns
    -------
    pathlib.Path
        The run directory.

    Raises
    ------
    RunDirectoryError
        ``out`` exists (without ``force``) or cannot be written, or the arrays disagree with the
        manifest.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> source = load_run("tests/data/walk_small")
    >>> trace = {"t": source.t, "legs": list(source.legs), **source.arrays}
    >>> out = write_run_dir(pathlib.Path(tempfile.mkdtemp()) / "copy", source.manifest, trace)
    >>> sorted(p.name for p in out.iterdir()), list(load_run(out).manifest.files)
    (['manifest.json', 'trace.npz'], ['trace.npz'])
    """
    target = check_target(out, force)

    def fill(tmp: Path) -> None:
        write_files(tmp, run_dir_files(target, manifest, trace, analyze, folder=tmp))

    return publish_run_dir(target, fill)


def write_files(folder: Path, files: dict[str, bytes]) -> None:
    """Write a run directory's files into ``folder``, the manifest last.

    Parameters
    ----------
    folder : pathlib.Path
    files : dict of str to bytes
    """
    for name in sorted(files, key=lambda n: n == MANIFEST_NAME):
        (folder / name).write_bytes(files[name])


def record_files(path: str | Path, written: dict[str, bytes], manifest: Manifest | None = None) -> Manifest:
    """Replace files of a complete run directory (a new summary, plots) and record them in its manifest.

    Records of derived files that were deleted are dropped. The new files are written first and
    the manifest last, each through a temporary file and a rename, so a reader sees either the
    old run or the new one, or, after a crash between the two, a run whose files do not match
    its manifest, which every reader treats as incomplete.

    Parameters
    ----------
    path : str or pathlib.Path
        The run directory.
    written : dict of str to bytes
        File name to content (not the manifest).
    manifest : Manifest, optional
        The run's verified manifest (from :func:`load_run`); read and verified when None.

    Returns
    -------
    Manifest
        The updated record.

    Raises
    ------
    ValueError
        A name is the manifest's or has a folder part.
    RunDirectoryError
        ``path`` is not a complete run directory.
    """
    from .atomic import atomic_write

    root = Path(path)
    manifest = manifest if manifest is not None else load_run(root).manifest
    for name, data in written.items():
        if name == MANIFEST_NAME or Path(name).name != name:
            raise ValueError(f"not a file of the run: {name!r}")
        atomic_write(root / name, lambda fh, data=data: fh.write(data))
    kept = {name: rec for name, rec in manifest.files.items() if (root / name).is_file()}
    record = {**kept, **{name: _digest(data) for name, data in written.items()}}
    updated = manifest.model_copy(update={"files": dict(sorted(record.items()))})
    text = encode_json(updated.to_json())
    atomic_write(root / MANIFEST_NAME, lambda fh: fh.write(text))
    return updated


def write_incomplete_run_dir(out: str | Path, manifest: StoppedManifest, force: bool = False) -> Path:
    """Write a run directory that says it is incomplete, so that no reader mistakes it for a run.

    It holds the stopped manifest (``completed: false`` and the reason) and an ``INCOMPLETE``
    marker, and no trace.

    Parameters
    ----------
    out : str or pathlib.Path
    manifest : StoppedManifest
    force : bool, optional

    Returns
    -------
    pathlib.Path

    Raises
    ------
    RunDirectoryError
        ``out`` exists (without ``force``) or cannot be written.
    """
    def fill(tmp: Path) -> None:
        (tmp / INCOMPLETE_NAME).write_text(manifest.stop_reason + "\n", encoding="utf-8")
        (tmp / MANIFEST_NAME).write_bytes(encode_json(manifest.to_json()))

    return publish_run_dir(check_target(out, force), fill)
