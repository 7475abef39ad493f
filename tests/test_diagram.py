"""Diagram export: DOT structure, GraphML round trip, both renderers, selection and errors."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import networkx as nx
import pytest
from nwn_testing import write_rich

from nwn_dsl import circuit_graph, expr
from nwn_dsl import diagram as D
from nwn_dsl import views as V

ROOT = Path(__file__).resolve().parents[1]
HEXAPOD = ROOT / "circuits" / "neurowalknet" / "hexapod.yaml"
HAS_DOT = shutil.which("dot") is not None
NO_DOT = "Graphviz 'dot' is not installed; only the matplotlib renderer is tested"

CIRCUIT = """\
nwn: 1
circuit: demo
dynamics: {steps_per_tick: 2, cm: 4.5, range: [0, 50], output_range: [0, 50], input_cap: 80}
params: {gain: 2}
units:
  - {name: velocity, kind: input, init: 30, group: command, colour: white}
  - {name: walk, kind: constant, init: 1, group: motivation, label: walk}
  - {name: idle, kind: constant, init: 0, group: motivation}
instances:
  module: leg
  names: [left, right]
  params: {k: [1, 2]}
relations:
  pair: {roles: [a, b], pairs: [[left, right]]}
couplings:
  - {name: rule1, relation: pair, from: a, to: b, source: out, target: recv, gain: gain, reset: true}
include: [leg.yaml]
"""

LEG = """\
nwn: 1
module: leg
params: {k: 1}
ports: [out, recv]
units:
  - {name: sw, iapp: velocity * k, group: alpha_swing_sensor, ref: 1, label: 'swing "fast"'}
  - {name: st, group: alpha_stance, ref: 2, doc: 'back\\slash'}
  - {name: st_inh, twin_of: st, sign: inhibitory, group: alpha_stance, ref: 3}
  - {name: y, kind: bandpass, bandpass: {rise: 0.001, fall: 0.1}, group: rule5_gate}
  - {name: out, group: alpha_mn, label: Pro MN}
  - {name: recv, group: srp_state, colour: '#123456'}
  - {name: code, kind: population, size: 3, driver: sw / 10, group: ring}
synapses:
  sw -> st: 0.123456
  sw -> y: walk
  y -| out: 0.5
  st -> out: 2 / (1 + y)
  st_inh -| recv: 3
"""


@pytest.fixture()
def circuit_file(tmp_path: Path) -> Path:
    (tmp_path / "leg.yaml").write_text(LEG)
    path = tmp_path / "demo.yaml"
    path.write_text(CIRCUIT)
    return path


@pytest.fixture()
def graph(circuit_file: Path) -> nx.MultiDiGraph:
    return circuit_graph(circuit_file)


@pytest.fixture()
def tiny_file(tmp_path: Path) -> Path:
    """The lead's two-cell example from /tmp/t1, copied so that the test owns it."""
    src = tmp_path / "tiny"
    src.mkdir()
    (src / "cell.yaml").write_text(
        "nwn: 1\nmodule: cell\nparams: {k: 1}\nports: [out, recv]\naliases: {active: x > 1}\nunits:\n"
        "  - {name: x, iapp: velocity * k}\n  - {name: y, kind: bandpass, bandpass: {rise: 0.001, fall: 0.1}}\n"
        "  - {name: out}\n  - {name: recv}\n  - {name: code, kind: population, size: 3, driver: x / 10}\n"
        "synapses:\n  x -> y: 1\n  y -| out: 0.5\n  x -> out: 2 / (1 + y)\n")
    (src / "c.yaml").write_text(
        "nwn: 1\ncircuit: tiny\ndynamics: {steps_per_tick: 2, cm: 4.5}\nparams: {gain: 2}\nunits:\n"
        "  - {name: velocity, kind: input, init: 30}\ninstances:\n  module: cell\n  names: [A, B]\n"
        "  params: {k: [1, 2]}\nrelations:\n  pair: {roles: [left, right], pairs: [[A, B]]}\ncouplings:\n"
        "  - {name: c1, relation: pair, from: left, to: right, source: out, target: recv, gain: gain, reset: true}\n"
        "include: [cell.yaml]\n")
    return src / "c.yaml"


