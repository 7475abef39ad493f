"""``nwn hypothesis``: the comparison of two sides, the pinned settings, the real CLI end to end.

The end-to-end test copies the packaged circuits and gives the copy a small catalogue of two
figures (a 3-s walk at 30 mV and a 30-s KnAll run on the frozen body), so the whole command
runs in seconds: base and hypothesis, two random starts per walking run, the page in
headless Chromium, and the reuse of every run by ``nwn figures`` and by a second call.
The hypothesis (R5cD 0.3) silences the front and middle legs of KnAll (docs/experiments.md,
§4.4), so the in-phase claim changes; the walk's numbers differ with intervals.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
from nwn_testing import error_line
from test_report import assert_self_contained, load

import nwn
from analysis.compare import Bootstrap
from nwn.figures.catalog import catalog_path, load_catalog
from nwn.figures.runs import plan_runs, replicate_plans
from nwn.hypothesis.effects import claim_effects, flatten, metric_effects

ROOT = Path(__file__).resolve().parents[1]
CIRCUIT = ROOT / "circuits" / "neurowalknet" / "hexapod.yaml"
INVERTED = ROOT / "circuits" / "neurowalknet" / "hypotheses" / "backward_inverted_rules.yaml"
BOOT = Bootstrap(n=500, seed=0)

SMALL_CATALOG = """
nwn_figures: 1
description: two small figures for the hypothesis test
quick_duration: 3
figures:
  walk:
    title: "walk: 30 mV"
    caption: "a short walk"
    family: walking
    window_last: 2
    runs:
      - {name: v30, velocity: 30, duration: 3}
    claims:
      gait: {v30: tetrapod}
  knebel:
    title: "knebel: all ganglia treated"
    caption: "KnAll on the frozen body"
    family: deafferented
    window_last: 20
    runs:
      - {name: kn, experiment: knebel_all, body: frozen, duration: 30}
    claims: {channel: depressor, threshold: 0, in_phase: [kn], antiphase: kn, phase_tolerance: 0.1, period: 5,
             antiphase_phases: {ipsilateral: 0.0, contralateral: 0.5},
             period_tolerance: 1, lev_dep: 0.5, lev_dep_tolerance: 0.15, lock_concentration: 0.9,
             lock_period_spread: 0.01}
    wording:
      in_phase: {claim: "{run}: all six hemiganglia burst in phase", paper: in phase,
                 tolerance: "every leg within {phase_tolerance} cycle of {reference}, phase-locked"}
      antiphase: {claim: "{run}: ipsilateral legs in phase, contralateral legs in anti-phase",
                  tolerance: "{phase_tolerance}, phase-locked"}
      period: {claim: "{channel} burst period about {period} s"}
      lev_dep: {claim: "levator : depressor duration about 1 : 2"}
