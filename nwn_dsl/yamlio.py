"""Safe YAML reading that remembers where every value came from.

PyYAML's safe loader never constructs Python objects, but it silently keeps the last of
duplicate keys and accepts ``!!`` tags it knows. We compose the node tree ourselves,
reject duplicates and every explicit tag, and return plain data plus an index from the
path of each value (a tuple of keys and list positions) to its location.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import CircuitError, Location, display_path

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
    """Plain data of one YAML document and the location of every value in it."""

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
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


def _convert(node: yaml.Node, path: Path_, index: dict, file: str, constructor) -> Any:
    index[path] = _mark(node, file)
    if node.tag not in _PLAIN_TAGS:
        raise CircuitError(f"YAML tag '{node.tag}' is not allowed: circuits are plain data", _mark(node, file))
    if isinstance(node, yaml.MappingNode):
        result: dict = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise CircuitError("mapping keys must be plain scalars", _mark(key_node, file))
            if key_node.tag not in _PLAIN_TAGS:
                raise CircuitError(f"YAML tag '{key_node.tag}' is not allowed", _mark(key_node, file))
            key = constructor.construct_object(key_node)
            if key == "<<":
                raise CircuitError("YAML merge keys ('<<') are not allowed; write the keys out", _mark(key_node, file))
            if key in result:
                first = index[path + (key,)]
                raise CircuitError(
                    f"duplicate key '{key}' (first defined at line {first.line}); each key may appear once",
                    _mark(key_node, file),
                )
            result[key] = _convert(value_node, path + (key,), index, file, constructor)
            index[path + (key,)] = _mark(key_node, file) if not isinstance(value_node, yaml.ScalarNode) else _mark(value_node, file)
            index[path + (key, "<key>")] = _mark(key_node, file)
        return result
    if isinstance(node, yaml.SequenceNode):
        return [_convert(item, path + (i,), index, file, constructor) for i, item in enumerate(node.value)]
    return constructor.construct_object(node)


def load_yaml(path: str | Path) -> LocatedDocument:
    """Read one YAML file safely; raise :class:`CircuitError` with a location on any problem."""
    path = Path(path)
    file = display_path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CircuitError(f"file not found: {file}", Location(file)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CircuitError(f"cannot read file: {exc}", Location(file)) from None
    return parse_yaml(text, file)


def parse_yaml(text: str, file: str = "<string>") -> LocatedDocument:
    """Parse YAML text (one document) into a :class:`LocatedDocument`."""
    try:
        loader = yaml.SafeLoader(text)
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
    except yaml.YAMLError as exc:
        raise CircuitError(f"YAML error: {exc}", Location(file)) from None
    except (ValueError, TypeError, OverflowError) as exc:
        raise CircuitError(f"YAML value error: {exc}", Location(file)) from None
    return LocatedDocument(data, index, file)
