"""JSON for the values of a compiled circuit and its graph: nothing read back can run code.

The compiled-circuit cache and the lazily loaded graph of a :class:`~nwn_dsl.compiler.CompiledCircuit`
store what the compiler made as JSON instead of a pickle. Besides JSON's own types this encodes
tuples, mappings with keys other than strings, and a fixed list of the language's dataclasses
(expression nodes, statements, actions, locations) as objects tagged with ``"$"``; decoding
builds only those classes, from their fields, and refuses any other tag. Encoding refuses any
other type (``TypeError``), so a value that would not come back equal is never written.

The graph is written node-link style: its attributes, the nodes with theirs in order, and the
edges in an order that rebuilds both the successor and the predecessor order of every node, so
the decoded graph iterates exactly like the compiled one.
"""

from __future__ import annotations

import dataclasses
import heapq
import json
import zlib
from typing import TYPE_CHECKING, Any

from . import expr as ex
from .errors import Location
from .statements import Action, Statement

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["MAX_GRAPH_BYTES", "dumps", "graph_from_json", "graph_to_json", "loads", "pack_graph", "unpack_graph"]

#: The largest graph JSON :func:`unpack_graph` inflates (neuroWalknet's is about 1.4 MB).
MAX_GRAPH_BYTES = 1 << 30

_TAG = "$"
#: The classes a tagged object may name, by tag.
_CLASSES: dict[str, type] = {cls.__name__: cls for cls in (ex.Num, ex.Name, ex.Unary, ex.Binary, ex.Call, Action,
                                                           Statement, Location)}
_FIELDS = {tag: tuple(f.name for f in dataclasses.fields(cls)) for tag, cls in _CLASSES.items()}


def _plain(value: Any) -> Any:
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, tuple):
        return {_TAG: "tuple", "items": [_plain(v) for v in value]}
    if isinstance(value, dict):
        if all(isinstance(k, str) for k in value) and _TAG not in value:
            return {k: _plain(v) for k, v in value.items()}
        return {_TAG: "dict", "items": [[_plain(k), _plain(v)] for k, v in value.items()]}
    tag = type(value).__name__
    if _CLASSES.get(tag) is type(value):
        return {_TAG: tag, **{name: _plain(getattr(value, name)) for name in _FIELDS[tag]}}
    raise TypeError(f"cannot store a {type(value).__name__} as JSON")


def _hashable(value: Any) -> Any:
    if isinstance(value, (list, dict)):
        raise ValueError("a mapping key decodes to a list or mapping")
    return value


def _object(d: dict) -> Any:
    tag = d.get(_TAG)
    if tag is None:
        return d
    if tag == "tuple" and d.keys() == {_TAG, "items"} and isinstance(d["items"], list):
        return tuple(d["items"])
    if tag == "dict" and d.keys() == {_TAG, "items"} and isinstance(d["items"], list):
        return {_hashable(k): v for k, v in d["items"]}
    if tag in _CLASSES and set(d) == {_TAG, *_FIELDS[tag]}:
        return _CLASSES[tag](**{name: d[name] for name in _FIELDS[tag]})
    raise ValueError(f"unknown tagged object {str(tag)[:40]!r} in stored JSON")


def dumps(value: Any) -> bytes:
    """UTF-8 JSON of ``value`` (see the module docstring for what it may contain).

    Examples
    --------
    >>> loads(dumps({"range": (0, 50), "node": ex.Num(1.5)}))
    {'range': (0, 50), 'node': Num(value=1.5, pos=0)}
    """
    return json.dumps(_plain(value), ensure_ascii=False, separators=(",", ":")).encode("utf-8")


def loads(data: bytes | str) -> Any:
    """The value :func:`dumps` wrote.

    Raises
    ------
    ValueError
        ``data`` is anything :func:`dumps` could not have written (an unknown tag, a bad shape).

    Examples
    --------
    >>> loads(dumps((1, 2.5, "a")))
    (1, 2.5, 'a')
    """
    try:
        return json.loads(data, object_hook=_object)
    except (TypeError, KeyError, RecursionError) as exc:
        raise ValueError(f"malformed stored JSON ({type(exc).__name__})") from None


