"""Run directories: ``manifest.json`` + ``trace.npz`` + the analysis, written atomically.

Everything goes into a hidden temporary folder next to the target, which is renamed into place
only when complete, so an interrupted or failed run never leaves a half-written directory.
``trace.npz`` is written with fixed zip timestamps so identical runs give identical bytes.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform
import shutil
import sys
import uuid
import zipfile
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from analysis.summary import jsonable
from nwn_dsl.errors import CircuitError, Location

MANIFEST_NAME = "manifest.json"
TRACE_NAME = "trace.npz"
SCHEMA = "nwn.run.manifest/1"
#: Zip timestamp of every trace member (the zip epoch): bytes must not depend on the wall clock.
_ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)
_VERSIONED = ("numpy", "scipy", "numba", "pybullet", "nwn", "networkx", "pydantic", "matplotlib")


def check_target(out: str | Path, force: bool) -> Path:
    """Fail early (before simulating) when ``out`` exists and ``force`` is off."""
    target = Path(out)
    if target.exists() and not force:
        raise CircuitError(f"{target} already exists (use --force to replace it)", Location("nwn run"))
    if target.exists() and not target.is_dir():
        raise CircuitError(f"{target} exists and is not a directory", Location("nwn run"))
    return target


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Deterministic, compressed ``.npz`` (members in the given order, fixed timestamps)."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, value in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(value), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getvalue())


def versions() -> dict[str, str | None]:
    """Python and package versions for the manifest."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in _VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def file_digest(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_run_dir(out: str | Path, manifest: dict[str, Any], trace: dict[str, np.ndarray], force: bool = False,
                  analyze: Callable[[Path], Any] | None = None) -> Path:
    """Write a complete run directory at ``out`` atomically; return its path.

    ``analyze(tmp_dir)`` runs inside the temporary folder before the rename (the summary is
    part of the run). An existing ``out`` is replaced only with ``force``.
    """
    target = check_target(out, force)
    target.parent.mkdir(parents=True, exist_ok=True)
    tag = uuid.uuid4().hex[:8]
    tmp = target.parent / f".{target.name}.tmp-{tag}"
    old = target.parent / f".{target.name}.old-{tag}"
    try:
        tmp.mkdir()
        (tmp / MANIFEST_NAME).write_text(json.dumps(jsonable(manifest), indent=2, allow_nan=False) + "\n",
                                         encoding="utf-8")
        write_npz(tmp / TRACE_NAME, trace)
        if analyze is not None:
            analyze(tmp)
            _fix_summary_path(tmp, target)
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


def _fix_summary_path(tmp: Path, target: Path) -> None:
    """The analysis saw the temporary folder; the summary must name the final one."""
    summary = tmp / "summary.json"
    if summary.exists():
        data = json.loads(summary.read_text(encoding="utf-8"))
        if isinstance(data.get("run"), dict):
            data["run"]["path"] = str(target)
        summary.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n", encoding="utf-8")


def command_line() -> list[str]:
    return [Path(sys.argv[0]).name, *sys.argv[1:]]


