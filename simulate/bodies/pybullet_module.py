"""PyBullet, imported once without its start-up banner.

The PyBullet extension prints "pybullet build time: ..." (to standard output on a terminal, to
standard error otherwise) when it is first imported, which lands in the middle of a command's
output or a notebook cell. The one import here points file descriptors 1 and 2 at the null
device for that moment, and empties the C library's output buffers before pointing them back.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType

__all__ = ["pybullet"]


def _flush_c_stdio() -> None:
    """Empty the C library's output buffers (where the banner may wait) while they still go nowhere."""
    import ctypes

    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


def _quiet_import() -> ModuleType:
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    try:
        with open(os.devnull, "wb") as null:
            for fd in saved:
                os.dup2(null.fileno(), fd)
            import pybullet

            _flush_c_stdio()
    finally:
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
    return pybullet


pybullet = _quiet_import()
