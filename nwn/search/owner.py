"""Which process owns a running trial, and whether that process is still alive.

A killed ``nwn search`` leaves its trials RUNNING in the study database. The next call
recognises them as its own to finish when their owner, a process of this host, no longer runs:
the token records host name, process id and (on Linux) the process's start time, so a
recycled process id is not mistaken for the owner. Trials of a process on another host are
left alone (it may still be working).
"""

from __future__ import annotations

import os
import socket

__all__ = ["alive", "owner_token"]


def _stat(pid: int) -> list[str]:
    """The fields of ``/proc/PID/stat`` after the command name (state first), or ``[]``."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            return fh.read().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return []


def _start_time(pid: int) -> str:
    """The process's start time in clock ticks since boot (``/proc/PID/stat`` field 22), or ``""``."""
    fields = _stat(pid)
    return fields[19] if len(fields) > 19 else ""


def owner_token(pid: int | None = None) -> str:
    """``host:pid:start`` of this process (or of ``pid``).

    Examples
    --------
    >>> token = owner_token()
    >>> token.split(":")[1] == str(os.getpid()), alive(token)
    (True, True)
    """
    pid = os.getpid() if pid is None else pid
    return f"{socket.gethostname()}:{pid}:{_start_time(pid)}"


def alive(token: str) -> bool | None:
    """Whether the owning process still runs: True, False, or None (another host: unknown).

    Parameters
    ----------
    token : str
        An :func:`owner_token`.

    Returns
    -------
    bool or None
        False when no process has the id, it is a zombie, or its start time differs from the
        token's (the id was recycled); None for another host or a token without a process id.

    Examples
    --------
    >>> alive(owner_token()), alive("no-such-host.invalid:1234:5678")
    (True, None)
    """
    host, _, rest = token.partition(":")
    pid_text, _, start = rest.partition(":")
    if host != socket.gethostname() or not pid_text.isdigit():
        return None
    pid = int(pid_text)
    if pid <= 0:  # no process has it (os.kill(0, ...) would signal our own process group)
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    fields = _stat(pid)
    if fields and fields[0] in ("Z", "X"):  # a killed process not yet reaped by its parent
        return False
    return not start or _start_time(pid) == start
