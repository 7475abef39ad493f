"""Reading files of run directories, sweep and figures folders within limits.

A run directory may come from anyone. Its files are read only if they are regular files (a
FIFO would block, a device would never end) below a size limit, JSON is parsed only up to a
nesting depth, and text must be UTF-8; anything else is :class:`JsonFileError` with the file's
name, which the readers turn into their own one-line errors.

==========================  ==========================================
limit                       value
==========================  ==========================================
:data:`MAX_JSON_BYTES`      64 MiB (manifest, summary, sweep.json, figures.json, compare.json)
:data:`MAX_JSON_DEPTH`      64 levels of nested lists and objects
:data:`MAX_TABLE_BYTES`     256 MiB (``results.csv``, ``results.md``)
==========================  ==========================================
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
from pathlib import Path
from typing import Any

__all__ = ["JsonFileError", "MAX_JSON_BYTES", "MAX_JSON_DEPTH", "MAX_TABLE_BYTES", "check_depth", "read_bytes",
           "read_json", "read_text", "sha256_file"]

MAX_JSON_BYTES = 64 * 1024 * 1024
MAX_JSON_DEPTH = 64
MAX_TABLE_BYTES = 256 * 1024 * 1024


class JsonFileError(ValueError):
    """A file that cannot be read as what it should be; the message names it and why.

    Examples
    --------
    >>> issubclass(JsonFileError, ValueError)
    True
    """


def read_bytes(path: str | Path, max_bytes: int) -> bytes:
    """The bytes of the regular file ``path`` if it has at most ``max_bytes``.

    Raises
    ------
    FileNotFoundError
        There is no such file.
    JsonFileError
        It is not a regular file (a folder, FIFO or device), or it is larger than ``max_bytes``.
    """
    path = Path(path)
    info = os.stat(path)
    if not stat.S_ISREG(info.st_mode):
        raise JsonFileError(f"{path}: not a regular file")
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise JsonFileError(f"{path}: not a regular file")
        if info.st_size > max_bytes:
            raise JsonFileError(f"{path}: {info.st_size} bytes, more than the limit of {max_bytes} bytes")
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise JsonFileError(f"{path}: more than the limit of {max_bytes} bytes")
    return data


def sha256_file(path: str | Path) -> str:
    """The SHA-256 (hex) of the regular file ``path``, read in chunks.

    Parameters
    ----------
    path : str or pathlib.Path
        A path read from a manifest may name anything: a FIFO, a device, a folder.

    Returns
    -------
    str
        64 hex digits.

    Raises
    ------
    FileNotFoundError
        There is no such file.
    JsonFileError
        It is not a regular file.

    Examples
    --------
    >>> sha256_file("/dev/zero")
    Traceback (most recent call last):
    ...
    analysis.bounded.JsonFileError: /dev/zero: not a regular file
    """
    path = Path(path)
    if not stat.S_ISREG(os.stat(path).st_mode):
        raise JsonFileError(f"{path}: not a regular file")
    digest = hashlib.sha256()
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            raise JsonFileError(f"{path}: not a regular file")
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_text(path: str | Path, max_bytes: int = MAX_TABLE_BYTES) -> str:
    """The UTF-8 text of the regular file ``path``, at most ``max_bytes`` long.

    Parameters
    ----------
    path : str or pathlib.Path
    max_bytes : int, optional

    Returns
    -------
    str

    Raises
    ------
    FileNotFoundError
        There is no such file.
    JsonFileError
        Not a regular file, too large, or not UTF-8.
    """
    data = read_bytes(path, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise JsonFileError(f"{path}: not UTF-8 text (byte {exc.start})") from None


def check_depth(data: Any, max_depth: int = MAX_JSON_DEPTH) -> int:
    """The nesting depth of ``data`` (lists and dicts), walked without recursion.

    Parameters
    ----------
    data : object
        Parsed JSON.
    max_depth : int, optional

    Returns
    -------
    int

    Raises
    ------
    ValueError
        Nested deeper than ``max_depth``.

    Examples
    --------
    >>> check_depth({"a": [1, {"b": []}]})
    4
    """
    deepest = 0
    stack = [(data, 1)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict):
            children = node.values()
        elif isinstance(node, list):
            children = node
        else:
            continue
        if depth > max_depth:
            raise ValueError(f"nested deeper than {max_depth} levels")
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in children)
    return deepest


def read_json(path: str | Path, max_bytes: int = MAX_JSON_BYTES, max_depth: int = MAX_JSON_DEPTH) -> Any:
    """The JSON document in the regular file ``path``, within the size and depth limits.

    NaN and infinities (not JSON) are refused too: nwn never writes them.

    Raises
    ------
    FileNotFoundError
        There is no such file.
    JsonFileError
        Anything else that makes it unreadable, with the reason.
    """
    text = read_text(path, max_bytes)

    def constant(name: str) -> Any:
        raise ValueError(f"{name} is not JSON")

    try:
        data = json.loads(text, parse_constant=constant)
    except RecursionError:
        raise JsonFileError(f"{path}: nested deeper than {max_depth} levels") from None
    except ValueError as exc:
        raise JsonFileError(f"{path}: not valid JSON ({exc})") from None
    try:
        check_depth(data, max_depth)
    except ValueError as exc:
        raise JsonFileError(f"{path}: {exc}") from None
    return data
