"""A disk cache of compiled circuits that can only hold what it claims.

Compiling neuroWalknet (YAML parsing, validation, flattening, bytecode) takes a few tenths of
a second; reading a cached entry takes a few milliseconds. Circuit files and cache folders
travel between machines, so an entry is never trusted:

* **Nothing in it can run code.** An entry is a ``.npz`` file of plain arrays (read with
  ``allow_pickle=False``, uncompressed members only) plus JSON (:mod:`nwn_dsl.codec`, which
  builds only the language's own dataclasses); the circuit's graph is JSON too, decoded on
  first use, so a run from the cache imports neither networkx nor the schema.
* **It holds what the request asks for.** The entry is found by a hash of the request (circuit
  and overlay paths, parameter overrides, the fingerprint of this package's code and the
  Python, NumPy and SciPy versions) and carries a *key*: the SHA-256 of that request, of the
  path and content hash of every file the compilation read, and of every stored byte. Before
  use the key is computed again from the present request, the present content of those files
  and the bytes read; an entry copied from another request (a ``--set NAME=VALUE`` run given the base
  circuit's entry), an edited include, a changed compiler or a flipped byte gives another key.
* **A bad entry costs one compilation.** A missing, truncated, foreign, oversized or
  mismatching entry (or one that is a pipe or a folder) is compiled afresh and replaced
  atomically (written to a temporary file, then renamed); it never stops the command.

The key protects against accidents, copies and stale entries; someone who can write the cache
folder and computes the hashes can plant a circuit, as they could edit the circuit files.

The cache lives in ``$NWN_CACHE_DIR`` or ``$XDG_CACHE_HOME/nwn`` (default ``~/.cache/nwn``);
``NWN_NO_CACHE=1`` turns it off.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import os
import sys
import tempfile
import zipfile
from collections.abc import Iterable, Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import scipy
import scipy.sparse as sp

from . import bytecode as bc
from . import codec
from .compiler import CompiledCircuit
from .inputs import InputFileError, read_input_file

__all__ = ["CACHE_ENV", "DISABLE_ENV", "MAX_ENTRY_BYTES", "cache_dir", "compile_cached", "enabled"]

CACHE_ENV = "NWN_CACHE_DIR"
DISABLE_ENV = "NWN_NO_CACHE"
#: Entries larger than this are not read (neuroWalknet's is about 1.5 MB).
MAX_ENTRY_BYTES = 256 * 1024 * 1024
#: Bump when the entry layout changes.
_FORMAT = 2
#: The members of an entry: JSON, the deflated graph JSON and one ``arrays-DTYPE.npy`` per dtype.
_META = "meta.json"
_GRAPH = "graph.json.z"
_BLOB, _NPY = "arrays-", ".npy"
_MAX_MEMBERS = 4096
#: Array kinds an entry may hold: booleans, integers and floats in the machine's byte order.
_ARRAY_KINDS = frozenset("biuf")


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


def _digest(value: Any) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _request(path: Path, overlays: list[Path], params: Mapping[str, float] | None) -> dict | None:
    """Everything a compilation depends on besides the files it reads; None when it cannot be keyed."""
    params = dict(params or {})
    if not all(isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool)
               for k, v in params.items()):
        return None
    return {"format": _FORMAT, "code": _code_fingerprint(),
            "versions": [list(sys.version_info[:3]), np.__version__, scipy.__version__],
            "circuit": str(path), "overlays": [str(o) for o in overlays],
            "params": [[k, v if type(v) in (int, float) else float(v)] for k, v in sorted(params.items())]}


def _key(request: dict, files: Mapping[str, str], payload: str) -> str:
    return _digest({"request": request, "files": dict(files), "payload": payload})


def _payload_digest(members: Mapping[str, bytes]) -> str:
    """SHA-256 over the names and stored bytes of every member but the metadata."""
    h = hashlib.sha256()
    for name in sorted(members):
        h.update(name.encode() + b"\0" + len(members[name]).to_bytes(8, "little"))
        h.update(members[name])
    return h.hexdigest()


def _file_digests(files: Iterable[str]) -> dict[str, str]:
    return {f: hashlib.sha256(read_input_file(f)).hexdigest() for f in files}


# ----------------------------------------------------------------------------- writing


def _npy(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.ascontiguousarray(array), allow_pickle=False)
    return buf.getvalue()


def _fields(compiled: CompiledCircuit) -> tuple[dict[str, np.ndarray], dict]:
    """The circuit's arrays by name, and the layout and plain values of its other fields.

    Raises TypeError for a field this layout cannot store exactly (the entry is then not written).
    """
    arrays: dict[str, np.ndarray] = {}
    layout: dict[str, Any] = {"sparse": {}, "programs": {}, "values": {}}
    for f in dataclasses.fields(compiled):
        if f.name in ("graph", "_index"):
            continue
        value = getattr(compiled, f.name)
        if isinstance(value, np.ndarray):
            arrays[f.name] = value
        elif sp.issparse(value):
            if type(value) is not sp.csr_matrix:
                raise TypeError(f"cannot store a {type(value).__name__}")
            for part in ("data", "indices", "indptr"):
                arrays[f"{f.name}.{part}"] = getattr(value, part)
            layout["sparse"][f.name] = list(value.shape)
        elif isinstance(value, dict) and value and all(type(p) is bc.Program for p in value.values()):
            for phase, program in value.items():
                for part, array in zip(("code", "index", "consts"), program.arrays()):
                    arrays[f"{f.name}.{phase}.{part}"] = array
                layout["programs"].setdefault(f.name, {})[phase] = [program.max_lanes, program.max_registers]
        else:
            layout["values"][f.name] = value
    return arrays, layout


def _pack(arrays: Mapping[str, np.ndarray]) -> tuple[dict[str, np.ndarray], dict[str, list]]:
    """The arrays concatenated into one flat array per dtype (a few members read fast), and
    where each one lies: name -> [dtype, offset, shape]."""
    blobs: dict[str, list[np.ndarray]] = {}
    places: dict[str, list] = {}
    for name, array in arrays.items():
        if array.dtype.kind not in _ARRAY_KINDS:
            raise TypeError(f"cannot store the {array.dtype} array {name}")
        dtype = array.dtype.name
        parts = blobs.setdefault(dtype, [])
        places[name] = [dtype, sum(p.size for p in parts), list(array.shape)]
        parts.append(np.ascontiguousarray(array).reshape(-1))
    return {dtype: np.concatenate(parts) for dtype, parts in blobs.items()}, places


def _encode(compiled: CompiledCircuit, request: dict, files: Mapping[str, str]) -> bytes:
    arrays, layout = _fields(compiled)
    blobs, layout["arrays"] = _pack(arrays)
    members = {f"{_BLOB}{dtype}{_NPY}": _npy(blob) for dtype, blob in blobs.items()}
    members[_GRAPH] = codec.pack_graph(compiled.graph)
    payload = _payload_digest(members)
    meta = {"format": _FORMAT, "key": _key(request, files, payload), "files": dict(files), "layout": layout}
    members[_META] = codec.dumps(meta)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_STORED) as z:
        for name in sorted(members):
            z.writestr(zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0)), members[name])
    return buf.getvalue()


def _write(entry: Path, data: bytes) -> None:
    try:
        entry.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=entry.parent, prefix=".tmp-", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, entry)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError:
        pass  # a read-only or full cache folder only costs the next compilation


# ----------------------------------------------------------------------------- reading


def _array(raw: bytes) -> np.ndarray:
    array = np.lib.format.read_array(io.BytesIO(raw), allow_pickle=False)
    if array.dtype.kind not in _ARRAY_KINDS or not array.dtype.isnative:
        raise ValueError(f"unexpected {array.dtype} array")
    return array


def _members(data: bytes) -> dict[str, bytes]:
    """The stored bytes of every member; ValueError unless they are an entry's, uncompressed."""
    with zipfile.ZipFile(io.BytesIO(data), metadata_encoding="ascii") as z:  # names are ASCII: no cp437 codec
        infos = z.infolist()
        if len(infos) > _MAX_MEMBERS or any(
                i.compress_type != zipfile.ZIP_STORED or i.file_size > len(data) or not (
                    i.filename in (_META, _GRAPH) or i.filename.startswith(_BLOB) and i.filename.endswith(_NPY))
                for i in infos):
            raise ValueError("not an entry of this cache")
        members = {i.filename: z.read(i) for i in infos}
    if len(members) != len(infos):
        raise ValueError("a member is stored twice")
    return members


