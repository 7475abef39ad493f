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
import shutil
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from analysis.bounded import JsonFileError, read_json
from analysis.manifest import Manifest
from analysis.outputs import SWEEP, atomic_write_text, check_target, child
from analysis.run_dir import (
    SUMMARY_NAME,
    TRACE_NAME,
    RunDirectoryError,
    publish_run_dir,
    read_manifest,
    write_files,
)
from nwn.sweep.record import SWEEP_FILE

__all__ = ["SWEEP_FILE", "check_folder", "clean_stale", "kept_run", "write_generated", "write_json_atomic",
           "write_run_files"]


def check_folder(out: Path) -> None:
    """Refuse a folder that is neither new, empty nor a sweep folder, and one that cannot be written.

    The rules of :mod:`analysis.outputs`: ``--force`` redoes runs, it does not make a user's
    folder a sweep folder.

    Parameters
    ----------
    out : pathlib.Path

    Raises
    ------
    OutputError
        The folder holds other files, is a link, or accepts no files.
    """
    check_target(out, SWEEP)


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
        summary = read_json(path / SUMMARY_NAME)
    except (OSError, JsonFileError):
        return None
    return summary if isinstance(summary, dict) else None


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
    atomic_write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def write_generated(out: Path, generated: dict[str, str]) -> None:
    """Write the overlays the sweep generated (paths below ``out``) into real folders of ``out``.

    Parameters
    ----------
    out : pathlib.Path
        The sweep folder.
    generated : dict of str to str
        Path (below ``out``) to YAML text.

    Raises
    ------
    OutputError
        A folder on the way is a link or a file.
    """
    for path, text in generated.items():
        relative = Path(path).relative_to(out)
        atomic_write_text(child(out, *relative.parts), text)
