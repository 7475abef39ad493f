"""``nwn sweep``: parameter parsing, the results table, instance-parameter overlays and errors."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from nwn_testing import hexapod_topology

from nwn.cli import main
from nwn.sweep.axes import grid, parse_param
from nwn.sweep.table import markdown, pattern_flags, summary_row
from nwn_dsl.errors import CircuitError

REPO = Path(__file__).resolve().parents[1]


def test_parse_param() -> None:
    p = parse_param("R5ch=0, 0.1,1")
    assert (p.name, p.legs, p.values) == ("R5ch", (), (0.0, 0.1, 1.0))
    q = parse_param("deaff_only[FL, FR]=0,1")
    assert (q.name, q.legs, q.values, q.label) == ("deaff_only", ("FL", "FR"), (0.0, 1.0), "deaff_only[FL,FR]")


@pytest.mark.parametrize("text", ["R5ch", "R5ch=", "R5ch=0,,1", "R5ch=a,1", "R5ch=1,1", "x[]=1", "=1"])
def test_parse_param_rejects(text: str) -> None:
    with pytest.raises(CircuitError):
        parse_param(text)


def test_grid_and_zip() -> None:
    a, b = parse_param("a=1,2"), parse_param("b=3,4")
    assert grid([a, b], zipped=False) == [(1, 3), (1, 4), (2, 3), (2, 4)]
    assert grid([a, b], zipped=True) == [(1, 3), (2, 4)]
    with pytest.raises(CircuitError):
        grid([a, parse_param("c=1")], zipped=True)


def _summary(phases: dict[str, float], contra: dict[str, float], conc: float = 1.0) -> dict:
    legs = {leg: {"phase": ph, "phase_concentration": conc, "depressor": {"period_mean": 6.0}}
            for leg, ph in phases.items()}
    ipsi = {f"{post}/{ant}": (phases[post] - phases[ant]) % 1.0
            for ant, post in hexapod_topology().ipsilateral_pairs()}
    return {"legs": legs, "contralateral_phase": contra, "ipsilateral_phase": ipsi, "legs_without_bursts": [],
            "all_in_phase": False}


def test_pattern_flags() -> None:
    anti = _summary({"FL": 0, "FR": 0.5, "ML": 0, "MR": 0.5, "HL": 0, "HR": 0.5},
                    {"FR/FL": 0.5, "MR/ML": 0.5, "HR/HL": 0.5})
    assert pattern_flags(anti) == {"all_in_phase": False, "ipsi_in_contra_anti": True}
    drifting = _summary({"FL": 0, "FR": 0.5, "ML": 0, "MR": 0.5, "HL": 0, "HR": 0.5},
                        {"FR/FL": 0.5, "MR/ML": 0.5, "HR/HL": 0.5}, conc=0.5)
    assert pattern_flags(drifting)["ipsi_in_contra_anti"] is False
    offset = _summary({"FL": 0, "FR": 0.36, "ML": 0, "MR": 0.36, "HL": 0, "HR": 0.36},
                      {"FR/FL": 0.36, "MR/ML": 0.36, "HR/HL": 0.36})
    assert pattern_flags(offset)["ipsi_in_contra_anti"] is False
    assert "| yes |" in markdown([{"a": 1.0, "flag": True}])


def test_sweep_cli_two_values(tmp_path: Path) -> None:
    """The real command: two values, two run directories, one row each in results.csv / .md."""
    out = tmp_path / "sw"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-m", "nwn", "sweep", "--experiment", "knebel_meta",
                           "--param", "R5chD=0.1,0.3", "--duration", "16", "--out", str(out), "--quiet",
                           "--metric", "deafferented.legs.HL.levator.duty"],
                          cwd=REPO, capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [r["R5chD"] for r in rows] == ["0.1", "0.3"]
    assert all(float(r["T_FL"]) > 0 for r in rows)
    assert {"phase_HR", "contra_HR_HL", "all_in_phase", "ipsi_in_contra_anti", "deafferented.legs.HL.levator.duty"} \
        <= set(rows[0])
    assert "| R5chD |" in (out / "results.md").read_text()
    manifest = json.loads((out / rows[1]["run"] / "manifest.json").read_text())
    assert manifest["param_overrides"]["R5chD"] == 0.3


def test_sweep_instance_param_for_chosen_legs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``pilo[FL,FR]=0,1`` writes an overlay per value that changes only those legs' column."""
    out = tmp_path / "sw"
    code = main(["sweep", "--experiment", "knebel_meta", "--param", "pilo[FL,FR]=0,1", "--duration", "3",
                 "--out", str(out), "--quiet"])
    assert code == 0
    overlays = sorted((out / "overlays").glob("*.yaml"))
    assert len(overlays) == 2
    first = yaml.safe_load(overlays[0].read_text())
    assert first["instances"]["params"]["pilo"] == [0.0, 0.0, 1.0, 1.0, 1.0, 1.0]
    run = json.loads((out / "00_pilo.FL-FR=0" / "manifest.json").read_text())
    assert run["instance_params"]["FL"]["pilo"] == 0
    assert "sweep: 2 runs" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--param", "R5xx=0,1"], "unknown global parameter 'R5xx'"),
    (["--param", "R5ch=0,a"], "'a' is not a number"),
    (["--param", "pilo=0,1"], "an instance parameter"),
    (["--param", "pilo[XL]=0,1"], "unknown leg"),
    (["--param", "R5ch=0,1", "--param", "R5chD=0", "--zip"], "same number of values"),
    (["--param", "R5ch=0", "--experiment", "nope"], "unknown experiment 'nope'"),
])
def test_sweep_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                                   message: str) -> None:
    argv = ["sweep", "--duration", "1", "--out", str(tmp_path / "x"), *args]
    if "--experiment" not in args:
        argv += ["--experiment", "knebel_meta"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "x").exists()


def test_sweep_refuses_existing_results(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sw"
    out.mkdir()
    (out / "results.csv").write_text("x\n")
    assert main(["sweep", "--experiment", "knebel_meta", "--param", "R5ch=0", "--duration", "1", "--out", str(out),
                 "--quiet"]) == 2
    assert "--force" in capsys.readouterr().err


def test_walking_rows_show_gait_speed_and_fall() -> None:
    summary = {"kind": "walking", "gait": {"gait_class": "tetrapod", "legs": {
        "FL": {"period_mean": 1.0, "duty_factor": 0.6}, "FR": {"period_mean": 1.2, "duty_factor": 0.8}}},
        "body": {"net_speed": 0.05, "fell": False}, "deafferented": {"legs": {}}}
    row = summary_row(summary, ["body.net_speed"])
    assert row == {"gait": "tetrapod", "period": 1.1, "duty": 0.7, "net_speed": 0.05, "fell": False,
                   "body.net_speed": 0.05}
