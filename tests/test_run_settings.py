"""Experiments say how they run: ``run:`` blocks, their precedence, and the packaged library."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from nwn_testing import assert_problem, errors_of, make_circuit, write

from analysis import load_run
from nwn.run.orchestrate import resolve_run
from nwn.run.settings import RunSpec
from nwn_dsl import compile_circuit
from nwn_dsl.library import library_circuits, library_path
from simulate.bodies.description import load_body_description
from simulate.bodies.registry import body_names, resolve_body

REPO = Path(__file__).resolve().parents[1]
HEXAPOD = library_path("neurowalknet/hexapod.yaml")
EXPERIMENTS = HEXAPOD.parent / "experiments"


def nwn(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


MODULE = """
units:
  - {name: a, kind: leaky, init: 1}
"""


def test_run_blocks_merge_in_order_with_their_sources(tmp_path) -> None:
    path = make_circuit(tmp_path, MODULE, circuit="run: {body: frozen, duration: 10, analysis: {t_start: 2}}\n")
    write(tmp_path, "o1.yaml", "nwn: 1\noverlay: o1\nrun: {duration: 20, posture: start}\n")
    write(tmp_path, "o2.yaml", "nwn: 1\noverlay: o2\nrun:\n  duration: 30\n")
    settings = compile_circuit(path, [tmp_path / "o1.yaml", tmp_path / "o2.yaml"]).run_settings
    assert {k: v["value"] for k, v in settings.items()} == {"body": "frozen", "duration": 30, "analysis.t_start": 2,
                                                           "posture": "start"}
    assert settings["duration"]["source"].endswith("o2.yaml:4:13")
    assert settings["posture"]["source"].endswith("o1.yaml:3:30")
    assert settings["body"]["source"].endswith("c.yaml:8:13")


@pytest.mark.parametrize("block, pattern", [
    ("run: {bodie: frozen}", r"run: unknown key 'bodie' \(did you mean 'body'\?\)"),
    ("run: {duration: -1}", r"field 'duration': out of range; allowed: finite numbers in \(0, 86400\]"),
    ("run: {duration: .nan}", r"field 'duration'"),
    ("run: {velocity: [1, 2]}", r"field 'velocity'"),
    ("run: {analysis: {t_begin: 1}}", r"unknown key 't_begin'"),
    ("run: frozen", r"'run' is a mapping of run settings"),
])
def test_bad_run_blocks_are_located_errors(tmp_path, block, pattern) -> None:
    path = make_circuit(tmp_path, MODULE)
    write(tmp_path, "o.yaml", f"nwn: 1\noverlay: o\n{block}\n")
    assert_problem(errors_of(path, [tmp_path / "o.yaml"]), pattern, file="o.yaml", line=3)


def test_run_settings_do_not_change_the_content_hash(tmp_path) -> None:
    plain = make_circuit(tmp_path / "a", MODULE)
    with_run = make_circuit(tmp_path / "b", MODULE, circuit="run: {body: frozen, duration: 5}\n")
    assert compile_circuit(plain).content_hash() == compile_circuit(with_run).content_hash()


def test_precedence_defaults_circuit_experiment_command_line() -> None:
    base = RunSpec(HEXAPOD)
    _, settings = resolve_run(base)
    assert (settings.body, settings.posture, settings.duration) == ("hector", "start", 30.0)
    assert "hexapod.yaml:" in settings.all["body"].source and settings.all["duration"].source != "default"
    knebel = RunSpec(HEXAPOD, [EXPERIMENTS / "knebel_all.yaml"])
    _, settings = resolve_run(knebel)
    assert (settings.body, settings.posture, settings.duration) == ("frozen", "default", 60.0)
    assert "knebel_all.yaml" in settings.all["body"].source
    flags = RunSpec(HEXAPOD, [EXPERIMENTS / "knebel_all.yaml"], body="hector", duration=5.0)
    _, settings = resolve_run(flags)
    assert (settings.body, settings.duration) == ("hector", 5.0)
    assert settings.all["body"].source == settings.all["duration"].source == "command line"
    assert settings.all["velocity"].source == "initial value of input 'velocity'"


def test_every_shipped_experiment_resolves_to_a_known_body_and_posture() -> None:
    for path in sorted(EXPERIMENTS.glob("*.yaml")):
        compiled, settings = resolve_run(RunSpec(HEXAPOD, [path]))
        spec = resolve_body(settings.body)
        assert settings.posture in load_body_description(spec.description_path).postures, path.name
    assert {"hector", "frozen", "frozen:hector"} <= set(body_names())


def test_unknown_body_names_the_choices(tmp_path) -> None:
    proc = nwn("run", "--body", "hectr", "--duration", "1", "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and "unknown body 'hectr' (did you mean 'hector'?)" in proc.stderr
    assert "body from command line" in proc.stderr


def test_borgmann_runs_on_hector_fl_steps_while_the_circuit_holds_the_others(tmp_path) -> None:
    """Fig 9: the front-left leg walks on its treadmill; pilocarpine legs are held by the circuit."""
    out = tmp_path / "borgmann"
    proc = nwn("run", "--experiment", "borgmann", "--duration", "20", "--out", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    run = load_run(out)
    assert run.manifest.body.kind == "hector"
    assert "borgmann.yaml" in run.manifest.settings["body"].source
    swing = run.get("swing")
    fl = run.legs.index("FL")
    assert np.count_nonzero(np.diff(swing[:, fl].astype(int)) == 1) >= 2, "FL must step"
    others = [i for i, leg in enumerate(run.legs) if leg != "FL"]
    alpha = run.get("joint_pos")[:, others, 0]
    assert np.ptp(alpha[len(alpha) // 2:], axis=0).max() < np.ptp(run.get("joint_pos")[len(alpha) // 2:, fl, 0])


def test_nwn_circuits_lists_and_copies_a_library_that_validates(tmp_path) -> None:
    listing = nwn("circuits", "--json")
    assert listing.returncode == 0, listing.stderr
    circuits = json.loads(listing.stdout)
    assert [Path(c["path"]).name for c in circuits] == ["hexapod.yaml"]
    assert "knebel_all" in circuits[0]["experiments"] and "knebel_symmetry_break" in circuits[0]["hypotheses"]
    assert [c.name for c in library_circuits()] == ["hexapod"]
    copy = tmp_path / "mine"
    assert nwn("circuits", "--copy", str(copy)).returncode == 0
    assert (copy / "neurowalknet" / "hexapod.yaml").is_file() and (copy / "bodies" / "hector.yaml").is_file()
    assert nwn("validate", str(copy / "neurowalknet" / "hexapod.yaml")).returncode == 0
    again = nwn("circuits", "--copy", str(copy))
    assert again.returncode == 2 and "already exists" in again.stderr


def test_a_copied_circuit_runs_on_its_own_copied_body(tmp_path) -> None:
    copy = tmp_path / "mine"
    assert nwn("circuits", "--copy", str(copy)).returncode == 0
    out = tmp_path / "k"
    proc = nwn("run", str(copy / "neurowalknet" / "hexapod.yaml"), "--experiment", "knebel_all", "--duration", "1",
               "--out", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["body"]["description"] == str(copy / "bodies" / "hector.yaml")


def test_velocity_must_be_finite_and_out_of_range_warns(tmp_path) -> None:
    for bad in ("nan", "inf", "0:0,2:nan"):
        proc = nwn("run", "--velocity", bad, "--out", str(tmp_path / "x"))
        assert proc.returncode == 2 and "finite" in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
        assert not (tmp_path / "x").exists()
    proc = nwn("run", "--experiment", "knebel_all", "--velocity", "70", "--duration", "0.5", "--quiet",
               "--out", str(tmp_path / "v70"))
    assert proc.returncode == 0, proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if line.startswith("nwn: warning:")]
    assert warnings == ["nwn: warning: velocity 70 mV is outside the circuit's range [0, 50]: the units that "
                        "follow it clip it to 50"]


def test_a_run_block_with_an_unknown_key_is_refused_by_nwn_run(tmp_path) -> None:
    overlay = write(tmp_path, "o.yaml", "nwn: 1\noverlay: o\nrun: {speed: 3}\n")
    proc = nwn("run", "-o", str(overlay), "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and "o.yaml:3:7: run: unknown key 'speed'" in proc.stderr, proc.stderr




def test_a_sweep_warns_once_about_a_velocity_out_of_range(tmp_path) -> None:
    for extra in ([], ["--no-batch", "--workers", "2"]):
        proc = nwn("sweep", "--body", "frozen", "--velocity", "60,20", "--duration", "0.2", "--quiet", *extra,
                   "--out", str(tmp_path / f"s{len(extra)}"))
        assert proc.returncode == 0, proc.stderr
        warnings = [line for line in proc.stderr.splitlines() if line.startswith("nwn: warning:")]
        assert warnings == ["nwn: warning: velocity 60 mV is outside the circuit's range [0, 50]: the units that "
                            "follow it clip it to 50"], proc.stderr
