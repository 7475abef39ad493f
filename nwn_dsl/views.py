"""Readable parts of a circuit graph: a unit's neighbourhood, and one node per group.

A whole leg of neuroWalknet is a few hundred units; nobody reads that picture. Two views
answer the questions people ask of it:

* :func:`neighbourhood` — "what drives this unit, and what does it drive?": the units within
  ``hops`` connections upstream and downstream, each with its ``column`` (negative upstream,
  0 the focus, positive downstream) so that a drawing can put causes left and effects right;
* :func:`collapse_groups` — one node per (instance, group) with the connections between two
  groups summed per kind and sign: "which parts talk to which, how strongly?".

Both return graphs of the same shape as :func:`nwn_dsl.circuit_graph`, so every diagram
format draws them. :func:`resolve_units` turns a name from the command line into units.
"""

from __future__ import annotations

from collections.abc import Iterable

import networkx as nx

from . import expr as ex
from .colours import node_colour
from .errors import suggest

__all__ = ["MAX_HOPS", "UNGROUPED", "collapse_groups", "group_key", "group_members", "neighbourhood",
           "ordered_subgraph", "resolve_units"]

#: The largest ``hops`` a neighbourhood accepts (a bound for what a flag can ask for; the
#: search also stops as soon as no new unit is reached).
MAX_HOPS = 1000
#: The group name of units declared without a ``group``.
UNGROUPED = "ungrouped"


# ---------------------------------------------------------------- names


def ordered_subgraph(G: nx.MultiDiGraph, keep: set[str]) -> nx.MultiDiGraph:
    """An induced subgraph in the declaration order of ``G`` (``G.subgraph`` of a set iterates in
    set order, which changes with the hash seed and makes diagrams differ from run to run).

    Parameters
    ----------
    G : networkx.MultiDiGraph
    keep : set of str
        The nodes to keep.

    Returns
    -------
    networkx.MultiDiGraph
        A copy, with the graph data of ``G``.
    """
    sub = nx.MultiDiGraph()
    sub.graph.update(G.graph)
    sub.add_nodes_from((n, dict(d)) for n, d in G.nodes(data=True) if n in keep)
    sub.add_edges_from((u, v, k, dict(d)) for u, v, k, d in G.edges(keys=True, data=True) if u in keep and v in keep)
    return sub


def group_key(instance: str, group: str) -> str:
    """The name of a group node: ``INSTANCE.GROUP`` (global groups keep their bare name), like
    the flat names of units.

    Parameters
    ----------
    instance, group : str
        ``""`` for global units and for units without a group.

    Returns
    -------
    str

    Examples
    --------
    >>> group_key("FL", "alpha_pro"), group_key("", "velocity"), group_key("FL", "")
    ('FL.alpha_pro', 'velocity', 'FL.ungrouped')
    """
    group = group or UNGROUPED
    return f"{instance}.{group}" if instance else group


def group_members(G: nx.MultiDiGraph) -> dict[str, list[str]]:
    """Group key → its units, in declaration order (groups in the order of their first unit).

    Parameters
    ----------
    G : networkx.MultiDiGraph

    Returns
    -------
    dict of str to list of str
    """
    members: dict[str, list[str]] = {}
    for name, d in G.nodes(data=True):
        members.setdefault(group_key(d.get("instance") or "", d.get("group") or ""), []).append(name)
    return members


def _twins(G: nx.MultiDiGraph, unit: str) -> list[str]:
    """The other halves of a unit split by sign (``twin_of``): one neuron of the paper."""
    original = G.nodes[unit].get("twin_of") or unit
    return [original] + [n for n, d in G.nodes(data=True) if d.get("twin_of") == original]


