"""The output folder of an export, under the output rules of :mod:`analysis.outputs`.

An export folder carries a marker file (:data:`MARKER`) that names it as nwn's and lists its
files. A folder that exists and is not an export is refused; an earlier export is replaced
only with ``force``, and only if it holds nothing but the files its marker lists. The export is
written into a hidden folder beside the target and renamed into place when complete, under the
target's lock, so a failure (a full disk, Ctrl-C) leaves the old folder, or nothing.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

from analysis.outputs import OutputError, OutputKind, check_target, lock, publish_dir
from nwn.errors import UsageError
from nwn_dsl.errors import Location

__all__ = ["EXPORT", "MARKER", "SCHEMA", "WRITTEN_BY", "check_folder", "is_export", "write_folder"]

#: The file that names a folder as an nwn export and lists its files.
MARKER = "nwn-export.json"
SCHEMA = "nwn.export/1"
WRITTEN_BY = "nwn export"
#: An export folder: replaced whole (``--force``), recognised by its marker.
EXPORT = OutputKind("export", "NeuroML export", frozenset({MARKER}), signature=(MARKER, "nwn.export/"),
                    replaced=True)
_HERE = Location("nwn export")


def is_export(folder: Path) -> bool:
    """True if ``folder`` holds nwn's export marker (an earlier export).

    Returns
    -------
    bool
    """
    return EXPORT.recognises(Path(folder))


def check_folder(target: str | Path, force: bool = False) -> Path:
    """``target`` as a path if nwn may write the export there (see :func:`write_folder`).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    UsageError
        ``target`` is a file or a link, a folder nwn did not write, an earlier export without
        ``force``, or an export holding files nwn did not write.
    """
    try:
        return check_target(target, EXPORT, force)
    except OutputError as exc:
        message = str(exc)
        if "is not a NeuroML export" in message:
            message = message.replace("is not a NeuroML export", f"is not an nwn export (no {MARKER})")
        raise UsageError(f"--out {message}", _HERE) from None


def write_folder(target: str | Path, files: Mapping[str, str], marker: Mapping, force: bool = False) -> Path:
    """Write ``files`` (name → text) and the marker as the folder ``target``; return its path.

    Parameters
    ----------
    target : path
        The folder to write. Its parent is created if missing.
    files : mapping
        File name → text (UTF-8).
    marker : mapping
        What the marker records (``schema``, ``written_by`` and ``files`` are added).
    force : bool
        Replace an earlier nwn export at ``target``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    UsageError
        ``target`` may not be written (see :func:`check_folder`), or another process writes it.
    """
    target = Path(target)
    record = {"schema": SCHEMA, "written_by": WRITTEN_BY, **marker,
              "files": {name: len(text.encode("utf-8")) for name, text in files.items()}}

    def fill(folder: Path) -> None:
        for name, text in files.items():
            (folder / name).write_text(text, encoding="utf-8")
        (folder / MARKER).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")

    try:
        with lock(target):
            check_folder(target, force)
            return publish_dir(target, fill)
    except OutputError as exc:
        raise UsageError(f"--out {exc}", _HERE) from None
