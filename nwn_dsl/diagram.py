"""Diagrams of the flattened circuit graph: DOT, GraphML, SVG and PNG.

Everything here reads the graph of :func:`nwn_dsl.circuit_graph` (see :mod:`nwn_dsl.graph`),
so a diagram always shows exactly what the compiler runs; :mod:`nwn_dsl.views` selects the
readable parts (a unit's neighbourhood, one node per group). Colours follow Fig. 2 of the
neuroWalknet paper (:mod:`nwn_dsl.colours`).

SVG/PNG use Graphviz ``dot`` when it is installed and a built-in matplotlib layout (units
boxed by group, boxes shelf-packed in declaration order) when it is not, so diagrams work on
machines without Graphviz.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import textwrap
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

import networkx as nx

from . import expr as ex
from .colours import PALETTE, group_colour, node_colour
from .errors import suggest
from .views import ordered_subgraph

__all__ = [
    "COLLAPSE", "DIFF_ADDED_FILL", "DIFF_COLOURS", "DOT_TIMEOUT", "Exported", "FORMATS", "INJECTION_COLOUR",
    "LABELLED_EDGES", "PALETTE", "RENDERERS", "SHAPES", "SMALL_GRAPH", "dot_quote", "edge_label", "export",
    "graphml_graph", "group_colour", "layered_positions", "layout_boxes", "node_colour", "node_label",
    "node_positions", "render", "render_graphviz", "render_matplotlib", "select", "to_dot", "to_graphml",
]

FORMATS = ("dot", "graphml", "svg", "png")
RENDERERS = ("auto", "graphviz", "matplotlib")
#: ``collapse`` of :func:`export`: nothing, or one node per group.
COLLAPSE = (None, "groups")
DOT_TIMEOUT = 300.0

INJECTION_COLOUR = "#8b4513"
#: Marks of a diff diagram (``diff`` attribute of nodes and edges, see :mod:`nwn_dsl.diff`):
#: added parts in purple, removed parts dashed grey, changed parts outlined in orange.
DIFF_COLOURS = {"added": "#8e24aa", "removed": "#9e9e9e", "changed": "#ef6c00"}
DIFF_ADDED_FILL = "#e8c8f0"
SHAPES = {"leaky": "ellipse", "bandpass": "doublecircle", "input": "box", "population": "box",
          "constant": "diamond", "group": "box3d"}


class Exported(NamedTuple):
    """Where :func:`export` wrote the diagram and what produced it.

    Attributes
    ----------
    path : pathlib.Path
    renderer : str
        ``"graphviz"``, ``"matplotlib"``, ``"text"`` (DOT) or ``"networkx"`` (GraphML).
    """

    path: Path
    renderer: str  # "text" (DOT), "networkx" (GraphML), "graphviz" or "matplotlib"


# ---------------------------------------------------------------- selection


def select(G: nx.MultiDiGraph, module: str | None = None, instance: str | None = None) -> nx.MultiDiGraph:
    """The part of a circuit graph a diagram shows.

    One instance (with the global units it touches), a module's first instance, or the whole
    graph: a diagram of one leg is what people usually want to read.

    Parameters
    ----------
    G : networkx.MultiDiGraph
    module : str, optional
    instance : str, optional

    Returns
    -------
    networkx.MultiDiGraph

    Raises
    ------
    ValueError
        An unknown module or instance (with the known ones).
    """
    if module is not None and instance is not None:
        raise ValueError("select either a module or an instance, not both")
    instances: dict[str, str] = G.graph.get("instances", {})
    if module is not None:
        instance = _first_instance(G, module)
    if instance is None:
        return G
    if instance not in instances:
        raise ValueError(f"no instance '{instance}'{suggest(instance, instances)}; "
                         f"instances: {', '.join(instances) or '(none)'}")
    own = {n for n, d in G.nodes(data=True) if d.get("instance") == instance}
    sub = ordered_subgraph(G, own | _globals_used_by(G, instance, own))
    sub.graph["selection"] = f"instance {instance} (module {instances[instance]})"
    return sub


def _globals_used_by(G: nx.MultiDiGraph, instance: str, own: set[str]) -> set[str]:
    """Global units wired to the instance or read by its expressions (currents, conditions,
    modulated weights): global units enter modules through expressions, not synapses."""
    used = {m for n in own for m in nx.all_neighbors(G, n)}
    exprs: list[ex.Node] = [d["weight_expr"] for u, _, d in G.edges(data=True)
                            if u in own and isinstance(d.get("weight_expr"), ex.Node)]
    for st in G.graph.get("statements", []):
        if getattr(st, "instance", None) == instance:
            exprs += [st.when] if st.when is not None else []
            exprs += [a.value for a in st.actions]
    used |= {name.id for e in exprs for name in ex.names(e)}
    return {n for n in used if n in G and G.nodes[n].get("instance") == ""}


def _first_instance(G: nx.MultiDiGraph, module: str) -> str:
    instances: dict[str, str] = G.graph.get("instances", {})
    modules = list(G.graph.get("modules", {})) or sorted(set(instances.values()))
    if module not in modules:
        raise ValueError(f"no module '{module}'{suggest(module, modules)}; modules: {', '.join(modules)}")
    for name, mod in instances.items():
        if mod == module:
            return name
    raise ValueError(f"module '{module}' has no instances, so it has no units to draw")


# ---------------------------------------------------------------- colours and labels


def node_label(attrs: dict, name: str) -> str:
    """A unit's label, with its reference number (the paper's numbering) below when it has one.

    Parameters
    ----------
    attrs : dict
    name : str
        Used when the unit has no label.

    Returns
    -------
    str
    """
    label = str(attrs.get("label") or attrs.get("local") or name)
    ref = attrs.get("ref")
    return f"{label}\n({ref})" if ref is not None else label


def edge_label(attrs: dict) -> str:
    """An edge's label: its weight to 4 significant digits, a modulated weight's expression, or an injection's gain.

    A summed edge of :func:`nwn_dsl.views.collapse_groups` reads ``Σ1.5 (3)``: the sum and the
    number of connections, plus how many have per-step weights (not in the sum).

    Parameters
    ----------
    attrs : dict

    Returns
    -------
    str
    """
    if "count" in attrs:
        total = attrs.get("gain") if attrs.get("kind") == "injection" else attrs.get("weight")
        prefix = "Σ×" if attrs.get("kind") == "injection" else "Σ"
        modulated = f" +{attrs['modulated']} modulated" if attrs.get("modulated") else ""
        return f"{prefix}{_number(total)} ({attrs['count']}){modulated}"
    if attrs.get("kind") == "injection":
        return f"{attrs.get('rule', '')} ×{_number(attrs.get('gain'))}"
    if attrs.get("modulated"):
        return str(attrs.get("weight_text") or "")
    return _number(attrs.get("weight"))


def _number(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, (int, float)) else ""


def _group_title(instance: str, group: str, grouped: bool = True) -> str:
    """``FL · alpha_pro``; only the instance when the nodes are groups themselves (``grouped`` false)."""
    return " · ".join(p for p in (instance or "global", (group or "ungrouped") if grouped else "") if p)


# ---------------------------------------------------------------- DOT


def dot_quote(text: Any) -> str:
    """A DOT double-quoted string: backslashes and quotes escaped, newlines as centred line breaks.

    Parameters
    ----------
    text : object

    Returns
    -------
    str
    """
    s = str(text).replace("\\", "\\\\").replace('"', '\\"')
    return '"' + s.replace("\r\n", "\n").replace("\n", "\\n") + '"'


def _dot_attrs(attrs: dict[str, Any]) -> str:
    return "[" + ", ".join(f"{k}={dot_quote(v)}" for k, v in attrs.items()) + "]"


def _clusters(G: nx.MultiDiGraph) -> dict[str, dict[str, list[str]]]:
    """instance → group → node names, in declaration order."""
    result: dict[str, dict[str, list[str]]] = {}
    for name, d in G.nodes(data=True):
        result.setdefault(d.get("instance") or "", {}).setdefault(d.get("group") or "", []).append(name)
    return result


def _dot_node(name: str, d: dict) -> str:
    kind = d.get("kind", "leaky")
    attrs: dict[str, Any] = {"label": node_label(d, name), "shape": SHAPES.get(kind, "ellipse"),
                             "fillcolor": node_colour(d),
                             "tooltip": "\n".join(p for p in (name, d.get("doc") or "", d.get("loc") or "") if p)}
    if kind == "population":
        attrs.update(fontsize="7", width="0.3", height="0.2", margin="0.02")
    attrs.update(_dot_diff_node(d.get("diff")))
    return f"{dot_quote(name)} {_dot_attrs(attrs)};"


def _dot_diff_node(mark: str | None) -> dict[str, str]:
    if mark == "added":
        return {"color": DIFF_COLOURS["added"], "fillcolor": DIFF_ADDED_FILL, "fontcolor": DIFF_COLOURS["added"],
                "penwidth": "3"}
    if mark == "removed":
        return {"style": "dashed", "color": DIFF_COLOURS["removed"], "fontcolor": DIFF_COLOURS["removed"],
                "penwidth": "2"}
    if mark == "changed":
        return {"color": DIFF_COLOURS["changed"], "penwidth": "4"}
    return {}


def _dot_edge(u: str, v: str, d: dict) -> str:
    attrs: dict[str, Any] = {"label": edge_label(d)}
    if d.get("kind") == "injection":
        attrs.update(style="dashed", color=INJECTION_COLOUR, fontcolor=INJECTION_COLOUR, arrowhead="vee")
    elif d.get("sign") == "inhibitory":
        attrs.update(arrowhead="dot")
    else:
        attrs.update(arrowhead="onormal")
    if d.get("modulated"):
        attrs["style"] = "bold"
    if d.get("twin_copy"):
        attrs.update(color="gray55", fontcolor="gray55")
    mark = d.get("diff")
    if mark in DIFF_COLOURS:
        attrs.update(color=DIFF_COLOURS[mark], fontcolor=DIFF_COLOURS[mark], penwidth="2.5")
        if mark == "removed":
            attrs["style"] = "dashed"
    return f"{dot_quote(u)} -> {dot_quote(v)} {_dot_attrs(attrs)};"


def _diff_legend(G: nx.MultiDiGraph) -> str:
    """The title suffix of a diff diagram (empty for an ordinary diagram)."""
    marks = {d.get("diff") for _, d in G.nodes(data=True)} | {d.get("diff") for _, _, d in G.edges(data=True)}
    if not marks & set(DIFF_COLOURS):
        return ""
    return "\nadded: purple · removed: dashed grey · changed: orange outline"


def to_dot(G: nx.MultiDiGraph) -> str:
    """Graphviz DOT text of a circuit graph.

    Clusters per group (inside clusters per instance when several instances are drawn),
    inhibitory edges ending in dots, excitatory in open triangles, injections dashed; every name
    and label is quoted (:func:`dot_quote`).

    Parameters
    ----------
    G : networkx.MultiDiGraph

    Returns
    -------
    str
    """
    title = G.graph.get("name") or "circuit"
    if G.graph.get("selection"):
        title += f" — {G.graph['selection']}"
    title += _diff_legend(G)
    graph_attrs = {"label": title, "labelloc": "t", "rankdir": "LR", "fontname": "Helvetica", "newrank": "true"}
    lines = [f"digraph {dot_quote(G.graph.get('name') or 'circuit')} {{",
             f"  graph {_dot_attrs(graph_attrs)};",
             f"  node {_dot_attrs({'style': 'filled', 'fontname': 'Helvetica', 'fontsize': '9'})};",
             f"  edge {_dot_attrs({'fontname': 'Helvetica', 'fontsize': '7', 'arrowsize': '0.6'})};"]
    clusters = _clusters(G)
    per_instance = sum(1 for inst in clusters if inst) > 1
    counter = 0
    for instance, groups in clusters.items():
        indent = "  "
        if per_instance and instance:
            lines.append(f"  subgraph {dot_quote(f'cluster_{counter}')} {{")
            lines.append(f"    label={dot_quote(instance)}; style=rounded; color=gray40;")
            counter += 1
            indent = "    "
        for group, names in groups.items():
            if group:
                lines.append(f"{indent}subgraph {dot_quote(f'cluster_{counter}')} {{")
                lines.append(f"{indent}  label={dot_quote(group)}; style=\"rounded,filled\"; fillcolor=gray97; "
                             "color=gray70;")
                counter += 1
            inner = indent + ("  " if group else "")
            lines.extend(inner + _dot_node(n, G.nodes[n]) for n in names)
            if group:
                lines.append(f"{indent}}}")
        if indent != "  ":
            lines.append("  }")
    lines.extend("  " + _dot_edge(u, v, d) for u, v, d in G.edges(data=True))
    lines.append("}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- GraphML


def _plain(value: Any) -> Any:
    """A JSON-compatible form of graph data (expressions become their text)."""
    if isinstance(value, ex.Node):
        return ex.to_text(value)
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, set)):
        return [_plain(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def _scalar(value: Any) -> Any:
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, ex.Node):
        return ex.to_text(value)
    return json.dumps(_plain(value))


def _column_types(rows: Iterable[dict]) -> dict[str, type]:
    """One GraphML type per attribute name, so that every tool sees a single key per name."""
    seen: dict[str, set[type]] = {}
    for row in rows:
        for k, v in row.items():
            types_of_k = seen.setdefault(k, set())
            if v is not None:
                types_of_k.add(type(_scalar(v)))
    types: dict[str, type] = {}
    for k, ts in seen.items():
        if ts == {bool}:
            types[k] = bool
        elif ts and ts <= {int}:
            types[k] = int
        elif ts and ts <= {int, float}:
            types[k] = float
        else:
            types[k] = str
    return types


def _convert_row(row: dict, types: dict[str, type]) -> dict:
    """Typed values; None is "" in text columns and left out (GraphML's missing value) otherwise."""
    out: dict[str, Any] = {}
    for k, t in types.items():
        v = row.get(k)
        if v is None:
            if t is str and k in row:
                out[k] = ""
            continue
        v = _scalar(v)
        out[k] = float(v) if t is float else (str(v) if t is str else v)
    return out


def graphml_graph(G: nx.MultiDiGraph) -> nx.MultiDiGraph:
    """A copy of ``G`` whose every attribute is a GraphML scalar.

    Compound graph data become JSON strings and ``statements`` (Python objects of the compiler)
    are dropped.

    Parameters
    ----------
    G : networkx.MultiDiGraph

    Returns
    -------
    networkx.MultiDiGraph
    """
    H = nx.MultiDiGraph()
    node_types = _column_types(d for _, d in G.nodes(data=True))
    for n, d in G.nodes(data=True):
        H.add_node(n, **_convert_row(d, node_types))
    edge_types = _column_types(d for _, _, d in G.edges(data=True))
    for u, v, k, d in G.edges(keys=True, data=True):
        H.add_edge(u, v, key=k, **_convert_row(d, edge_types))
    for k, v in G.graph.items():
        if k != "statements" and v is not None:
            H.graph[k] = _scalar(v)
    return H


def to_graphml(G: nx.MultiDiGraph, path: str | Path) -> Path:
    """Write GraphML (for yEd, Gephi, Cytoscape) through :func:`networkx.write_graphml`.

    Parameters
    ----------
    G : networkx.MultiDiGraph
    path : str or pathlib.Path

    Returns
    -------
    pathlib.Path
    """
    path = Path(path)
    nx.write_graphml(graphml_graph(G), path)
    return path


# ---------------------------------------------------------------- rendering


def render(G: nx.MultiDiGraph, path: str | Path, fmt: str = "svg", renderer: str = "auto") -> str:
    """Draw ``G`` as SVG or PNG.

    ``auto`` uses Graphviz when ``dot`` is on PATH and falls back to matplotlib if it fails.

    Parameters
    ----------
    G : networkx.MultiDiGraph
    path : str or pathlib.Path
    fmt : str, optional
        ``"svg"`` or ``"png"``.
    renderer : str, optional
        ``"auto"``, ``"graphviz"`` or ``"matplotlib"``.

    Returns
    -------
    str
        ``"graphviz"`` or ``"matplotlib"``, whichever drew it.

    Raises
    ------
    ValueError
        An unknown format or renderer.
    RuntimeError
        ``renderer="graphviz"`` without a working ``dot``.
    """
    if fmt not in ("svg", "png"):
        raise ValueError(f"render format must be svg or png, got '{fmt}'{suggest(fmt, ('svg', 'png'))}")
    if renderer not in RENDERERS:
        raise ValueError(f"unknown renderer '{renderer}'{suggest(renderer, RENDERERS)}; use {', '.join(RENDERERS)}")
    path = Path(path)
    if renderer in ("auto", "graphviz"):
        dot = shutil.which("dot")
        if dot is None and renderer == "graphviz":
            raise RuntimeError("the Graphviz renderer needs the 'dot' program (e.g. apt-get install graphviz)")
        if dot is not None:
            try:
                render_graphviz(G, path, fmt, dot)
                return "graphviz"
            except (subprocess.SubprocessError, OSError):
                if renderer == "graphviz":
                    raise
    render_matplotlib(G, path, fmt)
    return "matplotlib"


def render_graphviz(G: nx.MultiDiGraph, path: Path, fmt: str, dot: str = "dot") -> None:
    """Run ``dot`` on :func:`to_dot` text; a timeout keeps a huge graph from hanging the command line.

    Parameters
    ----------
    G : networkx.MultiDiGraph
    path : pathlib.Path
    fmt : str
    dot : str, optional
        The Graphviz executable.

    Raises
    ------
    subprocess.CalledProcessError
        ``dot`` failed.
    """
    result = subprocess.run([dot, f"-T{fmt}", "-o", str(path)], input=to_dot(G).encode(), capture_output=True,
                            timeout=DOT_TIMEOUT)
    if result.returncode != 0:
        message = result.stderr.decode(errors="replace").strip()
        raise subprocess.CalledProcessError(result.returncode, result.args, stderr=message or "(no message)")


class _Box(NamedTuple):
    key: tuple[str, str]
    names: list[str]
    cols: int
    rows: int
    x: float
    y: float  # top edge; y grows downwards in layout units, flipped when drawn


_PAD = 0.2  # inside a group box, left, right and bottom
_TITLE = 0.55  # height of a group box's title band
_GAP = 0.3  # between group boxes


def _box_size(cols: int, rows: int) -> tuple[float, float]:
    return cols + 2 * _PAD, rows + _TITLE + _PAD


def _box_shape(n: int) -> tuple[int, int]:
    cols = max(1, math.ceil(math.sqrt(n * 1.6)))
    return cols, math.ceil(n / cols)


def layout_boxes(G: nx.MultiDiGraph, aspect: float = 4 / 3) -> tuple[list[_Box], float, float]:
    """Group boxes shelf-packed in declaration order; of several shelf widths the one that best fills the aspect wins.

    Parameters
    ----------
    G : networkx.MultiDiGraph
    aspect : float, optional
        Width / height of the canvas.

    Returns
    -------
    (list, float, float)
        The boxes, and the total width and height (layout units are node cells).
    """
    groups: dict[tuple[str, str], list[str]] = {}
    for name, d in G.nodes(data=True):
        groups.setdefault((d.get("instance") or "", d.get("group") or ""), []).append(name)
    items = [(key, names, *_box_shape(len(names))) for key, names in groups.items()]
    widths = [_box_size(c, r)[0] for _, _, c, r in items]
    lo, hi = max(widths, default=1.0), sum(w + _GAP for w in widths) or 1.0
    best = None
    for i in range(41):
        packed = _shelf_pack(items, lo + (hi - lo) * i / 40)
        fill = min(aspect / packed[1], 1 / packed[2])  # canvas scale that fits the packing
        if best is None or fill > best[0]:
            best = (fill, packed)
    assert best is not None
    return best[1]


def _shelf_pack(items: list, target: float) -> tuple[list[_Box], float, float]:
    boxes, x, y, shelf, width = [], 0.0, 0.0, 0.0, 0.0
    for key, names, cols, rows in items:
        w, h = _box_size(cols, rows)
        if x > 0 and x + w > target:
            x, y, shelf = 0.0, y + shelf + _GAP, 0.0
        boxes.append(_Box(key, names, cols, rows, x, y))
        x, shelf, width = x + w + _GAP, max(shelf, h), max(width, x + w)
    return boxes, max(width, 1.0), max(y + shelf, 1.0)


def node_positions(boxes: list[_Box]) -> dict[str, tuple[float, float]]:
    """Cell centres of every node (y downwards), row by row inside its group box.

    Parameters
    ----------
    boxes : list
        From :func:`layout_boxes`.

    Returns
    -------
    dict of str to (float, float)
    """
    pos = {}
    for b in boxes:
        for i, name in enumerate(b.names):
            r, c = divmod(i, b.cols)
            pos[name] = (b.x + _PAD + c + 0.5, b.y + _TITLE + r + 0.5)
    return pos


#: Graphs up to this many units are drawn at a readable scale on a figure sized to them, with
#: edge labels; larger ones fill a poster-sized figure.
SMALL_GRAPH = 60
#: Largest figure of a small graph (inches): 1,728 × 1,008 px in a browser, one screen.
_SMALL_MAX = (18.0, 10.5)
#: Edge labels are drawn on small graphs with up to this many edges (beyond, they overlap).
LABELLED_EDGES = 45
_INCH_PER_CELL = 0.8
_COLUMN_GAP = 3.2  # layout units between the columns of a neighbourhood
_ROW_GAP = 1.25


def layered_positions(G: nx.MultiDiGraph) -> tuple[dict[str, tuple[float, float]], float, float]:
    """Positions (y downwards) of a graph whose nodes have a ``column`` (see
    :func:`nwn_dsl.views.neighbourhood`): one column per value, the focus in the middle; in
    each column, units ordered by the mean row of their neighbours in the column next nearer
    the focus (fewer crossings), then in declaration order.

    Parameters
    ----------
    G : networkx.MultiDiGraph
        A neighbourhood of :func:`nwn_dsl.views.neighbourhood`.

    Returns
    -------
    (dict, float, float)
        Node → (x, y), and the width and height in layout units (one unit cell).
    """
    columns: dict[int, list[str]] = {}
    for n, d in G.nodes(data=True):
        columns.setdefault(int(d["column"]), []).append(n)
    tallest = max((len(v) for v in columns.values()), default=1)
    lo = min(columns, default=0)
    row: dict[str, float] = {}
    for c in sorted(columns, key=lambda c: (abs(c), c > 0)):
        names = columns[c]
        if c != 0:
            inner = c + 1 if c < 0 else c - 1
            def key(n: str, inner: int = inner) -> float:
                near = [row[m] for m in nx.all_neighbors(G, n) if m in row and int(G.nodes[m]["column"]) == inner]
                return sum(near) / len(near) if near else float("inf")
            names = sorted(names, key=key)
        offset = (tallest - len(names)) / 2
        for i, n in enumerate(names):
            row[n] = offset + i
    pos = {n: (1.0 + (int(G.nodes[n]["column"]) - lo) * _COLUMN_GAP, 0.8 + row[n] * _ROW_GAP) for n in G}
    width = 2.0 + (max(columns, default=0) - lo) * _COLUMN_GAP
    return pos, width, 1.1 + (tallest - 1) * _ROW_GAP + 0.5


def render_matplotlib(G: nx.MultiDiGraph, path: str | Path, fmt: str = "svg") -> None:
    """The Graphviz-free diagram: boxes per group, Fig 2 colours, triangle and dot arrowheads.

    A neighbourhood (nodes with ``column``) is drawn in columns, causes left and effects right;
    a small graph (up to :data:`SMALL_GRAPH` units) on a figure sized to it with its edge
    labels. A bare :class:`~matplotlib.figure.Figure` (no pyplot) leaves the caller's backend
    alone.

    Parameters
    ----------
    G : networkx.MultiDiGraph
    path : str or pathlib.Path
    fmt : str, optional
    """
    from matplotlib.figure import Figure

    small = G.number_of_nodes() <= SMALL_GRAPH
    layered = small and G.number_of_nodes() > 0 and all("column" in d for _, d in G.nodes(data=True))
    scale = max(1.0, min(2.5, math.sqrt(G.number_of_nodes() / 300)))
    if layered:
        boxes: list[_Box] = []
        raw, width, height = layered_positions(G)
    else:
        aspect = 16 / 9 if small else (24 * 0.98) / (18 * 0.95)
        boxes, width, height = layout_boxes(G, aspect=aspect)
        raw = node_positions(boxes)
    pos = {n: (x, height - y) for n, (x, y) in raw.items()}
    span_w, span_h = width + 2 * _GAP, height + 2 * _GAP
    if small:
        inch = min(_INCH_PER_CELL, _SMALL_MAX[0] / span_w, (_SMALL_MAX[1] - 1.6) / span_h)
        axes_w, axes_h = span_w * inch, span_h * inch
        fig_w, fig_h = max(axes_w, 7.0), axes_h + 1.6  # title band 0.6 in, legend band 1.0 in
        fig = Figure(figsize=(fig_w, fig_h))
        ax = fig.add_axes(((fig_w - axes_w) / 2 / fig_w, 1.0 / fig_h, axes_w / fig_w, axes_h / fig_h))
        unit_pts = inch * 72
        font = max(5.0, min(8.5, 0.16 * unit_pts))
    else:
        fig_w, fig_h = 24 * scale, 18 * scale
        fig = Figure(figsize=(fig_w, fig_h))
        ax = fig.add_axes((0.01, 0.01, 0.98, 0.95))
        unit_pts = min(fig_w * 0.98 / span_w, fig_h * 0.95 / span_h) * 72
        font = max(1.5, min(7.0, 0.075 * unit_pts))
    ax.set_xlim(-_GAP, width + _GAP)
    ax.set_ylim(-_GAP, height + _GAP)
    ax.set_aspect("equal", adjustable="box")
    ax.axis("off")
    _draw_boxes(ax, boxes, height, font, grouped=not any(d.get("kind") == "group" for _, d in G.nodes(data=True)))
    _draw_edges(ax, G, pos, radius=0.2, unit_pts=unit_pts, bow=layered, line_width=0.8 if small else None)
    if small and G.number_of_edges() <= LABELLED_EDGES:
        _draw_edge_labels(ax, G, pos, font * 0.85, bow=layered)
    _draw_nodes(ax, G, pos, unit_pts, font, names=small)
    _draw_legend(fig, font if small else font * 1.8, bottom=small)
    title = G.graph.get("name") or "circuit"
    if G.graph.get("selection"):
        title += f" — {G.graph['selection']}"
    title += _diff_legend(G)
    what = "groups" if any(d.get("kind") == "group" for _, d in G.nodes(data=True)) else "units"
    title = f"{title}  ({G.number_of_nodes()} {what}, {G.number_of_edges()} connections)"
    size = font * (1.3 if small else 2)
    title = "\n".join(textwrap.wrap(title, max(20, int(fig_w * 72 / (size * 0.6))))) if small else title
    fig.suptitle(title, fontsize=size, y=1 - 0.1 / fig_h if small else 0.99, va="top" if small else "center")
    fig.savefig(path, format=fmt, dpi=110 if small else (150 if scale == 1.0 else 100))


def _draw_edge_labels(ax, G: nx.MultiDiGraph, pos: dict, font: float, bow: bool = False) -> None:
    """Each connection's weight (or gain) at the middle of its line, on a white patch."""
    for u, v, d in G.edges(data=True):
        if u == v:
            continue
        points = _edge_path(pos[u], pos[v], 0.0, bow)[0]
        x, y = points[1] if len(points) == 3 else ((points[0][0] + points[1][0]) / 2, (points[0][1] + points[1][1]) / 2)
        text = edge_label(d)
        if text:
            ax.text(x, y, text, ha="center", va="center", fontsize=font, zorder=5.5,
                    color=INJECTION_COLOUR if d.get("kind") == "injection" else "#303030",
                    bbox={"boxstyle": "round,pad=0.1", "facecolor": "white", "edgecolor": "none", "alpha": 0.85})


def _draw_boxes(ax, boxes: list[_Box], height: float, font: float, grouped: bool = True) -> None:
    from matplotlib.patches import FancyBboxPatch

    for b in boxes:
        w, h = _box_size(b.cols, b.rows)
        top = height - b.y
        ax.add_patch(FancyBboxPatch((b.x + 0.1, top - h + 0.1), w - 0.2, h - 0.2, boxstyle="round,pad=0.05",
                                    facecolor="#f6f6f6", edgecolor="#9a9a9a", linewidth=0.6, zorder=0))
        ax.text(b.x + w / 2, top - _TITLE * 0.5, _group_title(*b.key, grouped), ha="center", va="center",
                fontsize=font * 1.15, fontweight="bold", zorder=1)


def _edge_geometry(p: tuple[float, float], q: tuple[float, float], radius: float):
    """Start, end and unit direction of an edge trimmed to the node rims and shifted a little to
    the right of its direction, so that a -> b and b -> a stay apart."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    length = math.hypot(dx, dy) or 1.0
    ux, uy = dx / length, dy / length
    ox, oy = uy * 0.05, -ux * 0.05
    start = (p[0] + ux * radius + ox, p[1] + uy * radius + oy)
    end = (q[0] - ux * radius + ox, q[1] - uy * radius + oy)
    return start, end, (ux, uy)


def _edge_path(p: tuple[float, float], q: tuple[float, float], radius: float, bow: bool):
    """The points of an edge's line, its end and the direction it arrives in. With ``bow``, an
    edge between two units of one column bends out to the side instead of crossing the units
    between them."""
    if not bow or abs(p[0] - q[0]) > 1e-9:
        start, end, direction = _edge_geometry(p, q, radius)
        return [start, end], end, direction
    side = (p[0] + 0.9, (p[1] + q[1]) / 2)
    start = _edge_geometry(p, side, radius)[0]
    end, direction = _edge_geometry(side, q, radius)[1:]
    return [start, side, end], end, direction


def _draw_edges(ax, G: nx.MultiDiGraph, pos: dict, radius: float, unit_pts: float, bow: bool = False,
                line_width: float | None = None) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    styles = {"excitatory": ([], "#303030", "solid"), "inhibitory": ([], "black", "solid"),
              "injection": ([], INJECTION_COLOUR, "dashed")}
    triangles, dots, loops = [], [], []
    for u, v, d in G.edges(data=True):
        if u == v:
            loops.append(pos[u])
            continue
        points, end, (ux, uy) = _edge_path(pos[u], pos[v], radius, bow)
        kind = "injection" if d.get("kind") == "injection" else ("inhibitory" if d.get("sign") == "inhibitory"
                                                                  else "excitatory")
        styles[kind][0].append(points)
        if kind == "inhibitory":
            dots.append(end)
        else:
            base = (end[0] - ux * 0.16, end[1] - uy * 0.16)
            px, py = -uy * 0.07, ux * 0.07
            triangles.append((end, (base[0] + px, base[1] + py), (base[0] - px, base[1] - py)))
    line_width = line_width or max(0.15, min(0.6, unit_pts / 250))
    for mark, colour in DIFF_COLOURS.items():
        marked = [_edge_path(pos[u], pos[v], radius, bow)[0] for u, v, d in G.edges(data=True)
                  if d.get("diff") == mark and u != v]
        if marked:
            styles[mark] = (marked, colour, "dashed" if mark == "removed" else "solid")
    for kind, (segments, colour, style) in styles.items():
        if segments:
            width = line_width * (4 if kind in DIFF_COLOURS else 1)
            ax.add_collection(LineCollection(segments, colors=colour, linewidths=width, linestyles=style,
                                             alpha=0.55, zorder=2))
    if triangles:
        ax.add_collection(PolyCollection(triangles, facecolors="white", edgecolors="#202020",
                                         linewidths=line_width, zorder=3))
    if dots:
        xs, ys = zip(*dots)
        ax.scatter(xs, ys, s=(0.09 * unit_pts) ** 2, c="black", linewidths=0, zorder=3)
    if loops:
        xs, ys = zip(*loops)
        ax.scatter(xs, [y + radius for y in ys], s=(0.18 * unit_pts) ** 2, facecolors="none",
                   edgecolors="#303030", linewidths=line_width, zorder=3)


_MARKERS = {"leaky": ("o", 0.4), "bandpass": ("o", 0.4), "input": ("s", 0.36), "population": ("s", 0.22),
            "constant": ("D", 0.3), "group": ("s", 0.42)}


def _draw_nodes(ax, G: nx.MultiDiGraph, pos: dict, unit_pts: float, font: float, names: bool = False) -> None:
    """Markers by kind (circle, double circle for band-pass, squares for inputs and population
    elements, diamonds for constants), the ref number inside and the label below; with
    ``names``, the flat name below the label in grey (what the circuit files call the unit)."""
    by_marker: dict[tuple[str, float], tuple[list, list, list]] = {}
    rings: list[tuple[float, float]] = []
    for name, d in G.nodes(data=True):
        marker = _MARKERS.get(d.get("kind", "leaky"), ("o", 0.4))
        xs, ys, colours = by_marker.setdefault(marker, ([], [], []))
        x, y = pos[name]
        xs.append(x)
        ys.append(y)
        colours.append(node_colour(d))
        if d.get("kind") == "bandpass":
            rings.append((x, y))
        ref = d.get("ref")
        if ref is not None:
            ax.text(x, y, str(ref), ha="center", va="center", fontsize=font * 0.9, zorder=6)
        label = str(d.get("label") or d.get("local") or name)
        ax.text(x, y - 0.27, label, ha="center", va="top", fontsize=font, zorder=6, clip_on=True)
        if names and d.get("kind") != "group" and label != name:
            ax.text(x, y - 0.27 - font / unit_pts * 1.25, name, ha="center", va="top", fontsize=font * 0.75,
                    color="#5f6368", zorder=6, clip_on=True)
    if rings:
        xs, ys = zip(*rings)
        ax.scatter(xs, ys, s=(0.5 * unit_pts) ** 2, facecolors="none", edgecolors="black", linewidths=0.5, zorder=4)
    for (marker, size), (xs, ys, colours) in by_marker.items():
        ax.scatter(xs, ys, s=(size * unit_pts) ** 2, marker=marker, c=colours, edgecolors="black",
                   linewidths=0.5, zorder=5)
    _draw_node_marks(ax, G, pos, unit_pts)


def _draw_node_marks(ax, G: nx.MultiDiGraph, pos: dict, unit_pts: float) -> None:
    """Rings around the units of a diff diagram: purple (added), dashed grey (removed), orange (changed)."""
    for mark, colour in DIFF_COLOURS.items():
        marked = [pos[n] for n, d in G.nodes(data=True) if d.get("diff") == mark]
        if not marked:
            continue
        xs, ys = zip(*marked)
        ax.scatter(xs, ys, s=(0.55 * unit_pts) ** 2, facecolors=DIFF_ADDED_FILL if mark == "added" else "none",
                   edgecolors=colour, linewidths=2.0, linestyles="dashed" if mark == "removed" else "solid",
                   zorder=4.5)


def _draw_legend(fig, font: float, bottom: bool = False) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    meaning = [("swing / sensory", "green"), ("stance", "blue"), ("output", "red"), ("rules", "brown"),
               ("rule 5", "ochre"), ("rule P", "lightyellow"), ("SRP", "pink"), ("motivation", "grey"),
               ("central", "white")]
    handles: list = [Patch(facecolor=PALETTE[c], edgecolor="black", label=t) for t, c in meaning]
    handles += [Line2D([], [], color="#303030", marker=">", markerfacecolor="white", label="excitatory"),
                Line2D([], [], color="black", marker="o", markersize=3, label="inhibitory"),
                Line2D([], [], color=INJECTION_COLOUR, linestyle="--", label="injection")]
    if bottom:
        fig.legend(handles=handles, loc="lower center", fontsize=font * 0.85, frameon=False, ncol=6)
    else:
        fig.legend(handles=handles, loc="lower right", fontsize=font, frameon=True, ncol=2)


# ---------------------------------------------------------------- convenience


def export(path_or_graph: str | Path | nx.MultiDiGraph, out: str | Path, fmt: str, module: str | None = None,
           instance: str | None = None, overlays: Iterable[str | Path] = (), renderer: str = "auto",
           focus: str | None = None, hops: int = 1, collapse: str | None = None,
           params: Mapping[str, float] | None = None) -> Exported:
    """``nwn diagram``: load (or take) a circuit graph, select a part, write it in ``fmt``.

    Parameters
    ----------
    path_or_graph : str or pathlib.Path or networkx.MultiDiGraph
        A circuit file (with ``overlays`` and ``params`` applied), or a graph.
    out : str or pathlib.Path
    fmt : str
        ``"dot"``, ``"graphml"``, ``"svg"`` or ``"png"``.
    module, instance : str, optional
        What to draw (:func:`select`).
    overlays : iterable of str or pathlib.Path, optional
    renderer : str, optional
        For svg and png: ``auto`` (Graphviz when installed), ``graphviz`` or ``matplotlib``.
    focus : str, optional
        Draw only the neighbourhood of a unit (or of a recorded signal ``INSTANCE.SIGNAL``).
    hops : int, optional
        Connections upstream and downstream of the focus (:func:`nwn_dsl.views.neighbourhood`).
    collapse : str, optional
        ``"groups"``: one node per group, connections summed (:func:`nwn_dsl.views.collapse_groups`).
    params : mapping of str to float, optional
        Global parameters to set (``--set``).

    Returns
    -------
    Exported

    Raises
    ------
    ValueError
        An unknown format, collapse mode, module, instance or unit (the message names it).
    CircuitError
        The circuit is invalid.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from nwn_dsl.library import library_path
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "fl.dot"
    >>> export(library_path("neurowalknet/hexapod.yaml"), out, "dot", instance="FL").renderer
    'text'
    >>> out.read_text().startswith("digraph")
    True
    >>> export(library_path("neurowalknet/hexapod.yaml"), out, "dot", focus="FL.swing").path == out
    True
    """
    from . import views

    if fmt not in FORMATS:
        raise ValueError(f"unknown diagram format '{fmt}'{suggest(fmt, FORMATS)}; use {', '.join(FORMATS)}")
    if collapse not in COLLAPSE:
        raise ValueError(f"unknown collapse mode '{collapse}'{suggest(str(collapse), COLLAPSE[1:])}; "
                         f"use {', '.join(str(c) for c in COLLAPSE[1:])}")
    if focus is not None and (module is not None or instance is not None):
        raise ValueError("a focus selects its own part of the circuit: give it without a module or instance")
    if isinstance(path_or_graph, nx.Graph):
        if tuple(overlays) or params:
            raise ValueError("overlays and parameters apply to a circuit file, not to an already built graph")
        G = path_or_graph
    else:
        from .api import circuit_graph

        G = circuit_graph(path_or_graph, overlays, params)
    if focus is not None:
        G = views.neighbourhood(G, views.resolve_units(G, focus), hops, title=focus)
    else:
        G = select(G, module=module, instance=instance)
    if collapse == "groups":
        G = views.collapse_groups(G)
    out = Path(out)
    if fmt == "dot":
        out.write_text(to_dot(G), encoding="utf-8")
        return Exported(out, "text")
    if fmt == "graphml":
        return Exported(to_graphml(G, out), "networkx")
    return Exported(out, render(G, out, fmt, renderer))
