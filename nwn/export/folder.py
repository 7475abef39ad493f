"""The output folder of an export: nwn writes only where it may, and never leaves half an export.

An export folder carries a marker file (:data:`MARKER`) that names it as nwn's. A folder that
exists and has no marker is refused; an earlier export is replaced only with ``force``. The new
export is written into a hidden folder beside the target and renamed into place when complete,
so a failure (a full disk, Ctrl-C) leaves the old folder, or nothing, under the target's name.
"""

from __future__ import annotations

import json
import shutil
import uuid
from collections.abc import Mapping
from pathlib import Path

from nwn.errors import UsageError
from nwn_dsl.errors import Location

__all__ = ["MARKER", "WRITTEN_BY", "check_folder", "is_export", "write_folder"]

#: The file that names a folder as an nwn export.
MARKER = "nwn-export.json"
WRITTEN_BY = "nwn export"
_HERE = Location("nwn export")


def is_export(folder: Path) -> bool:
    """True if ``folder`` holds nwn's marker (an earlier export).

    Returns
    -------
    bool
    """
    try:
        data = json.loads((Path(folder) / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and data.get("written_by") == WRITTEN_BY


def check_folder(target: str | Path, force: bool = False) -> Path:
    """``target`` as a path if nwn may write the export there (see :func:`write_folder`), else CircuitError.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    UsageError
        ``target`` is a file, a folder nwn did not write, or an earlier export without ``force``.
    """
    target = Path(target)
    if target.exists() or target.is_symlink():
        if not target.is_dir():
            raise UsageError(f"--out {target}: exists and is not a folder", _HERE)
        if not is_export(target):
            raise UsageError(f"--out {target}: the folder exists and is not an nwn export (no {MARKER}); nwn "
                               "replaces only its own exports: choose a new folder", _HERE)
        if not force:
            raise UsageError(f"--out {target}: holds an earlier export (use --force to replace it)", _HERE)
    return target


def write_folder(target: str | Path, files: Mapping[str, str], marker: Mapping, force: bool = False) -> Path:
    """Write ``files`` (name → text) and the marker as the folder ``target``; return its path.

    Parameters
    ----------
    target : path
        The folder to write. Its parent is created if missing.
    files : mapping
        File name → text (UTF-8).
    marker : mapping
        What the marker records (``written_by`` is added).
    force : bool
        Replace an earlier nwn export at ``target``.

    Raises
    ------
    CircuitError
        ``target`` exists and is not an nwn export, or is one and ``force`` is off.
    """
    target = check_folder(target, force)
    target.absolute().parent.mkdir(parents=True, exist_ok=True)
    tag = uuid.uuid4().hex[:8]
    tmp = target.absolute().parent / f".{target.name}.tmp-{tag}"
    old = target.absolute().parent / f".{target.name}.old-{tag}"
    try:
        tmp.mkdir()
        for name, text in files.items():
            (tmp / name).write_text(text, encoding="utf-8")
        (tmp / MARKER).write_text(json.dumps({"written_by": WRITTEN_BY, **marker}, indent=2) + "\n", encoding="utf-8")
        if target.exists():
            target.rename(old)
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old.exists() and not target.exists():
            old.rename(target)
        raise
    shutil.rmtree(old, ignore_errors=True)
    return target
