"""`nwn figures`: the catalogue, the figure families on stored runs, the gallery, the CLI end to end.

The families are exercised on small stored run directories (tests/data): ``walk_small`` (3 s at
30 mV from the default posture, with motor neurons) and ``walk_30mV_tail`` (the last 24 s of an
80-s walk at 30 mV from the start posture: swing and body pose only), placed where
`nwn figures` keeps its runs. The end-to-end test runs ``nwn figures --only fig7 --quick``
through the real CLI twice: the second call must reuse every run.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.run_dir import load_run
from nwn.figures import motor, walking
from nwn.figures.base import FigureContext
from nwn.figures.build import select_figures
from nwn.figures.catalog import catalog_path, load_catalog
from nwn.figures.gallery import gallery_html
from nwn.figures.runs import RunOutcome, plan_runs, run_dir
from nwn_dsl.errors import CircuitError
from simulate.bodies.kinematics import FootKinematics

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
CIRCUIT = ROOT / "circuits" / "neurowalknet" / "hexapod.yaml"
IDS = ("fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "fig10", "s2", "s3", "s4")

SMALL_CATALOG = """
nwn_figures: 1
description: test catalogue
quick_duration: 2
figures:
  walk:
    title: "walking test"
    caption: "stored runs"
    family: walking
    window_last: 20
    runs:
      - {name: v30, velocity: 30, duration: 80, label: "A  30 mV"}
      - {name: short, velocity: 30, duration: 3}
    claims:
      gait: {v30: tetrapod}
      speed_order: [short, v30]
      sequence: [v30]
      sequence_tolerance: 0.1
      stable: [v30]
      max_period_cv: 0.1
  motor:
    title: "motor test"
    caption: "stored run with motor neurons"
    family: one_leg_walking
    runs:
      - {name: short, ref: walk/short}
    claims: {channel: retractor, threshold: 0, walking_leg: FL, ipsilateral: [ML, HL],
             contralateral: [FR, MR, HR], phase_tolerance: 0.15, period_tolerance: 0.1, weakest: HR,
             min_concentration: 0.8, weakest_margin: 0.01}
    wording:
      ipsilateral: {claim: "{run}: {ipsilateral} lock to {walking_leg}", paper: locked}
      contralateral: {claim: "{run}: {contralateral} together", paper: together}
      weakest: {claim: "{run}: {weakest} weakest", tolerance: "by > {weakest_margin}", note: "tied: {tied}"}