def _decode(data: bytes, request: dict) -> CompiledCircuit | None:
    """The circuit of an entry whose key matches ``request`` and the files as they are now, else None."""
    members = _members(data)
    meta = codec.loads(members.pop(_META))
    if not isinstance(meta, dict) or meta.get("format") != _FORMAT or not isinstance(meta.get("files"), dict):
        return None
    try:
        files = _file_digests(meta["files"])
    except InputFileError:
        return None  # a file it was built from is gone or unreadable: compiling says which
    if meta["key"] != _key(request, files, _payload_digest(members)):
        return None
    packed_graph = members.pop(_GRAPH)
    blobs = {name[len(_BLOB):-len(_NPY)]: _array(raw) for name, raw in members.items()}
    if any(b.ndim != 1 or b.dtype.name != dtype for dtype, b in blobs.items()):
        return None
    arrays = {}
    for name, (dtype, offset, shape) in meta["layout"]["arrays"].items():
        size = math.prod(shape)
        if not 0 <= offset <= offset + size <= blobs[dtype].size:
            return None
        arrays[name] = blobs[dtype][offset:offset + size].reshape(shape).copy()
    return _assemble(meta["layout"], arrays, packed_graph)


def _assemble(layout: dict, arrays: dict[str, np.ndarray], packed_graph: bytes) -> CompiledCircuit | None:
    """The circuit from its arrays and plain values, or None unless they are exactly its fields."""
    parts: dict[str, Any] = {}
    for name, shape in layout["sparse"].items():
        data, indices, indptr = (arrays.pop(f"{name}.{part}") for part in ("data", "indices", "indptr"))
        parts[name] = sp.csr_matrix((data, indices, indptr), shape=tuple(shape), copy=False)
    for name, phases in layout["programs"].items():
        parts[name] = {phase: bc.Program(arrays.pop(f"{name}.{phase}.code").tolist(),
                                         arrays.pop(f"{name}.{phase}.index").tolist(),
                                         arrays.pop(f"{name}.{phase}.consts").tolist(), int(lanes), int(registers))
                       for phase, (lanes, registers) in phases.items()}
    parts.update(arrays)
    parts.update(layout["values"])
    parts["_index"] = {n: i for i, n in enumerate(parts["names"])}
    if set(parts) | {"graph"} != {f.name for f in dataclasses.fields(CompiledCircuit)}:
        return None
    return CompiledCircuit.with_lazy_graph(parts, packed_graph)