# ---------------------------------------------------------------- a small DOT reader

QUOTED = r'"(?:[^"\\]|\\.)*"'
EDGE = re.compile(rf"^\s*({QUOTED})\s*->\s*({QUOTED})\s*\[(.*)\];$")
NODE = re.compile(rf"^\s*({QUOTED})\s*\[(.*)\];$")
ATTR = re.compile(rf"(\w+)=({QUOTED})")


def unquote(text: str) -> str:
    return re.sub(r"\\(.)", lambda m: "\n" if m.group(1) == "n" else m.group(1), text[1:-1])


def parse_dot(text: str) -> tuple[dict[str, dict], list[tuple[str, str, dict]]]:
    nodes, edges = {}, []
    for line in text.splitlines():
        if m := EDGE.match(line):
            edges.append((unquote(m[1]), unquote(m[2]), {k: unquote(v) for k, v in ATTR.findall(m[3])}))
        elif m := NODE.match(line):
            nodes[unquote(m[1])] = {k: unquote(v) for k, v in ATTR.findall(m[2])}
    return nodes, edges


def brace_depths(text: str) -> list[int]:
    """Running depth of braces outside quoted strings; must never go negative and end at 0."""
    depth, depths = 0, []
    for token in re.findall(rf"{QUOTED}|[{{}}]", text):
        if token in "{}":
            depth += 1 if token == "{" else -1
            depths.append(depth)
    return depths


# ---------------------------------------------------------------- DOT


def test_dot_is_structurally_complete(graph: nx.MultiDiGraph) -> None:
    text = D.to_dot(graph)
    depths = brace_depths(text)
    assert depths and min(depths) >= 0 and depths[-1] == 0
    assert text.startswith('digraph "demo" {')
    nodes, edges = parse_dot(text)
    assert set(nodes) == set(graph.nodes)
    assert sorted((u, v) for u, v, _ in edges) == sorted((u, v) for u, v in graph.edges())
    for u, v, attrs in edges:
        kinds = {d["kind"] for d in graph.get_edge_data(u, v).values()}
        signs = {d.get("sign") for d in graph.get_edge_data(u, v).values()}
        if kinds == {"injection"}:
            assert attrs["style"] == "dashed" and attrs["arrowhead"] == "vee"
        elif signs == {"inhibitory"}:
            assert attrs["arrowhead"] == "dot"
        else:
            assert attrs["arrowhead"] == "onormal"


def test_dot_labels_weights_and_escapes(graph: nx.MultiDiGraph) -> None:
    text = D.to_dot(graph)
    nodes, edges = parse_dot(text)
    labels = {(u, v): a["label"] for u, v, a in edges}
    assert labels[("left.sw", "left.st")] == "0.1235"
    assert labels[("left.st", "left.out")] == "2 / (1 + y)"
    assert labels[("left.out", "right.recv")] == "rule1 ×2"
    assert nodes["left.sw"]["label"] == 'swing "fast"\n(1)'
    assert r'label="swing \"fast\"\n(1)"' in text
    assert "back\\slash" in nodes["left.st"]["tooltip"]
    assert nodes["left.y"]["shape"] == "doublecircle"
    assert nodes["velocity"]["shape"] == "box"
    assert nodes["left.recv"]["fillcolor"] == "#123456"
    assert nodes["left.out"]["fillcolor"] == D.PALETTE["red"]
    assert nodes["left.y"]["fillcolor"] == D.PALETTE["ochre"]
    assert text.count("subgraph") == len({(d["instance"], d["group"]) for _, d in graph.nodes(data=True)}) + 2


def test_dot_of_one_instance_has_no_instance_clusters(graph: nx.MultiDiGraph) -> None:
    text = D.to_dot(D.select(graph, instance="left"))
    assert 'label="left";' not in text
    assert 'label="alpha_stance";' in text