def resolve_units(G: nx.MultiDiGraph, name: str) -> list[str]:
    """The units a name stands for: a unit (with its twins), or ``INSTANCE.SIGNAL``, a signal the
    circuit records, which stands for the units it records or reads.

    Raises
    ------
    ValueError
        When the name is neither, with the units whose names are closest.
    """
    if name in G:
        return list(dict.fromkeys(_twins(G, name)))
    recordings = G.graph.get("recordings") or {}
    instance, _, signal = name.rpartition(".")
    spec = (recordings.get("signals") or {}).get(signal)
    if spec is not None and instance in (recordings.get("instances") or []):
        if "units" in spec:
            units = [f"{instance}.{u}" for u in spec["units"]]
        else:
            units = [n.id for n in ex.names(spec["expr"][instance])]
        found = list(dict.fromkeys(t for u in units if u in G for t in _twins(G, u)))
        if found:
            return found
    head, _, rest = name.partition(".")
    within = head if head in (G.graph.get("instances") or {}) else None
    part = (rest if within else name).lower()
    close = [n for n, d in G.nodes(data=True) if part and part in str(d.get("local") or n).lower()
             and (within is None or d.get("instance") == within)]
    hint = f"; units named like it: {', '.join(close[:8])}" if close else suggest(name, G)
    raise ValueError(f"no unit '{name}' (nor a recorded signal INSTANCE.SIGNAL){hint}")


# ---------------------------------------------------------------- neighbourhood


def _distances(G: nx.MultiDiGraph, start: Iterable[str], hops: int, step) -> dict[str, int]:
    dist = {n: 0 for n in start}
    frontier = list(dist)
    for depth in range(1, hops + 1):
        frontier = [m for n in frontier for m in step(n) if m not in dist]
        if not frontier:
            break
        for m in frontier:
            dist.setdefault(m, depth)
        frontier = list(dict.fromkeys(frontier))
    return dist


def neighbourhood(G: nx.MultiDiGraph, units: Iterable[str], hops: int = 1, title: str | None = None
                  ) -> nx.MultiDiGraph:
    """The units within ``hops`` connections of ``units`` upstream (what drives them) and
    downstream (what they drive), with every connection among them.

    Synapses and injections count as connections. Each node gets ``column``: 0 for the focus,
    ``-k`` for a unit k connections upstream, ``+k`` downstream (upstream wins when a unit is
    both, as in a loop). A twin's inputs copied from its original are left out when the
    original is drawn (they are the same synapses). ``title`` names the focus in the diagram's
    title (default: the first units).

    Raises
    ------
    ValueError
        When ``hops`` is outside 0 … :data:`MAX_HOPS` or a unit is not in the graph.
    """
    focus = list(dict.fromkeys(units))
    if not 0 <= hops <= MAX_HOPS:
        raise ValueError(f"hops must be between 0 and {MAX_HOPS}, got {hops}")
    missing = [u for u in focus if u not in G]
    if missing:
        raise ValueError(f"no unit '{missing[0]}'{suggest(missing[0], G)}")
    upstream = _distances(G, focus, hops, G.predecessors)
    downstream = _distances(G, focus, hops, G.successors)
    keep = set(upstream) | set(downstream)
    sub = ordered_subgraph(G, keep)
    for u, v, k, d in list(sub.edges(keys=True, data=True)):
        if d.get("twin_copy") and sub.nodes[v].get("twin_of") in sub:
            sub.remove_edge(u, v, k)
    for n in sub:
        up, down = upstream.get(n), downstream.get(n)
        if up == 0 or down == 0:
            column = 0
        elif up is not None and (down is None or up <= down):
            column = -up
        else:
            column = down
        sub.nodes[n]["column"] = column
    names = title or ", ".join(focus[:2]) + (f" and {len(focus) - 2} more" if len(focus) > 2 else "")
    sub.graph["selection"] = f"{names} and {hops} connection{'s' if hops != 1 else ''} up- and downstream"
    sub.graph["focus"] = focus
    return sub


# ---------------------------------------------------------------- one node per group


def _mark(marks: list[str | None]) -> str | None:
    """The diff mark of a group or summed edge: added/removed when all its parts are, else
    changed when any part is marked."""
    marked = [m for m in marks if m]
    if not marked:
        return None
    if len(marked) == len(marks) and len(set(marked)) == 1 and marked[0] in ("added", "removed"):
        return marked[0]
    return "changed"


def _majority(values: list[str]) -> str:
    counts: dict[str, int] = {}
    for v in values:
        counts[v] = counts.get(v, 0) + 1
    return max(counts, key=lambda v: counts[v]) if counts else ""


