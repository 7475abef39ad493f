"""Where the explorer draws every instance, group and unit, computed before the page opens.

Three nested layouts, each from :func:`nwn_dsl.layout.positions` (Graphviz when installed,
the diagrams' grid otherwise):

* the units of each group, relative to the group's expanded box;
* the collapsed groups of each instance, relative to the instance's box;
* the instances: one row per pair of a relation that pairs every instance exactly once
  (one column per role: the legs of a body side by side), otherwise a grid; global units
  on a row of their own above.

Groups and instances of the same shape (the six legs of a hexapod) are laid out once. The page
expands a group in place: everything right of it moves right by the extra width and
everything below it moves down by the extra height, which keeps every box apart (see
``explorer.js``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx

from nwn_dsl.layout import Layout, positions
from nwn_dsl.views import collapse_groups, group_members

__all__ = ["GROUP_SIZE", "PAD", "TITLE", "UNIT_SIZE", "ExplorerLayout", "explorer_layout", "instance_rows"]

#: A unit's cell in points: its circle and the label below it.
UNIT_SIZE = (70.0, 42.0)
#: A collapsed group's box in points.
GROUP_SIZE = (132.0, 42.0)
#: Margin inside boxes and the height of a box's title band (points).
PAD, TITLE = 12.0, 22.0
_INSTANCE_GAP = 40.0


@dataclass(frozen=True)
class ExplorerLayout:
    """Positions in points, y downwards.

    Attributes
    ----------
    group_centre : dict
        Group key → a collapsed group's centre in page coordinates.
    group_size : dict
        Group key → the size of its expanded box.
    unit_offset : dict
        Unit → its centre relative to the top-left corner of its group's expanded box.
    renderer : str
        What computed the positions: ``graphviz`` or ``grid``.
    """

    group_centre: dict[str, tuple[float, float]]
    group_size: dict[str, tuple[float, float]]
    unit_offset: dict[str, tuple[float, float]]
    renderer: str


def _induced(G: nx.MultiDiGraph, nodes: list[str]) -> nx.MultiDiGraph:
    """The connections among ``nodes``, the nodes in the order given (``G.subgraph`` iterates a
    set, whose order changes from run to run)."""
    keep = set(nodes)
    sub = nx.MultiDiGraph()
    sub.add_nodes_from(nodes)
    sub.add_edges_from((u, v) for u, v in G.edges(nodes) if v in keep)
    return sub


def _shape(G: nx.MultiDiGraph, name_of) -> tuple:
    """What decides a layout: the names (without the instance) and the connections among them."""
    index = {n: i for i, n in enumerate(G)}
    edges = sorted({(index[u], index[v]) for u, v in G.edges() if u != v})
    return tuple(name_of(n) for n in G), tuple(edges)


def _unique_layouts(graphs: dict[str, tuple[nx.MultiDiGraph, tuple]], size: tuple[float, float],
                    renderer: str, cell: tuple[float, float]) -> tuple[dict[str, Layout], str]:
    """Lay out each distinct shape once and hand its layout to every graph of that shape."""
    first: dict[tuple, str] = {}
    for key, (_, shape) in graphs.items():
        first.setdefault(shape, key)
    layouts, used = positions([graphs[k][0] for k in first.values()], size, renderer, cell)
    by_shape = dict(zip(first, layouts))
    result = {}
    for key, (G, shape) in graphs.items():
        template = by_shape[shape]
        reference = list(graphs[first[shape]][0])
        result[key] = Layout({n: template.pos[m] for n, m in zip(G, reference)}, template.width, template.height)
    return result, used


def instance_rows(G: nx.MultiDiGraph) -> list[list[str]]:
    """Rows of module instances: the pairs of the first relation that pairs every instance
    exactly once, else rows of a grid about as wide as high; instances in declaration order.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        A circuit graph (its ``instances`` and ``relations``).

    Returns
    -------
    list of list of str

    Examples
    --------
    >>> g = nx.MultiDiGraph(instances={"a": "m", "b": "m", "c": "m", "d": "m"},
    ...                     relations={"side": {"roles": ["l", "r"], "pairs": [["a", "b"], ["c", "d"]]}})
    >>> instance_rows(g)
    [['a', 'b'], ['c', 'd']]
    """
    instances = list(G.graph.get("instances") or {})
    for relation in (G.graph.get("relations") or {}).values():
        pairs = [list(p) for p in relation.get("pairs") or []]
        flat = [i for p in pairs for i in p]
        if pairs and sorted(flat) == sorted(instances) and len(set(flat)) == len(flat):
            return pairs
    cols = max(1, math.ceil(math.sqrt(len(instances))))
    return [instances[i:i + cols] for i in range(0, len(instances), cols)]


def _rounded(p: tuple[float, float]) -> tuple[float, float]:
    """Half points: equal coordinates stay equal in the page (its expansion compares them)."""
    return (round(p[0] * 2) / 2, round(p[1] * 2) / 2)


def explorer_layout(G: nx.MultiDiGraph, renderer: str = "auto") -> ExplorerLayout:
    """Positions of every group and unit of ``G`` (see the module doc).

    Parameters
    ----------
    G : networkx.MultiDiGraph
        A circuit graph (with ``diff`` marks or not).
    renderer : str, optional
        ``auto`` (Graphviz when installed), ``graphviz`` or ``grid``.

    Returns
    -------
    ExplorerLayout
    """
    members = group_members(G)
    local = {n: str(d.get("local") or n) for n, d in G.nodes(data=True)}
    inner = {}
    for key, names in members.items():
        sub = _induced(G, names)
        inner[key] = (sub, _shape(sub, local.get))
    unit_layouts, used = _unique_layouts(inner, UNIT_SIZE, renderer, (UNIT_SIZE[0] + 10, UNIT_SIZE[1] + 14))
    unit_offset, group_size = {}, {}
    for key, lay in unit_layouts.items():
        for n, (x, y) in lay.pos.items():
            unit_offset[n] = _rounded((PAD + x, TITLE + y))
        group_size[key] = _rounded((max(GROUP_SIZE[0], lay.width + 2 * PAD),
                                    max(GROUP_SIZE[1], lay.height + TITLE + PAD)))

    collapsed = collapse_groups(G)
    by_instance: dict[str, list[str]] = {}
    for key, d in collapsed.nodes(data=True):
        by_instance.setdefault(d["instance"], []).append(key)
    outer = {}
    for inst, keys in by_instance.items():
        sub = _induced(collapsed, keys)
        outer[inst] = (sub, _shape(sub, lambda k: collapsed.nodes[k]["unit_group"]))
    group_layouts, _ = _unique_layouts(outer, GROUP_SIZE, used, (GROUP_SIZE[0] + 24, GROUP_SIZE[1] + 30))

    rows = ([[""]] if "" in by_instance else []) + [[i for i in row if i in by_instance] for row in instance_rows(G)]
    rows = [r for r in rows if r]
    n_cols = max((len(r) for r in rows), default=1)
    size = {i: (lay.width + 2 * PAD, lay.height + TITLE + PAD) for i, lay in group_layouts.items()}
    col_width = [max((size[r[c]][0] for r in rows if c < len(r)), default=0.0) for c in range(n_cols)]
    group_centre: dict[str, tuple[float, float]] = {}
    y = 0.0
    for row in rows:
        x = 0.0
        for c, inst in enumerate(row):
            for key, (gx, gy) in group_layouts[inst].pos.items():
                group_centre[key] = _rounded((x + PAD + gx, y + TITLE + gy))
            x += col_width[c] + _INSTANCE_GAP
        y += max(size[i][1] for i in row) + _INSTANCE_GAP
    return ExplorerLayout(group_centre, group_size, unit_offset, used)