@pytest.mark.skipif(not HAS_DOT, reason=NO_DOT)
def test_graphviz_accepts_the_dot_text(graph: nx.MultiDiGraph, tmp_path: Path) -> None:
    result = subprocess.run(["dot", "-Tsvg"], input=D.to_dot(graph).encode(), capture_output=True, timeout=60)
    assert result.returncode == 0, result.stderr.decode()
    assert D.render(graph, tmp_path / "g.png", "png", renderer="graphviz") == "graphviz"
    assert (tmp_path / "g.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.skipif(HAS_DOT, reason="Graphviz is installed, so the missing-dot error cannot be observed")
def test_graphviz_renderer_without_dot_is_a_clear_error(graph: nx.MultiDiGraph, tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match="'dot' program"):
        D.render(graph, tmp_path / "g.svg", "svg", renderer="graphviz")


# ---------------------------------------------------------------- GraphML


def normalised(value):
    return "" if value is None else value


def test_graphml_round_trip(graph: nx.MultiDiGraph, tmp_path: Path) -> None:
    path = D.to_graphml(graph, tmp_path / "g.graphml")
    back = nx.read_graphml(path, force_multigraph=True)
    assert back.number_of_nodes() == graph.number_of_nodes()
    assert back.number_of_edges() == graph.number_of_edges()
    for name, attrs in graph.nodes(data=True):
        read = back.nodes[name]
        for key, value in attrs.items():
            if value is None:
                assert read.get(key, "") in ("", None), (name, key)
            else:
                assert read[key] == value, (name, key)
    for u, v, key, attrs in graph.edges(keys=True, data=True):
        read = back.edges[u, v, key]
        for k, value in attrs.items():
            if k == "weight_expr":
                assert read[k] == expr.to_text(value)
            elif value is not None:
                assert read[k] == value, (u, v, key, k)
    assert "statements" not in back.graph
    assert json.loads(back.graph["instances"]) == graph.graph["instances"]
    assert back.graph["name"] == "demo"


def test_graphml_keeps_one_type_per_attribute(graph: nx.MultiDiGraph, tmp_path: Path) -> None:
    text = D.to_graphml(graph, tmp_path / "g.graphml").read_text()
    names = re.findall(r'<key [^>]*attr\.name="([^"]+)"[^>]*for="node"', text)
    names += [n + "@edge" for n in re.findall(r'<key [^>]*attr\.name="([^"]+)"[^>]*for="edge"', text)]
    assert len(names) == len(set(names))


# ---------------------------------------------------------------- renderers


@pytest.mark.parametrize("fmt,magic", [("svg", b"<svg"), ("png", b"\x89PNG")])
def test_matplotlib_fallback_writes_files(graph: nx.MultiDiGraph, tmp_path: Path, fmt: str, magic: bytes) -> None:
    path = tmp_path / f"g.{fmt}"
    assert D.render(graph, path, fmt, renderer="matplotlib") == "matplotlib"
    data = path.read_bytes()
    assert len(data) > 1000 and magic in data[:400]


def test_matplotlib_layout_boxes_every_node_once(graph: nx.MultiDiGraph) -> None:
    boxes, width, height = D.layout_boxes(graph)
    pos = D.node_positions(boxes)
    assert set(pos) == set(graph.nodes)
    assert len(set(pos.values())) == len(pos)
    assert all(0 < x < width and 0 < y < height for x, y in pos.values())
    assert {b.key for b in boxes} == {(d["instance"], d["group"]) for _, d in graph.nodes(data=True)}


def test_render_rejects_unknown_format_and_renderer(graph: nx.MultiDiGraph, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="did you mean 'svg'"):
        D.render(graph, tmp_path / "g", "svgg")
    with pytest.raises(ValueError, match="did you mean 'matplotlib'"):
        D.render(graph, tmp_path / "g.svg", "svg", renderer="matplotlb")


# ---------------------------------------------------------------- selection


def test_select_instance_keeps_touched_globals(graph: nx.MultiDiGraph) -> None:
    sub = D.select(graph, instance="left")
    assert {d["instance"] for _, d in sub.nodes(data=True)} == {"left", ""}
    assert {"walk", "velocity"} <= set(sub) and "idle" not in sub  # read by a weight and by an iapp
    assert not any(n.startswith("right.") for n in sub)
    assert sub.number_of_edges() == sum(1 for u, v in graph.edges() if u in sub and v in sub)
    assert "left" in sub.graph["selection"]


def test_select_keeps_declaration_order(graph: nx.MultiDiGraph) -> None:
    sub = D.select(graph, instance="right")
    assert list(sub) == [n for n in graph if n in sub]
    assert list(sub.edges(keys=True)) == [e for e in graph.edges(keys=True) if e[0] in sub and e[1] in sub]


def test_select_module_uses_first_instance(graph: nx.MultiDiGraph) -> None:
    sub = D.select(graph, module="leg")
    assert "left.alpha" not in sub and "left.sw" in sub and "right.sw" not in sub


def test_select_nothing_is_the_whole_graph(graph: nx.MultiDiGraph) -> None:
    assert D.select(graph) is graph


def test_unknown_instance_and_module_suggest_a_name(graph: nx.MultiDiGraph) -> None:
    with pytest.raises(ValueError, match=r"no instance 'lefft' \(did you mean 'left'\?\)"):
        D.select(graph, instance="lefft")
    with pytest.raises(ValueError, match=r"no module 'legs' \(did you mean 'leg'\?\)"):
        D.select(graph, module="legs")
    with pytest.raises(ValueError, match="not both"):
        D.select(graph, module="leg", instance="left")


# ---------------------------------------------------------------- export and colours


def test_export_from_file(circuit_file: Path, tmp_path: Path) -> None:
    dot = D.export(circuit_file, tmp_path / "g.dot", "dot", instance="right")
    assert dot.renderer == "text" and '"right.sw"' in dot.path.read_text()
    graphml = D.export(circuit_file, tmp_path / "g.graphml", "graphml", module="leg")
    assert graphml.renderer == "networkx"
    assert nx.read_graphml(graphml.path).has_node("left.sw")
    png = D.export(circuit_file, tmp_path / "g.png", "png", renderer="matplotlib")
    assert png == (tmp_path / "g.png", "matplotlib")
    with pytest.raises(ValueError, match="did you mean 'graphml'"):
        D.export(circuit_file, tmp_path / "g.x", "grapml")
    with pytest.raises(ValueError, match="did you mean 'right'"):
        D.export(circuit_file, tmp_path / "g.dot", "dot", instance="rigt")


def test_export_of_the_tiny_example(tiny_file: Path, tmp_path: Path) -> None:
    graph = circuit_graph(tiny_file)
    exported = D.export(graph, tmp_path / "tiny.svg", "svg", instance="A", renderer="auto")
    assert exported.renderer == ("graphviz" if HAS_DOT else "matplotlib")
    assert exported.path.stat().st_size > 500
    with pytest.raises(ValueError, match="overlays"):
        D.export(graph, tmp_path / "t.dot", "dot", overlays=["x.yaml"])


@pytest.mark.parametrize("group,colour", [
    ("alpha_swing_sensor", "green"), ("beta_stance", "blue"), ("alpha_pro_mn", "red"), ("output", "red"),
    ("rule5_gate", "ochre"), ("rule_5", "ochre"), ("rule_p", "lightyellow"), ("rule1", "brown"),
    ("srp_state", "pink"), ("motivation", "grey"), ("ring", "white"), ("", "white"),
    ("column", "white"),
])
def test_group_colours_follow_fig2(group: str, colour: str) -> None:
    assert D.group_colour(group) == D.PALETTE[colour]


def test_colour_attribute_wins_and_bad_names_fall_back() -> None:
    assert D.node_colour({"colour": "green", "group": "alpha_mn"}) == D.PALETTE["green"]
    assert D.node_colour({"colour": "light yellow"}) == D.PALETTE["lightyellow"]
    assert D.node_colour({"colour": "teal"}) == "#008080"
    assert D.node_colour({"colour": "nonsense", "group": "alpha_mn"}) == D.PALETTE["red"]


# ---------------------------------------------------------------- the real circuit


def test_one_leg_of_neurowalknet_renders(tmp_path: Path) -> None:
    graph = circuit_graph(HEXAPOD)
    leg = D.select(graph, instance="FL")
    assert D.render(leg, tmp_path / "fl.png", "png", renderer="matplotlib") == "matplotlib"
    nodes, edges = parse_dot(D.to_dot(leg))
    assert len(nodes) == leg.number_of_nodes() and len(edges) == leg.number_of_edges()


# ---------------------------------------------------------------- focused and collapsed views


def test_neighbourhood_goes_upstream_left_and_downstream_right(graph: nx.MultiDiGraph) -> None:
    sub = V.neighbourhood(graph, ["left.st"], hops=1)
    columns = {n: d["column"] for n, d in sub.nodes(data=True)}
    assert columns == {"left.sw": -1, "left.st": 0, "left.out": 1}
    two = V.neighbourhood(graph, ["left.st"], hops=2)
    assert {n: d["column"] for n, d in two.nodes(data=True)} == {**columns, "right.recv": 2}  # over the coupling
    assert "velocity" not in two  # read by sw's current, not a connection
    assert list(two) == [n for n in graph if n in two]
    assert V.neighbourhood(graph, ["left.st"], hops=0).number_of_nodes() == 1


def test_neighbourhood_bounds_hops_and_names_units(graph: nx.MultiDiGraph) -> None:
    with pytest.raises(ValueError, match=f"between 0 and {V.MAX_HOPS}"):
        V.neighbourhood(graph, ["left.st"], hops=10**12)
    with pytest.raises(ValueError, match="did you mean 'left.st'"):
        V.neighbourhood(graph, ["left.stt"], hops=1)


def test_a_twin_comes_with_its_original_without_the_copied_inputs(graph: nx.MultiDiGraph) -> None:
    units = V.resolve_units(graph, "left.st")
    assert units == ["left.st", "left.st_inh"]
    sub = V.neighbourhood(graph, units, hops=1)
    assert "left.recv" in sub  # the twin's output
    assert not any(d.get("twin_copy") for _, _, d in sub.edges(data=True))
    assert sub.nodes["left.st_inh"]["column"] == 0


def test_a_recorded_signal_stands_for_the_units_it_reads(tmp_path: Path) -> None:
    graph = circuit_graph(write_rich(tmp_path))
    assert V.resolve_units(graph, "B.swing") == ["B.x", "B.y"]  # swing: x > y
    assert V.resolve_units(graph, "B.mn") == ["B.x", "B.y"]  # mn: [x, y]
    with pytest.raises(ValueError, match="units named like it: A.extra.0, A.extra.1"):
        V.resolve_units(graph, "A.extra")


def test_collapse_sums_the_connections_between_groups(graph: nx.MultiDiGraph) -> None:
    H = V.collapse_groups(graph)
    assert set(H) == {V.group_key(d["instance"], d["group"]) for _, d in graph.nodes(data=True)}
    assert H.nodes["left.alpha_stance"]["units"] == 2 and H.nodes["left.alpha_stance"]["kind"] == "group"
    for (a, b, kind, sign), edges in _group_edges(graph).items():
        data = H.edges[a, b, f"{kind}:{sign or ''}"]
        assert data["count"] == len(edges)
        if kind == "injection":
            assert data["gain"] == pytest.approx(sum(d["gain"] for d in edges))
        else:
            assert data["weight"] == pytest.approx(sum(d["weight"] for d in edges if not d["modulated"]))
            assert data["modulated"] == sum(1 for d in edges if d["modulated"])
    assert H.number_of_edges() == len(_group_edges(graph))
    copied = [(u, v) for u, v, d in graph.edges(data=True) if d.get("twin_copy")]
    assert copied and H.edges["left.alpha_swing_sensor", "left.alpha_stance", "synapse:excitatory"]["count"] == 1
    assert H.edges["left.alpha_mn", "right.srp_state", "injection:"]["gain"] == 2.0
    assert D.edge_label(H.edges["left.alpha_swing_sensor", "left.rule5_gate", "synapse:excitatory"]) == \
        "Σ0 (1) +1 modulated"


def _group_edges(graph: nx.MultiDiGraph) -> dict[tuple, list[dict]]:
    """The expected sums, grouped independently of the code under test."""
    out: dict[tuple, list[dict]] = {}
    key = {n: f"{d['instance']}.{d['group']}" if d["instance"] else d["group"] for n, d in graph.nodes(data=True)}
    for u, v, d in graph.edges(data=True):
        if key[u] != key[v] and not d.get("twin_copy"):
            out.setdefault((key[u], key[v], d["kind"], d.get("sign") if d["kind"] == "synapse" else None),
                           []).append(d)
    return out


def test_collapse_carries_the_marks_of_a_diff(circuit_file: Path, tmp_path: Path) -> None:
    from nwn_dsl.diff import diff_graphs, highlight_graph

    overlay = tmp_path / "o.yaml"
    overlay.write_text("nwn: 1\noverlay: o\nmodules:\n  leg:\n    units:\n      add: [{name: new, group: alpha_mn}]\n"
                       "    synapses:\n      override: {sw -> st: 2}\n      remove: [st_inh -| recv]\n"
                       "      add: {new -> out: 1}\n")
    a, b = circuit_graph(circuit_file), circuit_graph(circuit_file, [overlay])
    H = V.collapse_groups(highlight_graph(a, b, diff_graphs(a, b), "left"))
    assert H.edges["left.alpha_swing_sensor", "left.alpha_stance", "synapse:excitatory"]["diff"] == "changed"
    assert H.edges["left.alpha_stance", "left.srp_state", "synapse:inhibitory"]["diff"] == "removed"
    assert H.nodes["left.alpha_mn"]["diff"] == "changed" and H.nodes["left.alpha_mn"]["internal"] == 1
    assert "diff" not in H.nodes["left.rule5_gate"]


@pytest.mark.parametrize("fmt", D.FORMATS)
def test_focus_and_collapse_in_every_format(circuit_file: Path, tmp_path: Path, fmt: str) -> None:
    focus = D.export(circuit_file, tmp_path / f"f.{fmt}", fmt, focus="left.st", renderer="matplotlib")
    groups = D.export(circuit_file, tmp_path / f"g.{fmt}", fmt, collapse="groups", renderer="matplotlib")
    both = D.export(circuit_file, tmp_path / f"b.{fmt}", fmt, focus="left.st", collapse="groups",
                    renderer="matplotlib")
    for exported in (focus, groups, both):
        assert exported.path.stat().st_size > 200
    if fmt == "dot":
        assert set(parse_dot(focus.path.read_text())[0]) == {"left.sw", "left.st", "left.st_inh", "left.out",
                                                             "left.recv"}
        assert set(parse_dot(both.path.read_text())[0]) == {"left.alpha_swing_sensor", "left.alpha_stance",
                                                            "left.alpha_mn", "left.srp_state"}
        nodes, edges = parse_dot(groups.path.read_text())
        assert any(a["label"].startswith("Σ") for _, _, a in edges)
        assert nodes["left.alpha_stance"]["shape"] == "box3d"
    if fmt == "graphml":
        back = nx.read_graphml(groups.path, force_multigraph=True)
        assert back.nodes["left.alpha_stance"]["units"] == 2


def test_export_refuses_a_focus_with_an_instance_and_bad_collapse(circuit_file: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="without a module or instance"):
        D.export(circuit_file, tmp_path / "g.dot", "dot", focus="left.st", instance="left")
    with pytest.raises(ValueError, match="did you mean 'groups'"):
        D.export(circuit_file, tmp_path / "g.dot", "dot", collapse="group")


@pytest.mark.parametrize("renderer", ["matplotlib", "graphviz"])
def test_the_swing_neighbourhood_of_neurowalknet_fits_one_screen(tmp_path: Path, renderer: str) -> None:
    if renderer == "graphviz" and not HAS_DOT:
        pytest.skip(NO_DOT)
    out = tmp_path / "f.svg"
    D.export(HEXAPOD, out, "svg", focus="FL.swing", renderer=renderer)
    head = out.read_text()[:2000]
    width, height = (float(re.search(rf'{k}="([\d.]+)pt"', head).group(1)) * 4 / 3 for k in ("width", "height"))
    assert 300 < width <= 1920 and 300 < height <= 1080, (width, height)
