"""Turning raw items into schema records and parsed expressions, with located problems.

Pydantic reports a bad field by a path that mixes the keys of the data with the names of
the union members it tried (``('init', 'function-after[...]', 'int')``). The path is walked
against the item's own data, so the problem points at the value as written, whatever keys a
document uses.
"""

from __future__ import annotations

from types import UnionType
from typing import Any, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from . import expr as ex
from .errors import Location, ProblemList, shorten, suggest
from .model import Expression
from .raw import Item

__all__ = ["parse_expression", "validate_spec"]


def _data_path(data: Any, loc: tuple) -> tuple[tuple, list[str]]:
    """The part of a pydantic error path that exists in ``data``, and the field names after it."""
    path: list = []
    node = data
    rest: list[str] = []
    for p in loc:
        if isinstance(node, dict) and p in node:
            path.append(p)
            node = node[p]
        elif isinstance(node, (list, tuple)) and isinstance(p, int) and 0 <= p < len(node):
            path.append(p)
            node = node[p]
        elif isinstance(p, str) and p.isidentifier() and p not in _TYPE_TAGS:
            rest.append(p)
    return tuple(path), rest


_TYPE_TAGS = {"str", "int", "float", "bool", "none", "list", "dict", "tuple"}


def _shown(value: Any) -> str:
    if isinstance(value, (dict, list)) or value is None:
        return ""
    return f" (got {shorten(repr(value), 60)})"


_EXPECTED = {"int_type": "an integer", "float_type": "a number", "string_type": "a string (an expression or a name)",
             "dict_type": "a mapping", "list_type": "a list", "tuple_type": "a list", "bool_type": "true or false"}


def _merged(errors: list[dict], data: Any) -> list[tuple[tuple, list[str], dict]]:
    """Pydantic errors with data paths; the type errors of one union become one ``expected ...`` error.

    A union reports every member it tried. When one member got further (an error deeper in the
    value), the members that failed on the type say nothing useful and are dropped.
    """
    located = [(*_data_path(data, e["loc"]), e) for e in errors]
    deeper = [path for path, _, e in located if e["type"] not in _EXPECTED]
    result: list[tuple[tuple, list[str], dict]] = []
    expected: dict[tuple, tuple[list[str], dict, list[str]]] = {}
    for path, rest, e in located:
        if e["type"] not in _EXPECTED:
            result.append((path, rest, e))
        elif not any(d[:len(path)] == path for d in deeper):
            _, _, words = expected.setdefault(path, (rest, e, []))
            if _EXPECTED[e["type"]] not in words:
                words.append(_EXPECTED[e["type"]])
    for path, (rest, e, words) in expected.items():
        if "a number" in words and "an integer" in words:
            words.remove("an integer")
        result.append((path, rest, {**e, "type": "expected", "msg": "expected " + " or ".join(words)}))
    return result


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models an annotation holds (``Model``, ``Model | None``, ``list[Model]``, ``dict[str, Model]``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in get_args(annotation) for m in _models_in(arg)]


def _model_at(model: type[BaseModel], path: tuple) -> type[BaseModel]:
    """The nested model whose keys the value at ``path`` has (``model`` itself where none is found),
    so that an unknown key is compared with the keys allowed where it stands."""
    current = model
    pending: list[type[BaseModel]] = []
    for key in path:
        field = current.model_fields.get(key) if isinstance(key, str) and not pending else None
        if field is not None:
            pending = _models_in(field.annotation)
            if len(pending) == 1 and get_origin(field.annotation) in (None, Union, UnionType):
                current, pending = pending[0], []
            continue
        if pending:  # a key or index into a dict or list of models
            current, pending = pending[0], []
            continue
        return model
    return current


def validate_spec(model: type[BaseModel], item: Item, kind: str, problems: ProblemList):
    """``model`` validated from ``item.data``, or None after adding every problem, located.

    Parameters
    ----------
    model : type of pydantic.BaseModel
    item : Item
        The value and where it is.
    kind : str
        What it is, for messages (``"unit"``).
    problems : ProblemList

    Returns
    -------
    pydantic.BaseModel or None
    """
    try:
        return model.model_validate(item.data)
    except ValidationError as err:
        name = item.data.get("name") if isinstance(item.data, dict) else None
        what = f"{kind} '{shorten(name, 60)}'" if isinstance(name, str) and name else kind
        for path, rest, e in _merged(err.errors(), item.data):
            field_name = ".".join(str(p) for p in path + tuple(rest))
            if e["type"] == "extra_forbidden" and path:
                owner = _model_at(model, path[:-1])
                allowed = list(owner.model_fields) + [f.alias for f in owner.model_fields.values() if f.alias]
                problems.add(item.locate(*path, "<key>"),
                             f"{what}: unknown key '{shorten(str(path[-1]), 60)}'{suggest(str(path[-1]), allowed)}")
            elif e["type"] == "missing":
                problems.add(item.locate(*path), f"{what}: missing required field '{field_name}'")
            else:
                msg = e["msg"].removeprefix("Value error, ")
                where = f"field '{field_name}': " if field_name else ""
                problems.add(item.locate(*path), f"{what}: {where}{msg}{_shown(e.get('input'))}")
        return None


def parse_expression(value: Any, loc: Location, what: str, problems: ProblemList) -> Expression | None:
    """``value`` parsed as an :class:`Expression`, or None after adding the located problem.

    Parameters
    ----------
    value : object
        A number or the text of an expression.
    loc : Location
        Where it is.
    what : str
        For messages (``"iapp of unit 'a'"``).
    problems : ProblemList

    Returns
    -------
    Expression or None
    """
    try:
        node = ex.parse(value)
    except ex.ExpressionError as exc:
        col = loc.column + exc.offset if isinstance(value, str) and loc.line else loc.column
        shown = shorten(value if isinstance(value, str) else repr(value), 80)
        problems.add(Location(loc.file, loc.line, col), f"{what}: {exc} in '{shown}'")
        return None
    return Expression(node, str(value), loc)
