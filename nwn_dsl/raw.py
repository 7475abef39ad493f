"""Raw circuit items as read from YAML, before validation.

Reading happens in three steps that all work on plain dictionaries: documents are read
and their includes merged (:mod:`nwn_dsl.loader`), ``for`` templates are expanded, and
overlays patch items by name (:mod:`nwn_dsl.overlay`). Every item remembers where each
of its fields was written, so that validation errors can point at the right line.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, field
from typing import Any

from .errors import CircuitError, Location, shorten
from .expr import ExpressionError, constant_value
from .ranges import TEMPLATE_INDEX
from .yamlio import LocatedDocument

__all__ = [
    "Item", "MAX_TEMPLATE_ENTRIES", "RawCircuit", "RawModule", "RawSynapse", "Source", "Value", "expand_templates",
    "parse_synapse_key", "synapse_key",
]


@dataclass
class Source:
    """A place in a document: the document and the path of a value in it.

    Attributes
    ----------
    doc : LocatedDocument
    path : tuple
        Keys and indices from the document's root.
    """

    doc: LocatedDocument
    path: tuple

    def locate(self, *sub) -> Location:
        return self.doc.locate(self.path + tuple(sub))

    def child(self, *sub) -> Source:
        return Source(self.doc, self.path + tuple(sub))


@dataclass
class Item:
    """One named entry (unit, condition, ...) as read, with the source of each of its fields.

    Attributes
    ----------
    data : dict
    source : Source
    field_sources : dict of str to Source
        Fields set by an overlay point at the overlay.
    """

    data: dict
    source: Source
    field_sources: dict[str, Source] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.data.get("name", "")

    def locate(self, *path) -> Location:
        if path and path[0] in self.field_sources:
            return self.field_sources[path[0]].locate(*path[1:])
        return self.source.locate(*path)


@dataclass
class Value:
    """A single value (a parameter, an alias, a synapse weight) and where it was written.

    Attributes
    ----------
    value : object
    source : Source
    """

    value: Any
    source: Source

    def locate(self, *sub) -> Location:
        return self.source.locate(*sub)


@dataclass
class RawSynapse:
    """A synapse as read: its ends, sign and weight, unvalidated.

    Attributes
    ----------
    pre, post : str
    sign : str
        ``excitatory`` (``->``) or ``inhibitory`` (``-|``).
    weight : object
    source : Source
    """
    pre: str
    post: str
    sign: str
    weight: Any
    source: Source

    @property
    def key(self) -> str:
        return synapse_key(self.pre, self.post, self.sign)

    def locate(self) -> Location:
        return self.source.locate()


@dataclass
class RawModule:
    """All parts of one module (or of the circuit's global scope) merged together, unvalidated.

    Attributes
    ----------
    name : str
    source : Source or None
    params, ports, aliases : dict of str to Value
    units, conditions, injections, outputs : dict of str to Item
    synapses : dict of str to RawSynapse
        Keyed by :func:`synapse_key`.
    description : str
    """

    name: str
    source: Source | None = None
    params: dict[str, Value] = field(default_factory=dict)
    ports: dict[str, Value] = field(default_factory=dict)
    units: dict[str, Item] = field(default_factory=dict)
    synapses: dict[str, RawSynapse] = field(default_factory=dict)
    aliases: dict[str, Value] = field(default_factory=dict)
    conditions: dict[str, Item] = field(default_factory=dict)
    injections: dict[str, Item] = field(default_factory=dict)
    outputs: dict[str, Item] = field(default_factory=dict)
    description: str = ""


@dataclass
class RawCircuit:
    """A circuit as read from its files (and overlays), before validation.

    Attributes
    ----------
    name : str
    source : Source
    root : object
        The top-level document's data.
    files : list of str
        Every file read.
    description : str
    dynamics, recordings : Item or None
    scope : RawModule
        The global scope.
    modules : dict of str to RawModule
    instances : list of Item
    relations, couplings : dict of str to Item
    run : dict of str to Value
        The merged ``run:`` settings.
    overlays : list of str
    """
    name: str
    source: Source
    root: Any
    files: list[str] = field(default_factory=list)
    description: str = ""
    dynamics: Item | None = None
    scope: RawModule = field(default_factory=lambda: RawModule(""))
    modules: dict[str, RawModule] = field(default_factory=dict)
    instances: list[Item] = field(default_factory=list)
    relations: dict[str, Item] = field(default_factory=dict)
    couplings: dict[str, Item] = field(default_factory=dict)
    recordings: Item | None = None
    run: dict[str, Value] = field(default_factory=dict)
    overlays: list[str] = field(default_factory=list)


# ----------------------------------------------------------------------------- synapse keys

_SYNAPSE_KEY = re.compile(r"^\s*(?P<pre>\S+)\s*(?P<arrow>->|-\|)\s*(?P<post>\S+)\s*$")


def synapse_key(pre: str, post: str, sign: str) -> str:
    """The written form of a synapse.

    Parameters
    ----------
    pre, post : str
    sign : str

    Returns
    -------
    str

    Examples
    --------
    >>> synapse_key("a", "b", "excitatory"), synapse_key("a", "b", "inhibitory")
    ('a -> b', 'a -| b')
    """
    return f"{pre} {'->' if sign == 'excitatory' else '-|'} {post}"


def parse_synapse_key(key: Any, location: Location) -> tuple[str, str, str]:
    """Split ``'a -> b'`` / ``'a -| b'`` into (pre, post, sign).

    Parameters
    ----------
    key : object
        The written key.
    location : Location
        For the error.

    Returns
    -------
    (str, str, str)

    Raises
    ------
    CircuitError
        The key is not of that form (the message shows both forms).

    Examples
    --------
    >>> parse_synapse_key("stance -| swing", Location("leg.yaml", 5, 3))
    ('stance', 'swing', 'inhibitory')
    """
    if not isinstance(key, str):
        raise CircuitError(f"synapse key must be 'PRE -> POST' or 'PRE -| POST', got {key!r}", location)
    m = _SYNAPSE_KEY.match(key)
    if not m:
        raise CircuitError(
            f"synapse '{key}': write 'PRE -> POST' for excitation or 'PRE -| POST' for inhibition", location
        )
    sign = "excitatory" if m.group("arrow") == "->" else "inhibitory"
    return m.group("pre"), m.group("post"), sign


# ----------------------------------------------------------------------------- templates

_PLACEHOLDER = re.compile(r"\{([^{}]+)\}")
_NAME_FIELDS = {"name", "twin_of", "sensor", "source", "target", "command", "group", "label", "colour", "doc", "kind",
                "sign", "phase", "relation", "from", "to"}


MAX_TEMPLATE_ENTRIES = 100_000  # per 'for' entry: a guard against typos such as 0..1000000000


def _parse_range(spec: Any, location: Location) -> list[int]:
    if isinstance(spec, list) and len(spec) == 2 and all(isinstance(x, int) and not isinstance(x, bool) for x in spec):
        lo, hi = spec
    elif isinstance(spec, str) and re.fullmatch(r"\s*-?\d+\s*\.\.\s*-?\d+\s*", spec):
        lo, hi = (int(x) for x in spec.split(".."))
    else:
        raise CircuitError(f"a 'for' range is 'LO..HI' or [LO, HI] with integers, got {spec!r}", location)
    for bound in (lo, hi):
        problem = TEMPLATE_INDEX.problem(bound)
        if problem is not None:
            raise CircuitError(f"'for' range {shorten(repr(spec), 60)}: {shorten(str(bound))} is {problem}",
                               location)
    if hi < lo:
        raise CircuitError(f"empty 'for' range {spec!r}", location)
    if hi - lo + 1 > MAX_TEMPLATE_ENTRIES:
        raise CircuitError(f"'for' range {spec!r} has {hi - lo + 1} values (at most {MAX_TEMPLATE_ENTRIES})", location)
    return list(range(lo, hi + 1))


def _fill(text: str, env: dict[str, int], location: Location, is_expression: bool) -> str:
    def repl(m: re.Match) -> str:
        try:
            value = constant_value(m.group(1), {k: float(v) for k, v in env.items()})
        except ExpressionError as exc:
            raise CircuitError(f"template placeholder '{{{m.group(1)}}}': {exc}", location) from None
        if not math.isfinite(value) or value != int(value):
            raise CircuitError(f"template placeholder '{{{m.group(1)}}}' is not an integer ({value})", location)
        return str(int(value))

    text = _PLACEHOLDER.sub(repl, text)
    if is_expression:
        for var, value in env.items():
            text = re.sub(rf"(?<![\w.]){re.escape(var)}(?![\w.(])", f"({value})", text)
    return text


def _fill_value(value: Any, env: dict[str, int], location: Location, key: str | None) -> Any:
    if isinstance(value, str):
        return _fill(value, env, location, is_expression=key not in _NAME_FIELDS)
    if isinstance(value, dict):
        return {
            (_fill(k, env, location, False) if isinstance(k, str) else k): _fill_value(v, env, location, key)
            for k, v in value.items()
        }
    if isinstance(value, list):
        return [_fill_value(v, env, location, key) for v in value]
    return value


_INTEGER_FIELDS = ("ref", "size")


def _integer(text: str, location: Location, key: str) -> int:
    try:
        value = constant_value(text, {})
    except ExpressionError as exc:
        raise CircuitError(f"'{key}' in a template must be an integer expression: {exc}", location) from None
    if not math.isfinite(value) or value != int(value):
        raise CircuitError(f"'{key}' in a template must be an integer, got {value}", location)
    return int(value)


def expand_templates(entries: list, source: Source) -> list[tuple[Any, Source]]:
    """Expand list entries that carry ``for: {i: LO..HI}`` (their ``{i}`` places filled).

    Parameters
    ----------
    entries : list
    source : Source
        Where the list is.

    Returns
    -------
    list of (object, Source)
        Each entry (expanded ones in index order) with its source.

    Raises
    ------
    CircuitError
        A malformed ``for`` (not a mapping of names to ``LO..HI``), or more than
        :data:`MAX_TEMPLATE_ENTRIES` entries.
    """
    result: list[tuple[Any, Source]] = []
    for i, entry in enumerate(entries):
        src = source.child(i)
        if not isinstance(entry, dict) or "for" not in entry:
            result.append((entry, src))
            continue
        spec = entry["for"]
        loc = src.locate("for")
        if not isinstance(spec, dict) or not spec:
            raise CircuitError("'for' takes a mapping of index names to ranges, e.g. {i: 0..12}", loc)
        for var in spec:
            if not isinstance(var, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", var):
                raise CircuitError(f"template index name {var!r} must be a simple identifier", loc)
        ranges = [_parse_range(spec[var], loc) for var in spec]
        if len(ranges) > 1 and sum(1 for _ in itertools.islice(itertools.product(*ranges),
                                                             MAX_TEMPLATE_ENTRIES + 1)) > MAX_TEMPLATE_ENTRIES:
            raise CircuitError(f"'for' expands to more than {MAX_TEMPLATE_ENTRIES} entries", loc)
        body = {k: v for k, v in entry.items() if k != "for"}
        for combo in itertools.product(*ranges):
            env = dict(zip(spec, combo))
            filled = {k if not isinstance(k, str) else _fill(k, env, loc, False): _fill_value(v, env, loc, k)
                      for k, v in body.items()}
            for key in _INTEGER_FIELDS:
                if isinstance(filled.get(key), str):
                    filled[key] = _integer(filled[key], src.locate(key), key)
            result.append((filled, src))
    return result
