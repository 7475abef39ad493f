"""What differs between two flattened circuits: the answer to "what does this overlay change?".

Both sides are graphs of :func:`nwn_dsl.circuit_graph` (a base circuit and the same circuit
with overlays, or two circuit files). The comparison is on the *resolved* circuit, the one the
compiler runs: a parameter change therefore also shows up in every weight, gain or condition
it folds into, because that is what changes in the compiled arrays. Source locations and the
order of injections are not compared (they move when a file is edited, without changing the
dynamics).

Categories (each with ``added``, ``removed`` and ``changed`` items; synapses also have
``reweighted``): ``params`` (global, and per instance with ``instance`` set), ``dynamics``,
``units``, ``synapses``, ``conditions``, ``outputs``, ``injections`` (within an instance),
``couplings`` (injections over a relation) and ``relations``.

:func:`highlight_graph` merges the two graphs of one instance for a diagram: every node and
edge carries ``diff`` = ``"added"``, ``"removed"``, ``"changed"`` or nothing, which
:mod:`nwn_dsl.diagram` draws.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx

from . import expr as ex
from .errors import printable
from .views import MAX_HOPS

__all__ = ["CATEGORIES", "MAX_FOCUS_HOPS", "Change", "CircuitDiff", "diff_files", "diff_graphs", "focus",
           "highlight_graph"]

#: Categories in report order.
CATEGORIES = ("params", "dynamics", "units", "synapses", "conditions", "outputs", "injections", "couplings",
              "relations")
ACTIONS = ("added", "removed", "changed", "reweighted")
#: The most connections :func:`focus` follows from the changed parts (``nwn diff --focus HOPS``):
#: the same bound as a unit's neighbourhood (``nwn diagram --hops``); a few hops already reach
#: most of a module.
MAX_FOCUS_HOPS = MAX_HOPS

#: Node attributes that describe where a unit was declared, not what it does.
_IGNORED_UNIT_FIELDS = frozenset({"loc"})
_IGNORED_EDGE_FIELDS = frozenset({"loc", "order", "twin_copy"})


@dataclass(frozen=True)
class Change:
    """One difference between two circuits.

    Attributes
    ----------
    category : str
        ``params``, ``dynamics``, ``units``, ``synapses``, ``conditions``, ``outputs``,
        ``injections``, ``couplings`` or ``relations`` (module docstring).
    action : str
        ``added``, ``removed``, ``changed`` (synapses also ``reweighted``).
    name : str
    instance : str
        The instance it belongs to (empty for global things).
    fields : mapping of str to (object, object)
        For a changed item, field → (old, new).
    value : object
        Summary of an added or removed item.
    nodes : tuple of str
        Graph nodes it touches.
    edge : (str, str, str) or None
        The graph edge (pre, post, key) of a synapse or injection.
    """

    category: str
    action: str
    name: str
    instance: str = ""
    fields: Mapping[str, tuple[Any, Any]] = field(default_factory=dict)
    value: Any = None
    nodes: tuple[str, ...] = ()
    edge: tuple[str, str, str] | None = None

    def to_dict(self) -> dict:
        """A JSON-ready record (non-finite numbers become strings)."""
        d: dict[str, Any] = {"name": self.name}
        if self.instance:
            d["instance"] = self.instance
        if self.edge is not None:
            d["pre"], d["post"] = self.edge[0], self.edge[1]
        if self.fields:
            d["fields"] = {k: {"old": _json(o), "new": _json(n)} for k, (o, n) in self.fields.items()}
        if self.value is not None:
            d["value"] = _json(self.value)
        return d

    def text(self) -> str:
        """One line: ``+ name (value)``, ``- name``, ``~ name: field old → new; ...``.

        Names and values come from circuit files: control characters are shown escaped
        (:func:`~nwn_dsl.errors.printable`), so a label cannot act on the terminal or break the line.
        """
        where = f" [{self.instance}]" if self.instance and not self.name.startswith(self.instance + ".") else ""
        if self.action == "added":
            line = f"+ {self.name}{where}" + (f" = {_short(self.value)}" if self.value is not None else "")
        elif self.action == "removed":
            line = f"- {self.name}{where}" + (f" (was {_short(self.value)})" if self.value is not None else "")
        else:
            parts = "; ".join(f"{k}: {_pair_text(_short(o), _short(n))}" for k, (o, n) in self.fields.items())
            line = f"~ {self.name}{where}: {parts}"
        return printable(line)


@dataclass
class CircuitDiff:
    r"""The ordered list of :class:`Change` from circuit ``a`` to circuit ``b`` (``nwn.diff``).

    Attributes
    ----------
    changes : list of Change

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.yaml").write_text("nwn: 1\nmodule: m\nunits:\n  - {name: a, iapp: 10}\n  - {name: b}\n"
    ...                                    "synapses:\n  a -> b: 0.5\n")
    >>> _ = (folder / "c.yaml").write_text("nwn: 1\ncircuit: tiny\ndynamics: {}\ninclude: [m.yaml]\n"
    ...                                    "instances:\n  module: m\n  names: [L, R]\n")
    >>> _ = (folder / "h.yaml").write_text("nwn: 1\noverlay: h\nmodules:\n  m:\n    synapses:\n"
    ...                                    "      override:\n        a -> b: 2\n")
    >>> _, _, diff = diff_files(folder / "c.yaml", [folder / "h.yaml"])
    >>> len(diff), diff.counts()
    (2, {'synapses': {'reweighted': 2}})
    """

    changes: list[Change]

    def __bool__(self) -> bool:
        return bool(self.changes)

    def __len__(self) -> int:
        return len(self.changes)

    def of(self, category: str, action: str | None = None) -> list[Change]:
        """The changes of one category (and action)."""
        return [c for c in self.changes if c.category == category and (action is None or c.action == action)]

    def counts(self) -> dict[str, dict[str, int]]:
        """category → action → number of changes (only non-zero entries)."""
        result: dict[str, dict[str, int]] = {}
        for c in self.changes:
            per = result.setdefault(c.category, {})
            per[c.action] = per.get(c.action, 0) + 1
        return result

    def instances(self) -> list[str]:
        """Instances touched by a change, in the order they first appear."""
        return list(dict.fromkeys(c.instance for c in self.changes if c.instance))

    def to_dict(self) -> dict:
        """``{"changes": {category: {action: [records]}}, "counts": ..., "total": n}``; every
        category and action is present (empty lists when nothing changed) so that readers need
        no special cases."""
        changes = {cat: {act: [] for act in ACTIONS if act != "reweighted" or cat == "synapses"}
                   for cat in CATEGORIES}
        for c in self.changes:
            changes[c.category][c.action].append(c.to_dict())
        return {"changes": changes, "counts": self.counts(), "total": len(self.changes)}

    def summary(self) -> str:
        """One line, e.g. ``params: 11 changed; units: 24 changed`` (or ``no changes``)."""
        if not self.changes:
            return "no changes"
        counts = self.counts()
        return "; ".join(f"{cat}: " + ", ".join(f"{n} {act}" for act, n in counts[cat].items())
                         for cat in CATEGORIES if cat in counts)

    def text(self, limit: int | None = None) -> str:
        """A readable listing by category; ``limit`` caps the lines per category."""
        if not self.changes:
            return "no changes\n"
        lines = [self.summary()]
        for cat in CATEGORIES:
            items = self.of(cat)
            if not items:
                continue
            lines.append(f"\n{cat}:")
            shown = items if limit is None else items[:limit]
            lines += [f"  {c.text()}" for c in shown]
            if len(shown) < len(items):
                lines.append(f"  ... and {len(items) - len(shown)} more")
        return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- values


def _json(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, Mapping):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k}: {_short(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_short(v) for v in value) + "]"
    return str(value)


def _pair_text(old: str, new: str, width: int = 60, context: int = 16) -> str:
    """``old → new``; two long texts are cut down to what differs, with a little context."""
    if len(old) + len(new) <= 2 * width:
        return f"{old} → {new}"
    start = 0
    while start < min(len(old), len(new)) and old[start] == new[start]:
        start += 1
    end = 0
    while end < min(len(old), len(new)) - start and old[-1 - end] == new[-1 - end]:
        end += 1
    lo = max(0, start - context)

    def cut(text: str) -> str:
        hi = min(len(text), len(text) - end + context)
        return ("…" if lo > 0 else "") + text[lo:hi] + ("…" if hi < len(text) else "")

    return f"{cut(old)} → {cut(new)}"


def _plain(value: Any) -> Any:
    """Comparable form: expressions as text, tuples as lists."""
    if isinstance(value, ex.Node):
        return ex.to_text(value)
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _field_changes(a: Mapping, b: Mapping, ignore: Iterable[str] = ()) -> dict[str, tuple[Any, Any]]:
    skip = set(ignore)
    keys = [k for k in dict.fromkeys([*a, *b]) if k not in skip]
    return {k: (a.get(k), b.get(k)) for k in keys if not _same(a.get(k), b.get(k))}


def _keyed(category: str, a: Mapping[Any, Mapping], b: Mapping[Any, Mapping], name, *, instance=lambda k: "",
           nodes=lambda k: (), edge=lambda k: None, summary=lambda d: None, ignore: Iterable[str] = (),
           split: str | None = None) -> list[Change]:
    """Added, removed and changed items of two ``key → fields`` mappings. With ``split``, a
    change of that field is a ``reweighted`` item (synapse weights)."""
    out: list[Change] = []
    for key in a:
        common = dict(name=name(key), instance=instance(key), nodes=nodes(key), edge=edge(key))
        if key not in b:
            out.append(Change(category, "removed", value=summary(a[key]), **common))
            continue
        fields = _field_changes(a[key], b[key], ignore)
        if split is not None and split in fields:
            out.append(Change(category, "reweighted", fields={split: fields.pop(split)}, **common))
        if fields:
            out.append(Change(category, "changed", fields=fields, **common))
    for key in b:
        if key not in a:
            out.append(Change(category, "added", value=summary(b[key]), name=name(key), instance=instance(key),
                              nodes=nodes(key), edge=edge(key)))
    return out


# ---------------------------------------------------------------- extraction


def _unit_table(G: nx.MultiDiGraph) -> dict[str, dict]:
    """Unit name → its attributes plus the resolved text of its current, clamp and driver."""
    table = {n: {k: _plain(v) for k, v in d.items() if k not in _IGNORED_UNIT_FIELDS} for n, d in G.nodes(data=True)}
    for st in G.graph.get("statements", []):
        if st.group[1] not in ("unit", "population"):
            continue
        for action in st.actions:
            if action.target in table:
                label = st.group[3] if st.group[1] == "unit" else "driver"
                table[action.target][label] = ex.to_text(action.value)
    return table


def _edge_table(G: nx.MultiDiGraph, kind: str, relation: bool | None = None) -> dict[tuple, dict]:
    table = {}
    for u, v, k, d in G.edges(keys=True, data=True):
        if d.get("kind") != kind or d.get("twin_copy"):
            continue
        if relation is not None and bool(d.get("relation")) != relation:
            continue
        row = {f: _plain(x) for f, x in d.items() if f not in _IGNORED_EDGE_FIELDS}
        if kind == "synapse":
            row["weight"] = row.pop("weight_expr", None) if row.get("modulated") else row.get("weight")
            row.pop("weight_text", None)
        table[(u, v, k)] = row
    return table


def _statement_table(G: nx.MultiDiGraph, group_kind: str) -> dict[tuple, dict]:
    """(instance, module, name) → phase, condition and actions (resolved text) of conditions or outputs."""
    table: dict[tuple, dict] = {}
    for st in G.graph.get("statements", []):
        if st.group[1] != group_kind:
            continue
        key = (st.instance, st.group[0], st.label)
        row = table.setdefault(key, {"phase": st.phase, "when": None, "actions": []})
        row["when"] = ex.to_text(st.when) if st.when is not None else None
        row["actions"] += [f"{a.kind} {a.target} = {ex.to_text(a.value)}" for a in st.actions]
        if st.extra.get("command"):
            row["command"] = st.extra["command"]
    return table


def _edge_name(key: tuple) -> str:
    u, v, k = key
    label = k.split(":", 1)[1] if ":" in k else k
    return f"{u} → {v} ({label})"


def _edge_instance(G_a: nx.MultiDiGraph, G_b: nx.MultiDiGraph, key: tuple) -> str:
    for G in (G_b, G_a):
        for node in key[:2]:
            if node in G and G.nodes[node].get("instance"):
                return G.nodes[node]["instance"]
    return ""


def _node_instance(G_a: nx.MultiDiGraph, G_b: nx.MultiDiGraph, name: str) -> str:
    G = G_b if name in G_b else G_a
    return G.nodes[name].get("instance") or ""


def diff_graphs(a: nx.MultiDiGraph, b: nx.MultiDiGraph) -> CircuitDiff:
    """Every difference from circuit graph ``a`` to circuit graph ``b`` (see the module docstring).

    Parameters
    ----------
    a, b : networkx.MultiDiGraph
        Flattened graphs (:func:`nwn_dsl.api.circuit_graph`).

    Returns
    -------
    CircuitDiff
    """
    changes: list[Change] = _param_changes(a, b)
    changes += [Change("dynamics", "changed", k, fields={k: (o, n)})
                for k, (o, n) in _field_changes(_plain(a.graph.get("dynamics", {})),
                                                _plain(b.graph.get("dynamics", {}))).items()]
    changes += _keyed("units", _unit_table(a), _unit_table(b), name=str,
                      instance=lambda n: _node_instance(a, b, n), nodes=lambda n: (n,),
                      summary=lambda d: {"kind": d.get("kind"), "module": d.get("module")})
    for category, kind, relation in (("synapses", "synapse", None), ("injections", "injection", False),
                                     ("couplings", "injection", True)):
        changes += _keyed(category, _edge_table(a, kind, relation), _edge_table(b, kind, relation), name=_edge_name,
                          instance=lambda k: _edge_instance(a, b, k), nodes=lambda k: k[:2], edge=lambda k: k,
                          summary=_edge_summary, split="weight" if kind == "synapse" else None)
    for category, group_kind in (("conditions", "condition"), ("outputs", "output")):
        changes += _keyed(category, _statement_table(a, group_kind), _statement_table(b, group_kind),
                          name=lambda k: f"{k[0]}.{k[2]}" if k[0] else k[2], instance=lambda k: k[0],
                          summary=lambda d: d.get("phase"))
    changes += _keyed("relations", _plain(a.graph.get("relations", {})), _plain(b.graph.get("relations", {})),
                      name=str, summary=lambda d: d)
    return CircuitDiff(changes)


def diff_files(circuit: str | Path, overlays: Iterable[str | Path] = (), against: str | Path | None = None,
               against_overlays: Iterable[str | Path] = ()) -> tuple[nx.MultiDiGraph, nx.MultiDiGraph, CircuitDiff]:
    """Load and compare two circuits.

    Without ``against`` the comparison is ``circuit`` alone against ``circuit`` with ``overlays``
    (what the overlays change); with it, ``circuit`` + ``overlays`` against ``against`` +
    ``against_overlays``.

    Parameters
    ----------
    circuit : str or pathlib.Path
    overlays : iterable of str or pathlib.Path, optional
    against : str or pathlib.Path, optional
    against_overlays : iterable of str or pathlib.Path, optional

    Returns
    -------
    (networkx.MultiDiGraph, networkx.MultiDiGraph, CircuitDiff)
        Both graphs and their differences.

    Raises
    ------
    CircuitError
        A circuit or overlay is invalid.
    """
    from .api import circuit_graph

    if against is None:
        a, b = circuit_graph(circuit), circuit_graph(circuit, list(overlays))
    else:
        a, b = circuit_graph(circuit, list(overlays)), circuit_graph(against, list(against_overlays))
    return a, b, diff_graphs(a, b)


def _edge_summary(d: Mapping) -> dict:
    keep = ("sign", "weight") if d.get("kind") == "synapse" else ("gain", "reset")
    return {k: d.get(k) for k in keep}


def _param_changes(a: nx.MultiDiGraph, b: nx.MultiDiGraph) -> list[Change]:
    """Global parameters, then the parameter values each instance sees."""
    changes = _scalar_changes("params", a.graph.get("params", {}), b.graph.get("params", {}), "")
    ia, ib = a.graph.get("instance_params", {}), b.graph.get("instance_params", {})
    for inst in dict.fromkeys([*ia, *ib]):
        changes += _scalar_changes("params", ia.get(inst, {}), ib.get(inst, {}), inst)
    return changes


def _scalar_changes(category: str, a: Mapping, b: Mapping, instance: str) -> list[Change]:
    def name(k: str) -> str:
        return f"{instance}.{k}" if instance else k

    out = [Change(category, "removed", name(k), instance, value=v) for k, v in a.items() if k not in b]
    out += [Change(category, "changed", name(k), instance, fields={"value": (a[k], b[k])})
            for k in a if k in b and not _same(a[k], b[k])]
    out += [Change(category, "added", name(k), instance, value=v) for k, v in b.items() if k not in a]
    return out


# ---------------------------------------------------------------- the diagram of one instance


def highlight_graph(a: nx.MultiDiGraph, b: nx.MultiDiGraph, diff: CircuitDiff,
                    instance: str | None) -> nx.MultiDiGraph:
    """The graph of ``instance`` in ``b`` (the whole of ``b`` for None) plus the parts of it that
    ``a`` had and ``b`` lost, marked.

    Each node and edge gets ``diff`` = ``added`` / ``removed`` / ``changed`` (or no mark). Global
    units wired to the instance come along as in :func:`nwn_dsl.diagram.select`.

    Parameters
    ----------
    a, b : networkx.MultiDiGraph
    diff : CircuitDiff
    instance : str or None
        None: the whole circuit.

    Returns
    -------
    networkx.MultiDiGraph
    """
    from .diagram import select

    if instance is None:
        H, old = b, a
    else:
        H = select(b, instance=instance) if instance in b.graph.get("instances", {}) else nx.MultiDiGraph(b.graph)
        old = select(a, instance=instance) if instance in a.graph.get("instances", {}) else nx.MultiDiGraph()
    H = nx.MultiDiGraph(H)
    H.graph = dict(b.graph)
    marks_nodes: dict[str, str] = {}
    marks_edges: dict[tuple, str] = {}
    for c in diff.changes:
        mark = "changed" if c.action == "reweighted" else c.action
        if c.edge is not None:
            marks_edges[c.edge] = mark
        elif c.category == "units":
            marks_nodes[c.nodes[0]] = mark
        elif c.category in ("conditions", "outputs") and c.action != "removed":
            for node in _statement_targets(b, c):
                marks_nodes.setdefault(node, "changed")
    for n, d in old.nodes(data=True):
        if n not in H:
            H.add_node(n, **d)
    for u, v, k, d in old.edges(keys=True, data=True):
        if not H.has_edge(u, v, k) and marks_edges.get((u, v, k)) == "removed":
            H.add_edge(u, v, key=k, **d)
    for n in H.nodes:
        if n in marks_nodes:
            H.nodes[n]["diff"] = marks_nodes[n]
    for u, v, k in H.edges(keys=True):
        if (u, v, k) in marks_edges:
            H.edges[u, v, k]["diff"] = marks_edges[(u, v, k)]
    H.graph["selection"] = f"changes in instance {instance}" if instance is not None else "changes"
    return H


def focus(H: nx.MultiDiGraph, hops: int = 1) -> nx.MultiDiGraph:
    """Only the marked parts of a :func:`highlight_graph` and the units within ``hops``
    connections of them: a readable picture of a few changes in a large module.

    Raises
    ------
    ValueError
        ``hops`` is outside [0, :data:`MAX_FOCUS_HOPS`].
    """
    from .views import ordered_subgraph

    if not 0 <= hops <= MAX_FOCUS_HOPS:
        raise ValueError(f"focus: hops must be in [0, {MAX_FOCUS_HOPS}], got {hops}")
    keep = {n for n, d in H.nodes(data=True) if d.get("diff")}
    keep |= {n for u, v, d in H.edges(data=True) if d.get("diff") for n in (u, v)}
    frontier = set(keep)
    for _ in range(hops):
        frontier = {m for n in frontier for m in nx.all_neighbors(H, n)} - keep
        if not frontier:
            break
        keep |= frontier
    sub = ordered_subgraph(H, keep)
    sub.graph["selection"] = f"{H.graph.get('selection', '')} (changed parts and {hops}-step neighbours)".strip()
    return sub


def _statement_targets(G: nx.MultiDiGraph, change: Change) -> list[str]:
    """Units written by the condition or output a change names (they are drawn outlined)."""
    targets = []
    for st in G.graph.get("statements", []):
        name = f"{st.instance}.{st.label}" if st.instance else st.label
        if name == change.name and st.instance == change.instance:
            targets += [a.target for a in st.actions if a.target in G]
    return targets
