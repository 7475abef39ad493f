"""Safe YAML reading that remembers where every value came from.

PyYAML's safe loader never constructs Python objects, but it silently keeps the last of
duplicate keys and accepts ``!!`` tags it knows. We compose the node tree ourselves,
reject duplicates and every explicit tag, and return plain data plus an index from the
path of each value (a tuple of keys and list positions) to its location.

Only a regular file below :data:`~nwn_dsl.inputs.MAX_INPUT_BYTES` is read (a pipe, a device
or a symbolic link loop is refused before it is opened). Parsed documents are cached by file
name and content, so that a sweep or a fuzzing round that compiles many variants of one tree
parses each unchanged file once. A document is therefore read-only: the loader and the
overlays copy every mapping they change. Inside :func:`recorded_reads` every file read is
noted with the SHA-256 of the bytes parsed (the compiled-circuit cache keys on them).
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import yaml

from .errors import CircuitError, Location, display_path
from .inputs import InputFileError, read_input_file

__all__ = ["LocatedDocument", "load_yaml", "parse_yaml", "recorded_reads"]

__all__ = ["LocatedDocument", "Path_", "load_yaml", "parse_yaml"]

Path_ = tuple[Any, ...]

_PLAIN_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:map",
    "tag:yaml.org,2002:seq",
}


class LocatedDocument:
    r"""The plain data of one YAML document and the location of every value in it.

    Parameters
    ----------
    data : object
        Dicts, lists and scalars.
    index : dict of tuple to Location
        Path of keys and indices → where the value was written.
    file : str

    Examples
    --------
    >>> doc = parse_yaml("units:\n  - {name: a, cm: 4}\n", "m.yaml")
    >>> doc.data["units"][0]["cm"], str(doc.locate(("units", 0, "cm")))
    (4, 'm.yaml:2:19')
    """

    def __init__(self, data: Any, index: dict[Path_, Location], file: str):
        self.data = data
        self.index = index
        self.file = file

    def locate(self, path: Path_) -> Location:
        """Location of the value at ``path``, or of its nearest located ancestor."""
        path = tuple(path)
        while path:
            if path in self.index:
                return self.index[path]
            path = path[:-1]
        return self.index.get((), Location(self.file, 1, 1))


def _mark(node: yaml.Node, file: str) -> Location:
    # A quoted scalar is located at its first character, not at the quote, so that positions
    # inside an expression (column + offset) point at the right character.
    quoted = isinstance(node, yaml.ScalarNode) and node.style in ("'", '"')
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1 + quoted)


def _convert(node: yaml.Node, path: Path_, index: dict, file: str, constructor) -> Any:
    index[path] = _mark(node, file)
    if node.tag not in _PLAIN_TAGS:
        raise CircuitError(f"YAML tag '{node.tag}' is not allowed: circuits are plain data", _mark(node, file))
    if isinstance(node, yaml.MappingNode):
        result: dict = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise CircuitError("mapping keys must be plain scalars", _mark(key_node, file))
            if key_node.tag == "tag:yaml.org,2002:merge":
                raise CircuitError("YAML merge keys ('<<') are not allowed; write the keys out", _mark(key_node, file))
            if key_node.tag not in _PLAIN_TAGS:
                raise CircuitError(f"YAML tag '{key_node.tag}' is not allowed", _mark(key_node, file))
            key = constructor.construct_object(key_node)
            if isinstance(key, bool) or key is None:
                raise CircuitError(f"key '{key_node.value}' reads as YAML {'null' if key is None else 'boolean'} "
                                   f"{key!r}; quote it (\"{key_node.value}\") to use it as a name",
                                   _mark(key_node, file))
            if key == "<<":
                raise CircuitError("YAML merge keys ('<<') are not allowed; write the keys out", _mark(key_node, file))
            if key in result:
                first = index[path + (key,)]
                raise CircuitError(
                    f"duplicate key '{key}' (first defined at line {first.line}); each key may appear once",
                    _mark(key_node, file),
                )
            result[key] = _convert(value_node, path + (key,), index, file, constructor)
            scalar = isinstance(value_node, yaml.ScalarNode)
            index[path + (key,)] = _mark(value_node if scalar else key_node, file)
            index[path + (key, "<key>")] = _mark(key_node, file)
        return result
    if isinstance(node, yaml.SequenceNode):
        return [_convert(item, path + (i,), index, file, constructor) for i, item in enumerate(node.value)]
    try:
        return constructor.construct_object(node)
    except (ValueError, TypeError, OverflowError, yaml.constructor.ConstructorError) as exc:
        raise CircuitError(f"YAML value error: {exc}", _mark(node, file)) from None


def load_yaml(path: str | Path) -> LocatedDocument:
    """Read one YAML file safely.

    The safe loader additionally rejects every explicit tag, alias, merge key and duplicate key;
    nothing in the file is executed. Documents are cached by file name and content.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    LocatedDocument

    Raises
    ------
    CircuitError
        The file cannot be read, is not UTF-8, or is not such a YAML document (located).
    """
    path = Path(path)
    file = display_path(path)
    try:
        data = read_input_file(path)
    except InputFileError as exc:
        raise CircuitError(f"file not found: {file}" if exc.missing else str(exc), Location(file)) from None
    _record(path, data)
    key = (file, data)
    cached = _DOCUMENTS.get(key)
    if cached is not None:
        _DOCUMENTS.move_to_end(key)
        return cached
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[:exc.start]
        line, column = before.count(b"\n") + 1, exc.start - (before.rfind(b"\n") + 1) + 1
        raise CircuitError(f"the file is not UTF-8 text: byte 0x{data[exc.start]:02x} cannot be decoded "
                           f"({exc.reason}); circuit files are UTF-8", Location(file, line, column)) from None
    doc = parse_yaml(text, file)
    if len(data) <= _CACHE_MAX_BYTES:
        _DOCUMENTS[key] = doc
        if len(_DOCUMENTS) > _CACHE_ENTRIES:
            _DOCUMENTS.popitem(last=False)
    return doc


_DOCUMENTS: OrderedDict[tuple[str, bytes], LocatedDocument] = OrderedDict()
_CACHE_ENTRIES = 128
_CACHE_MAX_BYTES = 256 * 1024
_READ_LOGS: dict[int, dict[str, str | None]] = {}  # by id: blocks may hold equal logs


@contextmanager
def recorded_reads() -> Iterator[dict[str, str | None]]:
    """Note every file :func:`load_yaml` reads inside the block.

    Blocks may nest or run in several threads; each notes every read made while it is open.

    Yields
    ------
    dict
        The resolved path of each file read → the SHA-256 of the bytes that were parsed, or
        None when the file was read twice with different contents (it changed meanwhile).
    """
    log: dict[str, str | None] = {}
    _READ_LOGS[id(log)] = log
    try:
        yield log
    finally:
        del _READ_LOGS[id(log)]


def _record(path: Path, data: bytes) -> None:
    if not _READ_LOGS:
        return
    name, digest = str(path.resolve()), hashlib.sha256(data).hexdigest()
    for log in list(_READ_LOGS.values()):
        log[name] = digest if log.get(name, digest) == digest else None


_SCAN_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # only scans tokens; fast when libyaml is present


def _reject_tags_and_aliases(text: str, file: str) -> None:
    """Reject every explicit tag (``!!str`` too: it is indistinguishable from a plain value once
    composed), and anchors / aliases (they can nest a document into itself)."""
    for token in yaml.scan(text, Loader=_SCAN_LOADER):
        if isinstance(token, yaml.TagToken):
            handle, suffix = token.value
            raise CircuitError(f"YAML tag '{(handle or '') + suffix}' is not allowed: circuits are plain data",
                               _mark_of(token.start_mark, file))
        if isinstance(token, (yaml.AnchorToken, yaml.AliasToken)):
            what = "anchors ('&')" if isinstance(token, yaml.AnchorToken) else "aliases ('*')"
            raise CircuitError(f"YAML {what} are not allowed; write the values out", _mark_of(token.start_mark, file))


def _mark_of(mark, file: str) -> Location:
    return Location(file, mark.line + 1, mark.column + 1)


def _position_location(text: str, position: int, file: str) -> Location:
    before = text[:position]
    return Location(file, before.count("\n") + 1, position - (before.rfind("\n") + 1) + 1)


def parse_yaml(text: str, file: str = "<string>") -> LocatedDocument:
    r"""Parse YAML text (one document) into a :class:`LocatedDocument`.

    Parameters
    ----------
    text : str
    file : str, optional
        For locations.

    Returns
    -------
    LocatedDocument

    Raises
    ------
    CircuitError
        A syntax error, a tag, an alias, a merge key or a duplicate key, located.

    Examples
    --------
    >>> try:
    ...     parse_yaml("a: 1\na: 2\n", "x.yaml")
    ... except CircuitError as exc:
    ...     print(str(exc)[:40])
    x.yaml:2:1: duplicate key 'a' (first def
    """
    try:
        _reject_tags_and_aliases(text, file)
        loader = _SCAN_LOADER(text)
        try:
            node = loader.get_single_node()
            if node is None:
                raise CircuitError("the document is empty", Location(file, 1, 1))
            index: dict[Path_, Location] = {}
            data = _convert(node, (), index, file, loader)
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        loc = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        raise CircuitError(f"YAML syntax error: {exc.problem or exc.context}", loc) from None
    except yaml.reader.ReaderError as exc:
        char = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        raise CircuitError(f"YAML error: character {char} is not allowed ({exc.reason})",
                           _position_location(text, exc.position, file)) from None
    except yaml.YAMLError as exc:
        raise CircuitError(f"YAML error: {exc}", Location(file, 1, 1)) from None
    except (ValueError, TypeError, OverflowError) as exc:
        raise CircuitError(f"YAML value error: {exc}", Location(file, 1, 1)) from None
    except RecursionError:
        raise CircuitError("the document is nested too deeply", Location(file, 1, 1)) from None
    return LocatedDocument(data, index, file)