def _read(entry: Path, request: dict) -> CompiledCircuit | None:
    """The cached circuit if the entry is sound and matches the request, else None."""
    try:
        data = read_input_file(entry, MAX_ENTRY_BYTES)
    except InputFileError:
        return None
    try:
        return _decode(data, request)
    except Exception:  # truncated, corrupt, foreign or from another version (nothing in it can run code)
        return None


def _resolved(path: str | Path) -> Path | None:
    try:
        return Path(path).resolve()
    except (OSError, RuntimeError, ValueError):  # a symbolic link loop: compiling reports it with its location
        return None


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
        Read from the cache when an entry for this request exists whose key matches the files
        as they are now; compiled (and stored) otherwise. Invalid circuits raise as usual and
        are never stored.
    """
    overlays = [Path(o) for o in overlays]
    request, entry = None, None
    if enabled():
        resolved = [_resolved(p) for p in (path, *overlays)]
        if None not in resolved:
            path, *overlays = resolved
            request = _request(path, overlays, params)
    if request is not None:
        entry = cache_dir() / f"{_digest(request)}.npz"
        compiled = _read(entry, request)
        if compiled is not None:
            return compiled
    from .api import compile_circuit  # the loader, the pydantic schema and the checks: only on a miss
    from .yamlio import recorded_reads

    with recorded_reads() as reads:
        compiled = compile_circuit(path, overlays, params)
    if entry is not None and None not in reads.values():
        try:
            data = _encode(compiled, request, reads)
        except (TypeError, ValueError, RecursionError):
            return compiled  # what this layout cannot store exactly (or nested too deeply) is compiled every time
        _write(entry, data)
    return compiled