def _edge_order(g: nx.MultiDiGraph) -> list[tuple[Any, Any]]:
    """The connected node pairs in an order whose insertion rebuilds every node's successor and
    predecessor order (a topological order of both chains; the original insertion order is one)."""
    position = {n: i for i, n in enumerate(g)}
    after: dict[tuple, list[tuple]] = {}
    waiting: dict[tuple, int] = {}
    for chains in ((((u, v) for v in g.succ[u]) for u in g), (((u, v) for u in g.pred[v]) for v in g)):
        for chain in chains:
            previous = None
            for pair in chain:
                waiting.setdefault(pair, 0)
                if previous is not None:
                    after.setdefault(previous, []).append(pair)
                    waiting[pair] += 1
                previous = pair

    def rank(pair: tuple) -> tuple[int, int]:  # unique per pair: the heap never compares the pairs
        return position[pair[0]], position[pair[1]]

    ready = [(rank(p), p) for p, n in waiting.items() if n == 0]
    heapq.heapify(ready)
    order = []
    while ready:
        _, pair = heapq.heappop(ready)
        order.append(pair)
        for nxt in after.get(pair, ()):
            waiting[nxt] -= 1
            if waiting[nxt] == 0:
                heapq.heappush(ready, (rank(nxt), nxt))
    if len(order) != len(waiting):
        raise ValueError("the graph's successor and predecessor orders contradict each other")
    return order


def graph_to_json(g: nx.MultiDiGraph) -> bytes:
    """A flattened circuit graph as JSON: attributes, nodes and edges in a rebuildable order.

    Raises
    ------
    TypeError
        ``g`` is not a ``networkx.MultiDiGraph``.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.MultiDiGraph(name="c")
    >>> g.add_edge("a", "b", weight=2.0)
    0
    >>> back = graph_from_json(graph_to_json(g))
    >>> list(back.edges(data=True)), back.graph
    ([('a', 'b', {'weight': 2.0})], {'name': 'c'})
    """
    if type(g).__name__ != "MultiDiGraph":
        raise TypeError(f"graph_to_json stores a MultiDiGraph, not a {type(g).__name__}")
    edges = [[u, v, key, data] for u, v in _edge_order(g) for key, data in g.succ[u][v].items()]
    return dumps({"directed": True, "multigraph": True, "graph": g.graph,
                  "nodes": [[n, data] for n, data in g.nodes(data=True)], "edges": edges})


def graph_from_json(data: bytes | str) -> nx.MultiDiGraph:
    """The graph :func:`graph_to_json` wrote, equal to it in every attribute and iteration order.

    Raises
    ------
    ValueError
        ``data`` is not such a graph.
    """
    import networkx as nx

    doc = loads(data)
    if not isinstance(doc, dict) or doc.keys() != {"directed", "multigraph", "graph", "nodes", "edges"} \
            or doc["directed"] is not True or doc["multigraph"] is not True or not isinstance(doc["graph"], dict):
        raise ValueError("stored JSON is not a directed multigraph")
    g = nx.MultiDiGraph()
    g.graph.update(doc["graph"])
    try:
        for name, attrs in doc["nodes"]:
            g.add_node(_hashable(name), **attrs)
        g.add_edges_from((_hashable(u), _hashable(v), _hashable(key), dict(attrs)) for u, v, key, attrs in doc["edges"])
    except (TypeError, ValueError) as exc:
        raise ValueError(f"stored graph is malformed: {exc}") from None
    return g


def pack_graph(g: nx.MultiDiGraph) -> bytes:
    """:func:`graph_to_json`, deflated (JSON of a graph shrinks about tenfold).

    Returns
    -------
    bytes
        What :func:`unpack_graph` reads.
    """
    return zlib.compress(graph_to_json(g), 6)


def unpack_graph(data: bytes, limit: int = MAX_GRAPH_BYTES) -> nx.MultiDiGraph:
    """The graph :func:`pack_graph` wrote.

    Raises
    ------
    ValueError
        ``data`` is malformed, or inflates beyond ``limit`` bytes.

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.MultiDiGraph()
    >>> g.add_node("u", kind="leaky")
    >>> unpack_graph(pack_graph(g)).nodes["u"]
    {'kind': 'leaky'}
    """
    inflate = zlib.decompressobj()
    try:
        text = inflate.decompress(data, limit)
    except zlib.error as exc:
        raise ValueError(f"stored graph is not deflated JSON ({exc})") from None
    if inflate.unconsumed_tail or not inflate.eof:
        raise ValueError(f"stored graph is truncated or inflates beyond {limit} bytes")
    return graph_from_json(text)