"""


@pytest.fixture()
def small(tmp_path):
    """A catalogue file and an output folder holding the stored runs where the catalogue expects them."""
    path = tmp_path / "figures.yaml"
    path.write_text(SMALL_CATALOG, encoding="utf-8")
    out = tmp_path / "out"
    shutil.copytree(DATA / "walk_30mV_tail", run_dir(out, "walk", "v30"))
    shutil.copytree(DATA / "walk_small", run_dir(out, "walk", "short"))
    return load_catalog(path), out


def context(catalog, out, fig_id, quick=False):
    return FigureContext(fig_id, catalog.figures[fig_id], catalog, out, quick, {})


def test_the_catalogue_has_every_figure_of_the_issue():
    catalog = load_catalog(catalog_path(CIRCUIT))
    assert tuple(catalog.figures) == IDS
    plans = plan_runs(catalog, CIRCUIT, list(catalog.figures), quick=False)
    assert len({p.key for p in plans}) == len(plans)  # shared runs appear once
    assert {p.key for p in plan_runs(catalog, CIRCUIT, ["fig5"], quick=True)} >= {"fig3/v50", "s3/v8", "s2/v45"}
    assert all(p.config.duration <= catalog.quick_duration for p in plan_runs(catalog, CIRCUIT, ["fig3"], True))
    with pytest.raises(CircuitError, match="unknown figure.*fig99"):
        select_figures(catalog, ["fig3", "fig99"])


def test_catalogue_errors_are_located(tmp_path):
    bad = tmp_path / "figures.yaml"
    bad.write_text(SMALL_CATALOG.replace("window_last: 20", "window_lats: 20"), encoding="utf-8")
    with pytest.raises(CircuitError) as err:
        load_catalog(bad)
    assert "figures.yaml:10:" in str(err.value) and "window_lats" in str(err.value)
    bad.write_text(SMALL_CATALOG.replace("ref: walk/short", "ref: walk/nothing"), encoding="utf-8")
    with pytest.raises(CircuitError, match="unknown run walk/nothing"):
        load_catalog(bad)


def test_walking_family_on_a_stored_30mV_walk(small):
    catalog, out = small
    result = walking.build(context(catalog, out, "walk"))
    assert result.files == ["walk.png", "walk.svg"] and (out / "walk.png").stat().st_size > 1000
    m = result.measured["v30"]
    assert m["gait_class"] == "tetrapod" and m["min_steps"] >= 2
    claims = {c.claim: c for c in result.claims}
    assert claims["30 mV: tetrapod gait"].holds
    assert claims["30 mV: ipsilateral swings run hind → middle → front"].holds
    assert all(span <= 1.1 for span in m["sequence_span"].values())
    assert not any(c.quick for c in result.claims)
    assert {"claim", "paper", "measured", "tolerance", "holds"} <= set(result.claims[0].to_dict())


def test_motor_family_draws_and_marks_quick_claims(small):
    catalog, out = small
    result = motor.build_borgmann(context(catalog, out, "motor", quick=True))
    assert result.files == ["motor.png", "motor.svg"]
    assert result.claims and all(c.quick for c in result.claims)
    assert all(isinstance(c.holds, bool) for c in result.claims)
    # the wording is the catalogue's, its places filled from the run and the claim parameters
    assert [(c.claim, c.paper) for c in result.claims[:2]] == [("30 mV: ML, HL lock to FL", "locked"),
                                                                ("30 mV: FR, MR, HR together", "together")]
    assert (result.claims[2].claim, result.claims[2].tolerance) == ("30 mV: HR weakest", "by > 0.01")


def test_claim_wording_with_a_place_the_claim_does_not_fill_is_an_error(small, tmp_path):
    path = tmp_path / "figures.yaml"
    path.write_text(SMALL_CATALOG.replace("{contralateral} together", "{contralateral} {colour}"), encoding="utf-8")
    catalog, out = load_catalog(path), small[1]
    with pytest.raises(CircuitError, match=r"motor: wording.contralateral has a place \{colour\}"):
        motor.build_borgmann(context(catalog, out, "motor", quick=True))
    path.write_text(SMALL_CATALOG.replace("{weakest} weakest", "{weakest!r} weakest"), encoding="utf-8")
    with pytest.raises(CircuitError, match="a place is a bare name"):
        load_catalog(path)


def test_a_missing_run_makes_its_claims_fail_with_the_reason(small):
    catalog, out = small
    shutil.rmtree(run_dir(out, "walk", "v30"))
    ctx = context(catalog, out, "walk")
    ctx.outcomes = {"walk/v30": RunOutcome("walk/v30", "missing", 0.0, "experiment 'x' does not exist")}
    result = walking.build(ctx)
    gait = next(c for c in result.claims if "gait" in c.claim)
    assert not gait.holds and "experiment 'x' does not exist" in gait.note


def test_feet_in_the_body_frame():
    """Stance feet lie below the body and front feet ahead of hind feet, on their own side."""
    run = load_run(DATA / "walk_small")
    with FootKinematics("default") as kin:
        feet = kin.feet(run.get("joint_pos")[::50])
        bases = kin.leg_bases()
        assert kin.body_length > 0.5
    legs = list(run.legs)
    z = feet[:, :, 2][~run.get("swing")[::50]]
    assert np.all(z < -0.05) and np.all(z > -0.25)  # the body frame's origin is 0.13-0.2 m up
    assert feet[:, legs.index("FL"), 0].mean() > feet[:, legs.index("HL"), 0].mean() + 0.3
    assert feet[:, legs.index("FL"), 1].mean() > 0 > feet[:, legs.index("FR"), 1].mean()
    assert bases["FL"][0] > bases["ML"][0] > bases["HL"][0]


def test_gallery_lists_figures_and_claims():
    data = {"quick": True, "generated": "now", "command": "nwn figures --quick", "circuit": "c.yaml",
            "wall_s": {"total": 1.0}, "figures": {"fig7": {
                "title": "Fig 7", "caption": "backward <walking>", "files": [], "runs": [],
                "claims": [{"claim": "a claim", "paper": {"x": 1}, "measured": [0.5, None], "tolerance": 0.1,
                            "holds": False, "quick": True}]}}}
    page = gallery_html(Path("."), data)
    assert "backward &lt;walking&gt;" in page and "a claim [quick]" in page and "✗ fails" in page


def _nwn(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def test_nwn_figures_fig7_quick_end_to_end(tmp_path):
    out = tmp_path / "figs"
    proc = _nwn("figures", "--only", "fig7", "--quick", "--out", str(out), "--workers", "2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "claims" in proc.stdout and "fig7/b50: ran" in proc.stderr
    for name in ("fig7.png", "fig7.svg", "figures.json", "index.html"):
        assert (out / name).stat().st_size > 0
    data = json.loads((out / "figures.json").read_text())
    fig = data["figures"]["fig7"]
    assert data["quick"] and [r["name"] for r in fig["runs"]] == ["b50", "b40", "b30", "b20"]
    assert len(fig["claims"]) == 4 and all(c["quick"] for c in fig["claims"])
    assert all((out / r["path"] / "manifest.json").is_file() for r in fig["runs"])
    again = _nwn("figures", "--only", "fig7", "--quick", "--out", str(out), "--workers", "1", "--quiet",
                 cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert set(json.loads((out / "figures.json").read_text())["run_status"].values()) == {"reused"}


def test_nwn_figures_bad_input_is_one_line(tmp_path):
    proc = _nwn("figures", "--only", "fig99", "--out", str(tmp_path / "x"), cwd=tmp_path)
    assert proc.returncode == 2 and "unknown figure(s) fig99" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
