"""The sweep folder on disk: which runs are complete, and writing streamed runs atomically.

Workers never write into the sweep folder: they send each run directory back as file
contents, and only the client writes them, each into a hidden temporary folder that is renamed
into place once complete (the manifest is written last inside it, so even a copied or
half-synchronised folder without a manifest never looks complete). A killed sweep therefore
leaves complete run directories and, at worst, hidden ``.NAME.tmp-*`` folders, which the next
run of the sweep removes. A run directory is kept on resume only if its manifest records the
point's configuration hash (:func:`nwn.sweep.points.point_hash`).
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from analysis.manifest import Manifest
from analysis.run_dir import (
    SUMMARY_NAME,
    TRACE_NAME,
    RunDirectoryError,
    check_target,
    publish_run_dir,
    read_manifest,
    write_files,
)
from nwn.errors import UsageError
from nwn.sweep.record import SWEEP_FILE
from nwn_dsl.errors import Location

__all__ = ["SWEEP_FILE", "check_folder", "clean_stale", "kept_run", "write_json_atomic", "write_run_files"]

_HERE = Location("nwn sweep")
#: Folder entries that a sweep folder holds besides run directories.
_SWEEP_ENTRIES = (SWEEP_FILE, "results.csv", "results.md", "overlays")


def check_folder(out: Path, force: bool) -> None:
    """Refuse a non-empty folder that is not a sweep folder (unless ``force``), and one that cannot be written.

    Parameters
    ----------
    out : pathlib.Path
    force : bool

    Raises
    ------
    UsageError
        The folder holds other files, is not a directory, or does not accept files.
    """
    check_target(out, force=True)
    if not out.exists():
        return
    if not out.is_dir():
        raise UsageError(f"{out} exists and is not a directory", _HERE)
    if force or (out / SWEEP_FILE).is_file():
        return
    found = [p.name for p in out.iterdir() if p.name in _SWEEP_ENTRIES or not p.name.startswith(".")]
    if found:
        raise UsageError(f"{out} already exists and is not a sweep folder ({found[0]}; use --force to replace "
                           "its runs and results)", _HERE)


def kept_run(path: Path, point_hash: str) -> dict[str, Any] | None:
    """The summary of a complete run directory made for ``point_hash``, else None (redo it).

    Complete means verified: the manifest is this version's, no ``INCOMPLETE`` marker, and every
    file it records (trace, summary, plots) has its recorded size and SHA-256.

    Parameters
    ----------
    path : pathlib.Path
    point_hash : str

    Returns
    -------
    dict or None
    """
    try:
        manifest = read_manifest(path)
    except RunDirectoryError:
        return None
    if not isinstance(manifest, Manifest) or manifest.sweep is None or manifest.sweep.point_hash != point_hash \
            or TRACE_NAME not in manifest.files or SUMMARY_NAME not in manifest.files:
        return None
    try:
        return json.loads((path / SUMMARY_NAME).read_bytes())
    except (OSError, ValueError):
        return None


def clean_stale(out: Path, names: Iterable[str]) -> int:
    """Remove the hidden temporary folders an interrupted sweep left for these runs.

    Parameters
    ----------
    out : pathlib.Path
    names : iterable of str
        Run names.

    Returns
    -------
    int
        How many were removed.
    """
    removed = 0
    for name in names:
        for stale in out.glob(f".{name}.tmp-*"):
            shutil.rmtree(stale, ignore_errors=True)
            removed += 1
        for stale in out.glob(f".{name}.old-*"):
            shutil.rmtree(stale, ignore_errors=True)
            removed += 1
    return removed


def write_run_files(target: Path, files: Mapping[str, bytes]) -> Path:
    """Write a run directory from its files' contents atomically (manifest last, then one rename).

    Parameters
    ----------
    target : pathlib.Path
    files : mapping of str to bytes

    Returns
    -------
    pathlib.Path
    """
    return publish_run_dir(target, lambda tmp: write_files(tmp, dict(files)))


def write_json_atomic(path: Path, data: Any) -> None:
    """``data`` as indented JSON, through a temporary file and a rename.

    Parameters
    ----------
    path : pathlib.Path
    data : object
        Strict JSON (NaN is refused).
    """
    tmp = path.parent / f".{path.name}.tmp-{uuid.uuid4().hex[:8]}"
    tmp.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)
