"""A disk cache of compiled circuits, keyed by the content of everything they were built from.

Compiling neuroWalknet (YAML parsing, validation, flattening, bytecode) takes a few tenths of
a second; loading the pickled result takes a hundredth. An entry is found by the request (the
circuit and overlay paths, the parameter overrides and a fingerprint of this package's code)
and is used only if every file the compilation read still has the content it had then, so an
edited include or overlay, or a changed compiler, compiles afresh.

The cache lives in ``$NWN_CACHE_DIR`` or ``$XDG_CACHE_HOME/nwn`` (default ``~/.cache/nwn``);
``NWN_NO_CACHE=1`` turns it off. An unreadable or corrupt entry is ignored and rewritten;
entries are written to a temporary file and renamed, so a killed process leaves none half
written.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import tempfile
from collections.abc import Iterable, Mapping
from functools import lru_cache
from pathlib import Path

from .compiler import CompiledCircuit

__all__ = ["CACHE_ENV", "DISABLE_ENV", "cache_dir", "compile_cached", "enabled"]

CACHE_ENV = "NWN_CACHE_DIR"
DISABLE_ENV = "NWN_NO_CACHE"
#: Bump when the entry layout changes.
_FORMAT = 1


def enabled() -> bool:
    """Whether the compiled-circuit cache is on.

    It is off when ``NWN_NO_CACHE`` is set to anything but ``""`` or ``"0"``.

    Returns
    -------
    bool
    """
    return os.environ.get(DISABLE_ENV, "") in ("", "0")


def cache_dir() -> Path:
    """The folder of the compiled-circuit entries.

    ``compiled/`` in ``$NWN_CACHE_DIR``, else in ``$XDG_CACHE_HOME/nwn`` (default ``~/.cache/nwn``).

    Returns
    -------
    pathlib.Path
    """
    root = os.environ.get(CACHE_ENV)
    if not root:
        xdg = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        root = str(Path(xdg) / "nwn")
    return Path(root) / "compiled"


@lru_cache(maxsize=1)
def _code_fingerprint() -> str:
    """Hash of this package's sources: a changed compiler never reads an old entry."""
    h = hashlib.sha256()
    root = Path(__file__).parent
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _file_hash(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _request_key(path: Path, overlays: list[Path], params: Mapping[str, float] | None) -> str:
    request = {"format": _FORMAT, "code": _code_fingerprint(), "circuit": str(path),
               "overlays": [str(o) for o in overlays], "params": sorted((params or {}).items())}
    return hashlib.sha256(json.dumps(request, default=str).encode()).hexdigest()


def _read(entry: Path) -> CompiledCircuit | None:
    """The cached circuit if the entry is sound and its files are unchanged, else None."""
    try:
        with open(entry, "rb") as f:
            sources, compiled = pickle.load(f)
        if not isinstance(compiled, CompiledCircuit) or not isinstance(sources, dict):
            return None
        if any(_file_hash(file) != digest for file, digest in sources.items()):
            return None
        return compiled
    except Exception:  # missing, truncated, corrupt or from an incompatible version: compile again
        return None


def _write(entry: Path, compiled: CompiledCircuit, sources: Iterable[str]) -> None:
    try:
        digests = {str(s): _file_hash(s) for s in sources}
        entry.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=entry.parent, prefix=".tmp-", suffix=".pkl")
        try:
            with os.fdopen(fd, "wb") as f:
                pickle.dump((digests, compiled), f, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, entry)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError:
        pass  # a read-only or full cache folder only costs the next compilation


def compile_cached(path: str | Path, overlays: Iterable[str | Path] = (),
                   params: Mapping[str, float] | None = None) -> CompiledCircuit:
    """:func:`nwn_dsl.compile_circuit` through the cache (same arguments, same result).

    Parameters
    ----------
    path, overlays, params:
        As for :func:`~nwn_dsl.api.compile_circuit`.

    Returns
    -------
    CompiledCircuit
        Loaded from the cache when the same request was compiled before from files with the
        same content; compiled (and stored) otherwise. Invalid circuits raise as usual and
        are never stored.
    """
    overlays = [Path(o) for o in overlays]
    if enabled():
        path = Path(path).resolve()
        overlays = [o.resolve() for o in overlays]
        entry = cache_dir() / f"{_request_key(path, overlays, params)}.pkl"
        compiled = _read(entry)
        if compiled is not None:
            return compiled
    from .api import compile_circuit  # the loader, the pydantic schema and the checks: only on a miss

    compiled = compile_circuit(path, overlays, params)
    if not enabled():
        return compiled
    _write(entry, compiled, dict.fromkeys([str(path), *map(str, overlays), *compiled.files, *compiled.overlays]))
    return compiled
