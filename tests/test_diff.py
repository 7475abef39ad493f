"""``nwn diff`` and :mod:`nwn_dsl.diff`: known differences of small circuits, and the real experiments."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from nwn_testing import make_circuit, write, write_rich

from nwn_dsl import circuit_graph
from nwn_dsl.diff import CATEGORIES, diff_files, diff_graphs, focus, highlight_graph

REPO = Path(__file__).resolve().parents[1]
CIRCUITS = REPO / "circuits" / "neurowalknet"
HEXAPOD = CIRCUITS / "hexapod.yaml"
BACKWARD = CIRCUITS / "experiments" / "backward.yaml"

CELL = """
units:
  - {name: a, iapp: 5}
  - {name: b}
  - {name: c}
synapses:
  a -> b: 1.5
  b -| c: 2
"""


def nwn(*args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def names(diff, category: str, action: str) -> set[str]:
    return {c.name for c in diff.of(category, action)}


# ----------------------------------------------------------------------------- the comparison


def test_a_circuit_against_itself_has_no_changes(tmp_path):
    path = write_rich(tmp_path)
    diff = diff_graphs(circuit_graph(path), circuit_graph(path))
    assert not diff and diff.summary() == "no changes"
    doc = diff.to_dict()
    assert doc["total"] == 0 and set(doc["changes"]) == set(CATEGORIES)
    assert all(items == [] for per in doc["changes"].values() for items in per.values())


def test_the_rich_overlay_changes_exactly_what_it_patches(tmp_path):
    path = write_rich(tmp_path)
    _, _, diff = diff_files(path, [tmp_path / "o.yaml"])
    change = {c.name: c for c in diff.of("params", "changed")}
    assert change["gain"].fields["value"] == (2.0, 3.0)
    assert change["half"].fields["value"] == (1.0, 1.5)  # half = gain / 2 follows
    assert names(diff, "params", "added") == {"extra"}
    assert [c.name for c in diff.of("dynamics")] == ["steps_per_tick"]
    assert names(diff, "units", "added") == {"speed", "A.new", "B.new", "C.new"}
    assert names(diff, "units", "removed") == {"A.bias", "B.bias", "C.bias"}
    out = {c.name: c for c in diff.of("units", "changed")}
    assert out["A.out"].fields["init"] == (1.0, 2.0)
    reweighted = {(c.edge[0], c.edge[1]): c.fields["weight"] for c in diff.of("synapses", "reweighted")}
    assert reweighted[("A.x", "A.y")] == (1.0, 2.0)
    assert {c.edge[:2] for c in diff.of("synapses", "removed")} == {(f"{i}.out", f"{i}.recv") for i in "ABC"}
    assert {c.edge[:2] for c in diff.of("synapses", "added")} == {(f"{i}.new", f"{i}.out") for i in "ABC"}
    assert {"A.late", "B.late", "C.late"} <= names(diff, "conditions", "removed")
    # B.c was switched off in the base (on = 0 folds its condition away); the overlay's new
    # condition no longer reads on, so B.c appears in the compiled circuit
    assert {"A.d", "B.d", "C.d", "B.c"} == names(diff, "conditions", "added")
    assert "A.c" in names(diff, "conditions", "changed")
    couplings = {c.edge[2]: c for c in diff.of("couplings")}
    assert couplings["inj:c1:A>B"].fields["gain"] == (2.0, 0.0)
    assert couplings["inj:c3:C>A"].action == "removed"
    assert names(diff, "relations", "added") == {"other"}


def test_two_circuits_differing_in_one_weight(tmp_path):
    base = make_circuit(tmp_path / "a", CELL)
    other = make_circuit(tmp_path / "b", CELL.replace("a -> b: 1.5", "a -> b: 2.5"))
    _, _, diff = diff_files(base, against=other)
    assert len(diff) == 1
    (change,) = diff.changes
    assert (change.category, change.action, change.edge[:2]) == ("synapses", "reweighted", ("A.a", "A.b"))
    assert change.fields["weight"] == (1.5, 2.5)


def test_a_changed_current_and_a_new_unit_are_located_in_their_instance(tmp_path):
    base = make_circuit(tmp_path / "a", CELL, names=("L", "R"))
    patch = write(tmp_path / "a", "p.yaml", """
        nwn: 1
        overlay: p
        modules:
          m:
            units:
              override: {a: {iapp: 7}}
              add: [{name: d}]
            synapses:
              add: {d -> c: 1}
        """)
    a, b, diff = diff_files(base, [patch])
    assert {c.name: c.fields for c in diff.of("units", "changed")} == {
        "L.a": {"iapp": ("5.0", "7.0")}, "R.a": {"iapp": ("5.0", "7.0")}}
    assert names(diff, "units", "added") == {"L.d", "R.d"}
    assert diff.instances() == ["L", "R"]
    H = highlight_graph(a, b, diff, "L")
    assert H.nodes["L.d"]["diff"] == "added" and H.nodes["L.a"]["diff"] == "changed"
    assert H.edges["L.d", "L.c", "syn:d -> c"]["diff"] == "added"
    assert "R.a" not in H
    near = focus(H, hops=0)
    assert set(near) == {"L.a", "L.d", "L.c"}  # the changed unit, the new one and the new synapse's target
    assert set(focus(H, hops=1)) == set(near) | {"L.b"}


def test_backward_changes_exactly_the_parameters_it_sets():
    a, b, diff = diff_files(HEXAPOD, [BACKWARD])
    declared = yaml.safe_load(BACKWARD.read_text())["params"]
    base = a.graph["params"]
    expected = {k for k, v in declared.items() if float(v) != base[k]}
    assert names(diff, "params", "changed") == expected
    assert not diff.of("params", "added") and not diff.of("params", "removed")
    assert not diff.of("units", "added") and not diff.of("units", "removed")
    assert not diff.of("synapses", "added") and not diff.of("synapses", "removed")
    inits = {c.name for c in diff.of("units", "changed") if "init" in c.fields}
    assert inits == {f"{leg}.fb.{u}" for leg in a.graph["instances"]
                     for u in ("forward", "forward_copy", "backward", "backward_copy")}


OVERLAYS = sorted((CIRCUITS / "experiments").glob("*.yaml")) + sorted((CIRCUITS / "hypotheses").glob("*.yaml"))


@pytest.fixture(scope="module")
def base_graph():
    return circuit_graph(HEXAPOD)


@pytest.mark.parametrize("overlay", OVERLAYS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_every_shipped_overlay_changes_the_parameters_it_sets(base_graph, overlay):
    """Global params: exactly the declared ones whose value differs; instance params: every
    declared column entry that differs, in its instance."""
    doc = yaml.safe_load(overlay.read_text())
    diff = diff_graphs(base_graph, circuit_graph(HEXAPOD, [overlay]))
    base = base_graph.graph["params"]
    declared = {k for k, v in (doc.get("params") or {}).items() if float(v) != base[k]}
    assert {c.name for c in diff.of("params", "changed") if not c.instance} == declared
    assert {c.name for c in diff.of("params", "added") if not c.instance} == set(doc.get("add_params") or {})
    columns = (doc.get("instances") or {}).get("params") or {}
    table = base_graph.graph["instance_params"]
    expected = {f"{inst}.{name}" for name, values in columns.items() if isinstance(values, list)
                for inst, value in zip(table, values) if isinstance(value, (int, float))
                and float(value) != table[inst].get(name)}
    changed = {c.name for c in diff.of("params") if c.instance}
    assert expected <= changed
    if overlay.stem == "forward":
        assert not diff, "forward is the base circuit's own mode"


# ----------------------------------------------------------------------------- the command


def test_cli_text_json_and_overlays_after_against(tmp_path):
    path = write_rich(tmp_path)
    text = nwn("diff", path, "-o", tmp_path / "o.yaml")
    assert text.returncode == 0, text.stderr
    assert "+ A.new" in text.stdout and "- A.bias" in text.stdout
    r = nwn("diff", path, "-o", tmp_path / "o.yaml", "--format", "json")
    doc = json.loads(r.stdout)
    assert doc["b"]["overlays"] == [str(tmp_path / "o.yaml")] and doc["a"]["hash"] != doc["b"]["hash"]
    assert doc["total"] == sum(len(v) for per in doc["changes"].values() for v in per.values()) > 0
    # -o after --against belongs to the second circuit: the same overlay on both sides cancels
    same = nwn("diff", path, "-o", tmp_path / "o.yaml", "--against", path, "-o", tmp_path / "o.yaml",
               "--format", "json")
    assert json.loads(same.stdout)["total"] == 0
    # and the reverse direction swaps added and removed
    back = json.loads(nwn("diff", path, "-o", tmp_path / "o.yaml", "--against", path, "--format", "json").stdout)
    assert len(back["changes"]["units"]["removed"]) == len(doc["changes"]["units"]["added"])


@pytest.mark.parametrize("fmt", ["svg", "png"])
def test_cli_draws_the_affected_instance(tmp_path, fmt):
    path = write_rich(tmp_path)
    out = tmp_path / f"d.{fmt}"
    r = nwn("diff", path, "-o", tmp_path / "o.yaml", "--format", fmt, "--out", out, "--renderer", "matplotlib")
    assert r.returncode == 0, r.stderr
    assert "instance A" in r.stdout
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG") if fmt == "png" else b"<svg" in data
    if fmt == "svg":
        assert b"#8e24aa" in data and b"#ef6c00" in data  # added and changed marks are drawn


def test_cli_bad_inputs_are_one_line_errors(tmp_path):
    path = write_rich(tmp_path)
    missing = nwn("diff", path, "-o", tmp_path / "nope.yaml")
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1 and "nope.yaml" in missing.stderr
    unknown = nwn("diff", path, "-o", tmp_path / "o.yaml", "--format", "svg", "--instance", "Q",
                  "--out", tmp_path / "x.svg")
    assert unknown.returncode == 2 and "no instance 'Q'" in unknown.stderr