def collapse_groups(G: nx.MultiDiGraph) -> nx.MultiDiGraph:
    """One node per (instance, group); the connections between two groups summed.

    A group node has ``kind="group"``, ``instance``, ``group=""`` (so that diagrams box it by
    instance only), ``unit_group`` (the group's name), ``units`` (how many), ``internal`` (the
    connections inside the group, not drawn), the most common ``colour`` of its units and a
    ``label``. Edges are summed per (source group, target group, kind, sign): ``weight`` is the
    sum of the constant synapse weights, ``gain`` the sum of injection gains, ``count`` the
    number of connections and ``modulated`` how many of them have a per-step weight (not in the
    sum). A twin's copied inputs are not counted again. With ``diff`` marks (see
    :func:`nwn_dsl.diff.highlight_graph`) a node or edge is added/removed when all its parts
    are, else changed when any part is.

    Examples
    --------
    >>> g = nx.MultiDiGraph()
    >>> g.add_node("a", instance="", group="x"); g.add_node("b", instance="", group="y")
    >>> g.add_node("c", instance="", group="y")
    >>> _ = g.add_edge("a", "b", kind="synapse", sign="excitatory", weight=1.5, modulated=False)
    >>> _ = g.add_edge("a", "c", kind="synapse", sign="excitatory", weight=2.0, modulated=False)
    >>> H = collapse_groups(g)
    >>> [(u, v, d["weight"], d["count"]) for u, v, d in H.edges(data=True)]
    [('x', 'y', 3.5, 2)]
    """
    members = group_members(G)
    owner = {n: key for key, names in members.items() for n in names}
    H = nx.MultiDiGraph()
    H.graph.update(G.graph)
    for key, names in members.items():
        first = G.nodes[names[0]]
        H.add_node(key, kind="group", instance=first.get("instance") or "", group="",
                   unit_group=first.get("group") or UNGROUPED, units=len(names), internal=0,
                   colour=_majority([node_colour(G.nodes[n]) for n in names]),
                   label=f"{first.get('group') or UNGROUPED}\n{len(names)} unit{'s' if len(names) != 1 else ''}",
                   doc=", ".join(str(G.nodes[n].get("label") or n) for n in names[:12])
                   + (" …" if len(names) > 12 else ""),
                   diff=_mark([G.nodes[n].get("diff") for n in names]))
    sums: dict[tuple, dict] = {}
    for u, v, d in G.edges(data=True):
        if d.get("twin_copy"):
            continue
        a, b = owner[u], owner[v]
        if a == b:
            H.nodes[a]["internal"] += 1
            continue
        kind = d.get("kind", "synapse")
        sign = d.get("sign") if kind == "synapse" else None
        s = sums.setdefault((a, b, kind, sign), {"kind": kind, "sign": sign, "count": 0, "modulated": 0,
                                                 "weight": 0.0, "gain": 0.0, "marks": []})
        s["count"] += 1
        s["marks"].append(d.get("diff"))
        if kind == "injection":
            s["gain"] += float(d.get("gain") or 0.0)
        elif d.get("modulated"):
            s["modulated"] += 1
        else:
            s["weight"] += float(d.get("weight") or 0.0)
    for (a, b, kind, sign), s in sums.items():
        marks = s.pop("marks")
        attrs = {k: v for k, v in s.items() if not (kind == "injection" and k in ("weight", "modulated"))
                 and not (kind != "injection" and k == "gain")}
        attrs.update(rule="Σ" if kind == "injection" else "", diff=_mark(marks))
        H.add_edge(a, b, key=f"{kind}:{sign or ''}", **attrs)
    for n in H:
        if H.nodes[n]["diff"] is None:
            del H.nodes[n]["diff"]
    for u, v, k in list(H.edges(keys=True)):
        if H.edges[u, v, k]["diff"] is None:
            del H.edges[u, v, k]["diff"]
    selection = G.graph.get("selection")
    H.graph["selection"] = f"{selection} — one node per group" if selection else "one node per group"
    return H