"""

SILENCING = """nwn: 1
overlay: silence_front_middle
description: R5cD 0.3 (the front and middle legs of KnAll go tonic, docs/experiments.md 4.4)
params: {R5cD: 0.3}
run: {velocity: 10, duration: 1}
"""


def _nwn(*args, cwd: Path, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


# ----------------------------------------------------------------------------- the comparison


def _claim(text, holds, measured):
    return {"claim": text, "paper": "x", "measured": measured, "tolerance": 0.1, "holds": holds}


def test_claims_compare_by_own_runs_and_get_intervals_over_the_builds():
    base = [[_claim("c", True, {"span": v})] for v in (0.8, 0.82, 0.79)]
    hyp = [[_claim("c", False, {"span": v})] for v in (1.4, 1.38, 1.45)]
    row = claim_effects({"f": {"base": base, "hypothesis": hyp}}, BOOT, seeds=[0, 1])[0]
    assert row["changed"] and row["base"]["holds"] and not row["hypothesis"]["holds"]
    assert row["base"]["held_in"] == 3 and row["hypothesis"]["holds_share"] == 0.0
    diff = row["difference"]["span"]
    assert diff["value"] == pytest.approx(1.41 - 0.8033, abs=1e-3)
    assert diff["ci"][0] <= diff["value"] <= diff["ci"][1] and diff["ci"][0] > 0
    assert [r["seed"] for r in row["replicates"]] == [0, 1]
    one = claim_effects({"f": {"base": base[:1], "hypothesis": base[:1]}}, BOOT)[0]
    assert not one["changed"] and one["difference"]["span"]["ci"] is None  # one build per side: no interval


def test_metrics_are_numeric_leaves_and_phases_are_circular():
    measured = {"b30": {"period_mean": 8.0, "contralateral_phase": {"FR/FL": 0.98}, "gait_class": "tripod",
                        "window": [40, 80]}}
    other = {"b30": {"period_mean": 9.0, "contralateral_phase": {"FR/FL": 0.02}, "gait_class": "tripod",
                     "window": [40, 80]}}
    assert set(flatten(measured)) == {"b30.period_mean", "b30.contralateral_phase.FR/FL"}
    rows = {r["metric"]: r for r in metric_effects({"f": {"base": [measured], "hypothesis": [other]}}, BOOT)}
    assert rows["b30.period_mean"]["value"] == pytest.approx(1.0)
    phase = rows["b30.contralateral_phase.FR/FL"]
    assert phase["circular"] and phase["value"] == pytest.approx(0.04)  # across the wrap, not -0.96


def test_a_hypothesis_keeps_every_figure_runs_settings_and_replicates_only_walks():
    catalog = load_catalog(catalog_path(CIRCUIT))
    base = {p.key: p for p in plan_runs(catalog, CIRCUIT, ["fig7", "fig8"], quick=False)}
    hyp = {p.key: p for p in plan_runs(catalog, CIRCUIT, ["fig7", "fig8"], quick=False, overlays=[INVERTED])}
    assert base.keys() == hyp.keys()
    b50 = hyp["fig7/b50"].config
    assert b50.overlays[-1] == INVERTED and b50.duration == 80  # the overlay's run: block says 50 s
    assert b50.velocity.to_json() == [[0.0, 50.0]] and b50.body == "hector"
    assert hyp["fig8/knebel_meta"].config.body == "frozen"
    replicates = replicate_plans(list(hyp.values()), [0, 1])
    assert {p.key for p in replicates} == {f"fig7/b{v}#seed={k}" for v in (50, 40, 30, 20) for k in (0, 1)}
    assert all(p.config.posture == "random" and p.config.seed == p.replicate for p in replicates)


# ----------------------------------------------------------------------------- end to end


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    root = tmp_path_factory.mktemp("hypothesis")
    proc = _nwn("circuits", "--copy", root / "lib", cwd=root)
    assert proc.returncode == 0, proc.stderr
    circuit = root / "lib" / "neurowalknet" / "hexapod.yaml"
    (circuit.parent / "figures.yaml").write_text(SMALL_CATALOG, encoding="utf-8")
    hyp = root / "silence.yaml"
    hyp.write_text(SILENCING, encoding="utf-8")
    out = root / "out"
    proc = _nwn("hypothesis", hyp, circuit, "--seeds", "2", "--workers", "2", "--out", out, cwd=root)
    assert proc.returncode == 0, proc.stderr
    return {"root": root, "circuit": circuit, "hyp": hyp, "out": out, "stdout": proc.stdout}


def test_hypothesis_json_reports_the_changed_claim_and_intervals(small):
    data = json.loads((small["out"] / "hypothesis.json").read_text())
    assert data["schema"] == "nwn.hypothesis/1" and data["figures"] == ["walk", "knebel"]
    claims = {c["claim"]: c for c in data["claims"]}
    in_phase = claims["kn: all six hemiganglia burst in phase"]
    assert set(in_phase) >= {"figure", "claim", "base", "hypothesis", "changed", "difference"}
    assert in_phase["base"]["holds"] and not in_phase["hypothesis"]["holds"] and in_phase["changed"]
    assert {"measured", "holds"} <= set(in_phase["base"])
    assert data["summary"]["changed"] >= 1 and "kn: all six hemiganglia burst in phase" in small["stdout"]
    assert data["seeds"] == {"walk": [0, 1], "knebel": []}  # frozen runs have no random starts
    walk = [m for m in data["metrics"] if m["figure"] == "walk" and m["metric"] == "v30.net_speed"][0]
    assert walk["base"]["n"] == 3 and walk["hypothesis"]["n"] == 3 and walk["ci"] is not None
    assert walk["ci"][0] <= walk["value"] <= walk["ci"][1]
    assert all(math.isfinite(x) for x in walk["ci"])
    assert data["diff"]["counts"]["params"]["changed"] >= 1
    gait = claims["30 mV: tetrapod gait"]
    assert gait["base"]["n"] == 3 and len(gait["replicates"]) == 2
    report = nwn.HypothesisReport(small["out"], data)
    assert [c["claim"] for c in report.changed] == [c["claim"] for c in data["claims"] if c["changed"]]
    frame = report.to_dataframe()
    assert frame.loc[frame["claim"] == "kn: all six hemiganglia burst in phase", "changed"].item()
    assert len(report.metrics_dataframe()) == len(data["metrics"])


def test_base_runs_are_shared_with_nwn_figures_and_nothing_runs_twice(small):
    root, out = small["root"], small["out"]
    proc = _nwn("figures", small["circuit"], "--out", out / "base", "--quiet", cwd=root)
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads((out / "base" / "figures.json").read_text())["run_status"].values()) == {"reused"}
    proc = _nwn("figures", small["circuit"], "-o", small["hyp"], "--out", out / "hypothesis", "--quiet", cwd=root)
    assert proc.returncode == 0, proc.stderr
    figures = json.loads((out / "hypothesis" / "figures.json").read_text())
    assert set(figures["run_status"].values()) == {"reused"} and figures["overlays"] == [str(small["hyp"])]
    proc = _nwn("hypothesis", small["hyp"], small["circuit"], "--seeds", "2", "--out", out, "--quiet", cwd=root)
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads((out / "hypothesis.json").read_text())["run_status"].values()) == {"reused"}


def test_the_hypothesis_page_renders_in_headless_chromium(small, tmp_path):
    page = small["out"] / "index.html"
    text = assert_self_contained(page)
    assert "Claims that change" in text and "kn: all six hemiganglia burst in phase" in text
    pixels, console, dom = load(page, tmp_path / "hypothesis.png")
    assert console == [], console
    assert 'data-nwn-rendered="1"' in dom
    assert pixels.std() > 0.05
    assert '<a href="circuit.html">open the circuit explorer</a>' in text
    explorer = small["out"] / "circuit.html"
    source = explorer.read_text(encoding="utf-8")
    assert 'id="nwn-explorer-data"' in source and "silence.yaml" in source
    _, console, dom = load(explorer, tmp_path / "explorer.png")
    assert console == [], console


def test_bad_hypothesis_input_is_one_line(tmp_path):
    proc = _nwn("hypothesis", tmp_path / "missing.yaml", "--out", tmp_path / "x", cwd=tmp_path)
    assert proc.returncode == 2 and "missing.yaml" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    with pytest.raises(nwn.UsageError, match=r"unknown figure\(s\) fig99"):
        nwn.hypothesis(INVERTED, only=["fig99"], out=tmp_path / "x")
    with pytest.raises(nwn.UsageError, match="--seeds must be 0 or more"):
        nwn.hypothesis(INVERTED, seeds=-1, out=tmp_path / "x")


def test_a_users_folder_is_refused_before_anything_runs(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    proc = _nwn("hypothesis", INVERTED, "--only", "fig7", "--out", mine, cwd=tmp_path)
    line = error_line(proc, "is not a hypothesis folder", "notes.txt")
    assert "mine" in line
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "data.csv").write_text("1,2\n")
    proc = _nwn("hypothesis", INVERTED, "--only", "fig7", "--base", tmp_path / "base", "--out", tmp_path / "h",
                cwd=tmp_path)
    error_line(proc, "is not a figures folder", "data.csv")
    assert not (tmp_path / "h").exists() and sorted(p.name for p in (tmp_path / "base").iterdir()) == ["data.csv"]
