"""The explorer's data: a circuit graph turned into one JSON document for the page's script.

Everything the page shows comes from here, and everything here comes from the circuit graph
(:func:`nwn_dsl.circuit_graph`), the diff of :mod:`nwn_dsl.diff` (the changes ``nwn diff``
lists) and, with a run, the traces of :mod:`nwn.explore.traces`. The page adds nothing but
arithmetic: the sums of collapsed connections, which follow
:func:`nwn_dsl.views.collapse_groups`.

Document (``schema`` :data:`SCHEMA`): ``circuit`` (name, files, overlays, parameters set),
``instances``, ``groups`` (key, instance, name, colour, units, collapsed centre ``x``/``y``,
expanded size ``w``/``h``, diff ``mark``), ``units`` (name, label, ref, kind, group index,
offset ``x``/``y`` in the group's box, ``fields`` to show, declaration ``loc``, ``mark``,
``changes``, ``changed``, ``statements`` touching it), ``edges`` (``from``/``to`` unit
indices, kind, sign, ``weight`` (the constant weight or gain; absent for a per-step weight),
``text``, ``rule``, ``loc``, ``mark``, ``change``, ``twin``), ``statements``, ``signals``
(``INSTANCE.SIGNAL`` of the recordings → the units it stands for) and ``changes``.
Empty entries are left out of unit and edge records.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import networkx as nx

from nwn_dsl import expr as ex
from nwn_dsl.diagram import DIFF_COLOURS, edge_label, node_colour
from nwn_dsl.diff import CircuitDiff, focus, highlight_graph
from nwn_dsl.views import collapse_groups, group_key, group_members, resolve_units

from .layout import GROUP_SIZE, UNIT_SIZE, ExplorerLayout, explorer_layout

__all__ = ["SCHEMA", "explorer_document"]

SCHEMA = "nwn.explore/1"
#: Unit attributes listed in the unit's panel, in this order (empty ones are left out).
#: (kind, instance, module and group come from the unit's own keys and its group's.)
_FIELDS = ("sign", "init", "cm", "max", "rise", "fall", "twin_of", "sensor", "pop_index", "doc")


def _lean(record: dict) -> dict:
    """The record without its empty entries (None, False, empty lists and texts): the page reads
    a missing key as empty, and the hexapod's document is a third smaller.

    >>> _lean({"a": None, "b": False, "c": [], "d": 0.0, "e": 0, "f": "x"})
    {'d': 0.0, 'e': 0, 'f': 'x'}
    """
    return {k: v for k, v in record.items()
            if not (v is None or v is False or (isinstance(v, (list, str, dict)) and not v))}


def _text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def display_loc(loc: str, root: Path) -> str:
    """``file:line:column`` with the file relative to the circuit's folder when it is inside it.

    >>> display_loc("/a/b/leg.yaml:3:5", Path("/a/b"))
    'leg.yaml:3:5'
    >>> display_loc("<command line>", Path("/a"))
    '<command line>'
    """
    parts = loc.rsplit(":", 2)
    if len(parts) != 3 or not (parts[1].isdigit() and parts[2].isdigit()):
        return loc
    try:
        file = Path(parts[0]).resolve().relative_to(root).as_posix()
    except (ValueError, OSError):
        file = parts[0]
    return f"{file}:{parts[1]}:{parts[2]}"


def _statement_record(st, root: Path) -> dict:
    actions = []
    for a in st.actions:
        if a.kind == "scale":
            instance, _, synapse = a.target.partition("|")
            actions.append(f"scale {synapse} ({instance or 'global'}) by {ex.to_text(a.value)}")
        else:
            actions.append(f"{a.kind} {a.target} = {ex.to_text(a.value)}")
    return {"label": st.label, "kind": st.group[1], "phase": st.phase, "instance": st.instance,
            "when": ex.to_text(st.when) if st.when is not None else None, "actions": actions,
            "loc": display_loc(str(st.loc), root)}


def _touches(G: nx.MultiDiGraph) -> dict[str, list[tuple[int, str]]]:
    """Unit → (statement index, "writes" or "reads") for every statement naming it."""
    out: dict[str, list[tuple[int, str]]] = {}
    for i, st in enumerate(G.graph.get("statements", [])):
        written = {a.target for a in st.actions if a.target in G}
        read = {n.id for e in ([st.when] if st.when is not None else []) + [a.value for a in st.actions]
                for n in ex.names(e) if n.id in G} - written
        for unit in written:
            out.setdefault(unit, []).append((i, "writes"))
        for unit in sorted(read):
            out.setdefault(unit, []).append((i, "reads"))
    return out


def _signals(G: nx.MultiDiGraph, index: dict[str, int]) -> dict[str, list[int]]:
    """``INSTANCE.SIGNAL`` of every recorded signal → the units it stands for (as ``--focus``)."""
    recordings = G.graph.get("recordings") or {}
    out = {}
    for instance in recordings.get("instances") or []:
        for signal in recordings.get("signals") or {}:
            name = f"{instance}.{signal}"
            if name not in G:
                try:
                    out[name] = [index[u] for u in resolve_units(G, name)]
                except ValueError:
                    continue
    return out


def _change_texts(H: nx.MultiDiGraph, diff: CircuitDiff) -> tuple[dict[str, list[str]], dict[tuple, str]]:
    """The lines of ``nwn diff`` that concern each unit and each connection."""
    units: dict[str, list[str]] = {}
    edges: dict[tuple, str] = {}
    statements = H.graph.get("statements", [])
    for c in diff.changes:
        if c.edge is not None:
            edges[c.edge] = c.text() if c.edge not in edges else f"{edges[c.edge]}; {c.text()}"
        elif c.category == "units":
            units.setdefault(c.nodes[0], []).append(c.text())
        elif c.category in ("conditions", "outputs"):
            for st in statements:
                name = f"{st.instance}.{st.label}" if st.instance else st.label
                if name == c.name and st.instance == c.instance:
                    for a in st.actions:
                        if a.target in H:
                            units.setdefault(a.target, []).append(c.text())
    return units, edges


def explorer_document(base: nx.MultiDiGraph, graph: nx.MultiDiGraph, diff: CircuitDiff, *, circuit: Path,
                      overlays: list[Path], params: dict[str, float], traces: dict | None = None,
                      layout: str = "auto") -> tuple[dict, ExplorerLayout]:
    """The page's JSON document and the layout it uses.

    Parameters
    ----------
    base, graph
        The circuit without and with the overlays and parameters; ``diff`` between them.
    circuit, overlays, params
        What was loaded, for the page's header.
    traces
        Unit name → recorded trace (see :func:`nwn.explore.traces.unit_traces`) plus ``t``.
    layout
        ``auto`` (Graphviz when installed), ``graphviz`` or ``grid``.
    """
    H = highlight_graph(base, graph, diff, None) if diff else graph
    root = circuit.resolve().parent
    lay = explorer_layout(H, layout)
    members = group_members(H)
    group_index = {key: i for i, key in enumerate(members)}
    changed = set(focus(H, 0)) if diff else set()
    unit_changes, edge_changes = _change_texts(H, diff)
    touches = _touches(H)
    series = (traces or {}).get("units", {})

    index = {n: i for i, n in enumerate(H)}
    collapsed = collapse_groups(H)
    groups = []
    for key, names in members.items():
        first = H.nodes[names[0]]
        groups.append({"key": key, "instance": first.get("instance") or "", "name": first.get("group") or "",
                       "colour": collapsed.nodes[key]["colour"],
                       "units": [index[n] for n in names],
                       "x": lay.group_centre[key][0], "y": lay.group_centre[key][1],
                       "w": lay.group_size[key][0], "h": lay.group_size[key][1],
                       "mark": collapsed.nodes[key].get("diff")})
    units = []
    for n, d in H.nodes(data=True):
        key = group_key(d.get("instance") or "", d.get("group") or "")
        record = {"name": n, "label": str(d.get("label") or n), "ref": d.get("ref"), "kind": d.get("kind"),
                  "group": group_index[key], "x": lay.unit_offset[n][0], "y": lay.unit_offset[n][1],
                  "colour": node_colour(d),
                  "fields": [[f, _text(d[f])] for f in _FIELDS if d.get(f) not in (None, "")],
                  "loc": display_loc(str(d.get("loc") or ""), root), "mark": d.get("diff"),
                  "changes": unit_changes.get(n, []), "changed": n in changed,
                  "statements": touches.get(n, [])}
        if n in series:
            record["trace"] = series[n]
        units.append(_lean(record))
    edges = []
    for u, v, k, d in H.edges(keys=True, data=True):
        kind = d.get("kind", "synapse")
        weight = d.get("gain") if kind == "injection" else (None if d.get("modulated") else d.get("weight"))
        edges.append(_lean({"from": index[u], "to": index[v], "kind": kind,
                            "sign": d.get("sign") if kind == "synapse" else None, "weight": weight,
                            "text": edge_label(d), "rule": d.get("rule") if kind == "injection" else None,
                            "loc": display_loc(str(d.get("loc") or ""), root), "mark": d.get("diff"),
                            "change": edge_changes.get((u, v, k)), "twin": bool(d.get("twin_copy"))}))
    instances = [{"name": "", "module": ""}] if any(g["instance"] == "" for g in groups) else []
    instances += [{"name": i, "module": m} for i, m in (H.graph.get("instances") or {}).items()]
    document = {
        "schema": SCHEMA,
        "circuit": {"name": H.graph.get("name") or "", "description": H.graph.get("description") or "",
                    "file": circuit.name, "overlays": [Path(o).name for o in overlays],
                    "params": {k: _text(v) for k, v in params.items()}, "layout": lay.renderer},
        "sizes": {"unit": list(UNIT_SIZE), "group": list(GROUP_SIZE)},
        "colours": dict(DIFF_COLOURS),
        "instances": instances,
        "groups": groups,
        "units": units,
        "edges": edges,
        "statements": [_statement_record(st, root) for st in H.graph.get("statements", [])],
        "signals": _signals(H, index),
        "changes": {"summary": diff.summary() if diff else "",
                    "items": [{"category": c.category, "action": c.action, "text": c.text(),
                               "units": [n for n in c.nodes if n in index]} for c in diff.changes]},
        "trace": {k: v for k, v in (traces or {}).items() if k != "units"} or None,
    }
    return document, lay
