"""Reading an input file only when it is a regular file of bounded size.

Circuit files, includes, overlays (and every other file the language reads) travel between
people. A path may name a named pipe (reading blocks until someone writes), a device such as
``/dev/zero`` (reading never ends), a symbolic link loop or a file of gigabytes. The file is
therefore looked at with ``stat`` before it is opened: only a regular file below
:data:`MAX_INPUT_BYTES` is opened, without blocking, checked again on the open descriptor
(it may have been swapped in between) and read up to the limit.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

__all__ = ["MAX_INPUT_BYTES", "InputFileError", "input_file_problem", "read_input_file"]

#: The largest input file nwn reads (bytes): the largest file of circuits/ is about 27 kB, and
#: parsing a 1 MiB document of the worst shape (a flat list of half a million numbers) takes about 6 s.
#: A circuit bigger than this is split into included files.
MAX_INPUT_BYTES = 1024 * 1024

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))
_WHAT_TO_DO = "nwn reads only regular files: save the content to a file and give its path"


class InputFileError(ValueError):
    """An input file that cannot be read: missing, not a regular file, too large or unreadable.

    ``str()`` is a one-line reason without the file name (the caller's location names it).

    Attributes
    ----------
    missing : bool
        The file does not exist (as against the other cases).
    """

    def __init__(self, reason: str, missing: bool = False) -> None:
        super().__init__(reason)
        self.missing = missing


def _size_problem(size: int, limit: int) -> str:
    return (f"the file is {size} bytes, more than the {limit} bytes nwn reads from one input file; "
            "split it into included files")


def _kind_problem(mode: int, size: int, limit: int) -> str | None:
    for test, kind in _KINDS:
        if test(mode):
            return f"cannot read {kind}; {_WHAT_TO_DO}"
    if not stat.S_ISREG(mode):
        return f"cannot read a special file; {_WHAT_TO_DO}"
    return _size_problem(size, limit) if size > limit else None


def _stat_error(exc: OSError) -> InputFileError:
    if exc.errno == errno.ELOOP:
        return InputFileError("cannot read a symbolic link loop (the link leads back to itself); "
                              "point the link at a regular file")
    if exc.errno in (errno.ENOENT, errno.ENOTDIR):
        return InputFileError("file not found", missing=True)
    return InputFileError(f"cannot read the file: {exc.strerror or exc}")


def input_file_problem(path: str | Path, limit: int = MAX_INPUT_BYTES) -> InputFileError | None:
    """Why ``path`` cannot be read as an input file, or None when it can (nothing is opened).

    Examples
    --------
    >>> str(input_file_problem("/dev/null"))
    'cannot read a character device; nwn reads only regular files: save the content to a file and give its path'
    >>> input_file_problem("no/such/file.yaml").missing
    True
    """
    try:
        st = os.stat(path)
    except OSError as exc:
        return _stat_error(exc)
    except ValueError as exc:  # a NUL byte in the name
        return InputFileError(f"not a usable file name ({exc})")
    problem = _kind_problem(st.st_mode, st.st_size, limit)
    return None if problem is None else InputFileError(problem)


def read_input_file(path: str | Path, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes.

    Raises
    ------
    InputFileError
        The file is missing, a folder, pipe, device, socket or symbolic link loop, larger than
        ``limit``, or unreadable. Nothing blocks: a pipe is refused before it is opened, and the
        descriptor is opened non-blocking in case one was put in the file's place meanwhile.
    """
    problem = input_file_problem(path, limit)
    if problem is not None:
        raise problem
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise _stat_error(exc) from None
    try:
        st = os.fstat(fd)
        problem = _kind_problem(st.st_mode, st.st_size, limit)
        if problem is not None:
            raise InputFileError(problem)
        chunks, total = [], 0
        while total <= limit:  # the size stat reports first (one read), then whatever the file grew by
            chunk = os.read(fd, min(st.st_size, limit) + 1 if not chunks else min(limit + 1 - total, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        raise InputFileError(f"cannot read the file: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    data = chunks[0] if len(chunks) == 1 else b"".join(chunks)
    if len(data) > limit:
        raise InputFileError(_size_problem(len(data), limit))
    return data
