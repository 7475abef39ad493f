"""The real ``nwn validate`` and ``nwn info`` command lines on good and bad files."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from nwn_testing import make_circuit, write, write_rich

from nwn_dsl import compile_circuit

REPO = Path(__file__).resolve().parents[1]
HEXAPOD = REPO / "circuits" / "neurowalknet" / "hexapod.yaml"
LOCATED = re.compile(r"^\S+\.yaml:\d+:\d+: \S")


def nwn(*args, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_validate_prints_a_one_line_summary_and_exits_0(tmp_path):
    path = write_rich(tmp_path)
    r = nwn("validate", "c.yaml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    lines = r.stdout.splitlines()
    assert len(lines) == 1
    n = compile_circuit(path).n_units
    assert re.fullmatch(rf"c\.yaml: ok — {n} units \(3 instances\), \d+ synapses, \d+ conditions, \d+ injections, "
                        r"\d+ outputs; hash [0-9a-f]{12}", lines[0]), lines[0]


def test_validate_with_overlays_and_set(tmp_path):
    write_rich(tmp_path)
    plain = nwn("validate", "c.yaml", cwd=tmp_path)
    patched = nwn("validate", "c.yaml", "-o", "o.yaml", "--set", "gain=5", cwd=tmp_path)
    assert patched.returncode == 0, patched.stderr
    assert plain.stdout.split("hash ")[1] != patched.stdout.split("hash ")[1]


def test_validate_reports_every_problem_located_on_stderr_and_exits_2(tmp_path):
    make_circuit(tmp_path, """
        units:
          - {name: x, kidn: leaky}
          - {name: y, iapp: 1 + * 2}
          - {name: z}
        synapses:
          z -> q: 1
        """)
    r = nwn("validate", "c.yaml", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stdout == ""
    lines = r.stderr.splitlines()
    assert "Traceback" not in r.stderr
    assert all(LOCATED.match(line) for line in lines), r.stderr
    assert "m.yaml:4:15: unit 'x': unknown key 'kidn' (did you mean 'kind'?)" in lines
    assert "m.yaml:5:25: unit 'y' iapp: unexpected '*' in '1 + * 2'" in lines
    assert "m.yaml:8:11: synapse 'z -> q': no unit 'q'" in lines


def test_validate_rejects_python_tags_without_executing_them(tmp_path):
    make_circuit(tmp_path, "units:\n  - !!python/object/apply:os.system ['touch PWNED']\n")
    r = nwn("validate", "c.yaml", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.startswith("m.yaml:4:5: YAML tag '!!python/object/apply:os.system' is not allowed")
    assert not (tmp_path / "PWNED").exists()


@pytest.mark.parametrize("args, message", [
    (["validate", "missing.yaml"], r"^missing\.yaml: file not found"),
    (["validate", "c.yaml", "-o", "nothere.yaml"], r"^nothere\.yaml: file not found"),
    (["validate", "c.yaml", "--set", "gain"], r"--set expects NAME=VALUE, got 'gain'"),
    (["info", "c.yaml", "--set", "gian=2"], r"--set gian: no global param 'gian' \(did you mean 'gain'\?\)"),
    (["info", "--json", "bad.yaml"], r"^bad\.yaml:4:1: unknown key 'synapses' in a circuit document"),
    (["diagram", "c.yaml", "--hops", "2", "--format", "dot", "--out", "x.dot"], r"--hops needs --focus UNIT"),
    (["diagram", "c.yaml", "--focus", "A.xx", "--format", "dot", "--out", "x.dot"], r"no unit 'A\.xx'"),
    (["diagram", "c.yaml", "--focus", "A.x", "--hops", "-1", "--format", "dot", "--out", "x.dot"],
     r"hops must be between 0 and 1000, got -1"),
    (["diagram", "c.yaml", "--focus", "A.x", "--instance", "A", "--format", "dot", "--out", "x.dot"],
     r"not allowed with argument"),
    (["diagram", "c.yaml", "--set", "gian=1", "--format", "dot", "--out", "x.dot"], r"no global param 'gian'"),
])
def test_bad_command_lines_exit_2_with_a_message(tmp_path, args, message):
    write_rich(tmp_path)
    write(tmp_path, "bad.yaml", "nwn: 1\ncircuit: bad\nunits: [{name: a}]\nsynapses: {}\n")
    r = nwn(*args, cwd=tmp_path)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    assert re.search(message, r.stderr, re.M), r.stderr


def test_info_and_info_json_describe_the_circuit(tmp_path):
    path = write_rich(tmp_path)
    c = compile_circuit(path, [tmp_path / "o.yaml"])
    text = nwn("info", "c.yaml", "-o", "o.yaml", cwd=tmp_path)
    assert text.returncode == 0, text.stderr
    assert text.stdout.startswith(f"circuit tiny  (hash {c.content_hash()})")
    assert f"  units: {c.n_units}  by kind:" in text.stdout
    assert "  instances: A, B, C" in text.stdout
    assert "  modules: cell x3" in text.stdout
    raw = nwn("info", "--json", "c.yaml", "-o", "o.yaml", cwd=tmp_path)
    assert raw.returncode == 0, raw.stderr
    info = json.loads(raw.stdout)
    assert info["name"] == "tiny"
    assert info["units"] == c.n_units
    assert info["hash"] == c.content_hash()
    assert info["instances"] == ["A", "B", "C"]
    assert info["modules"] == {"cell": 3}
    assert info["injections"] == len(c.inj_names)
    assert [Path(f).name for f in info["overlays"]] == ["o.yaml"]
    assert {Path(f).name for f in info["files"]} == {"c.yaml", "cell.yaml", "cell_more.yaml", "o.yaml"}


def test_validate_and_info_of_the_hexapod():
    r = nwn("info", "--json", HEXAPOD)
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["instances"] == ["FL", "FR", "ML", "MR", "HL", "HR"]
    assert info["units"] == compile_circuit(HEXAPOD).n_units


def test_diagram_focus_and_collapse_on_the_command_line(tmp_path):
    write_rich(tmp_path)
    r = nwn("diagram", "c.yaml", "--focus", "B.swing", "--hops", "2", "--set", "gain=5", "--format", "dot",
            "--out", "f.dot", cwd=tmp_path)
    assert r.returncode == 0 and "wrote f.dot (dot, text)" in r.stdout, r.stderr
    text = (tmp_path / "f.dot").read_text()
    assert '"B.x"' in text and '"B.y"' in text and "B.swing and 2 connections" in text
    assert '"A.x"' not in text
    assert '"B.out" -> "C.recv" [label="c1 ×5"' in text  # --set reaches the diagram
    r = nwn("diagram", "c.yaml", "--collapse", "groups", "--format", "dot", "--out", "g.dot", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert 'label="ungrouped\\n' in (tmp_path / "g.dot").read_text()
