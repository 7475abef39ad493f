"""Tests of analysis/ on synthetic run directories with known step patterns."""

from __future__ import annotations

import argparse
import io
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from nwn_testing import hexapod_topology, write_synthetic_run

from analysis import (
    GaitTolerances,
    RunDirectoryError,
    analysis_window,
    analyze,
    circular_distance,
    classify_gait,
    deafferented_metrics,
    gait_metrics,
    load_run,
    relative_phase,
    summarize,
    swing_count_fractions,
)
from analysis.events import clean_activity
from analysis.topology import Topology
from nwn.cli.analyze import add_analyze_arguments, format_table, run_analyze

DT = 0.01
LEGS = ("FL", "FR", "ML", "MR", "HL", "HR")
CHANNELS = ("protractor", "retractor", "levator", "depressor", "flexor", "extensor")
TOPOLOGY = hexapod_topology()

TRIPOD = {"FL": 0.0, "MR": 0.0, "HL": 0.0, "FR": 0.5, "ML": 0.5, "HR": 0.5}
TETRAPOD = {"HL": 0.0, "MR": 0.0, "ML": 0.3, "FR": 0.3, "FL": 0.6, "HR": 0.6}
WAVE = {"HL": 0.0, "ML": 0.2, "FL": 0.4, "HR": 0.6, "MR": 0.8, "FR": 1.0}


def periodic_swing(n: int, period: float, swing: float, offsets: dict[str, float]) -> np.ndarray:
    """Integer-sample periodic swing pattern: leg swings for ``swing`` s from each onset."""
    per, sw = round(period / DT), round(swing / DT)
    i = np.arange(n)
    out = np.zeros((n, len(LEGS)), dtype=bool)
    for leg, off in offsets.items():
        out[:, LEGS.index(leg)] = ((i - round(off / DT)) % per) < sw
    return out


def walking_arrays(
    swing: np.ndarray,
    speed: float = 0.1,
    heading: float = 0.5,
    yaw_rate: float = 0.0,
    height: float = 0.15,
) -> dict[str, np.ndarray]:
    n = swing.shape[0]
    t = np.arange(n) * DT
    yaw = heading + yaw_rate * t
    pos = np.stack(
        [speed * t * np.cos(heading), speed * t * np.sin(heading), np.full(n, height)], 1
    )
    rpy = np.stack([np.zeros(n), np.zeros(n), np.angle(np.exp(1j * yaw))], 1)
    zeros3 = np.zeros((n, 6, 3))
    return {
        "t": t,
        "legs": np.array(LEGS),
        "swing": swing,
        "contact": ~swing,
        "joint_pos": zeros3,
        "motor_pos": zeros3,
        "cmd_vel": zeros3,
        "body_pos": pos,
        "body_rpy": rpy,
        "unit_names": np.array(["u0"]),
        "units": np.zeros((n, 1)),
    }


def write_run(path: Path, arrays: dict[str, np.ndarray], topology: Topology = TOPOLOGY, **fields) -> Path:
    """A run directory of synthetic arrays, with a complete manifest (control step :data:`DT`)."""
    return write_synthetic_run(path, arrays, topology, **{"control_dt": DT, **fields})


def deafferented_mn(
    n: int, period: float, phases: dict[str, float], dep_duty: float = 0.6, lev_duty: float = 0.3
) -> np.ndarray:
    """Cosine-derived MN traces (mV): depressor active for ``dep_duty`` of each cycle,
    retractor with it (duty 0.5), levator in antiphase for ``lev_duty``."""
    t = np.arange(n) * DT
    mn = np.full((n, 6, 6), -20.0)
    for leg, phi in phases.items():
        li = LEGS.index(leg)
        c = np.cos(2 * np.pi * (t / period - phi))
        mn[:, li, 3] = 10 * (c - np.cos(np.pi * dep_duty))
        mn[:, li, 1] = 10 * (c - np.cos(np.pi * 0.5))
        mn[:, li, 2] = 10 * (-c - np.cos(np.pi * lev_duty))
    return mn


def frozen_arrays(mn: np.ndarray, with_swing: bool = True) -> dict[str, np.ndarray]:
    n = mn.shape[0]
    out = {"t": np.arange(n) * DT, "legs": np.array(LEGS), "mn": mn}
    if with_swing:
        out["swing"] = mn[:, :, 2] > 0
        out["body_pos"] = np.zeros((n, 3))
        out["contact"] = np.zeros((n, 6), dtype=bool)
    return out


# --- gait ------------------------------------------------------------------------


@pytest.mark.parametrize("swing_s", [0.5, 0.4])
def test_ideal_tripod(tmp_path: Path, swing_s: float) -> None:
    run = load_run(
        write_run(tmp_path / "tripod", walking_arrays(periodic_swing(2000, 1.0, swing_s, TRIPOD)))
    )
    s = summarize(run)
    g = s["gait"]
    assert s["kind"] == "walking"
    assert g["gait_class"] == "tripod"
    for leg in LEGS:
        st_ = g["legs"][leg]
        assert st_["period_mean"] == pytest.approx(1.0)
        assert st_["period_std"] == pytest.approx(0.0, abs=1e-9)
        assert st_["duty_factor"] == pytest.approx(1 - swing_s)
        assert st_["swing_mean"] == pytest.approx(swing_s)
        assert st_["stance_mean"] == pytest.approx(1 - swing_s)
        assert st_["n_steps"] in (14, 15)  # an onset on the first window sample is not seen
    for key in ("FR/FL", "MR/ML", "HR/HL"):
        assert g["contralateral_phase"][key] == pytest.approx(0.5)
    assert g["ipsilateral_phase"]["ML/FL"] == pytest.approx(0.5)
    assert g["ipsilateral_phase"]["HL/ML"] == pytest.approx(0.5)
    assert g["phase"]["FL"] == 0.0 and g["phase"]["HL"] == 0.0
    assert g["lag_3L1"]["left"] == pytest.approx(0.0)
    assert g["lag_3L1"]["mean"] == pytest.approx(0.0)
    fr = g["swing_count_fractions"]
    assert sum(fr) == pytest.approx(1.0)
    assert sum(fr[4:]) == 0.0


def test_ideal_tetrapod() -> None:
    swing = periodic_swing(1800, 0.9, 0.3, TETRAPOD)
    t = np.arange(1800) * DT
    g = gait_metrics(swing[450:], t[450:], TOPOLOGY)
    assert g["gait_class"] == "tetrapod"
    assert g["swing_count_fractions"][2] == pytest.approx(1.0)
    assert g["legs"]["FL"]["duty_factor"] == pytest.approx(2 / 3)
    assert g["legs"]["HR"]["period_mean"] == pytest.approx(0.9)
    assert g["contralateral_phase"]["FR/FL"] == pytest.approx(2 / 3)
    assert g["lag_3L1"]["left"] == pytest.approx(0.6)
    assert g["lag_3L1"]["right"] == pytest.approx(0.6)


def test_mirrored_tetrapod() -> None:
    mirror = {"HR": 0.0, "ML": 0.0, "MR": 0.3, "FL": 0.3, "FR": 0.6, "HL": 0.6}
    swing = periodic_swing(1800, 0.9, 0.3, mirror)
    t = np.arange(1800) * DT
    g = gait_metrics(swing, t, TOPOLOGY)
    assert g["gait_class"] == "tetrapod"
    assert g["contralateral_phase"]["FR/FL"] == pytest.approx(1 / 3)


def test_tetrapod_needs_two_neighbouring_diagonal_pairs_not_the_outer_pair() -> None:
    """The paper's slow tetrapod (D1 + D2 coupled): FL and HR, which no rule couples, apart."""
    four_groups = {"FL": 0.0, "HR": 0.25, "MR": 0.5, "HL": 0.5, "FR": 0.75, "ML": 0.75}
    swing = periodic_swing(4000, 1.6, 0.24, four_groups)
    g = gait_metrics(swing, np.arange(4000) * DT, TOPOLOGY)
    assert g["gait_class"] == "tetrapod"
    assert g["gait_evidence"]["pair_synchrony"] == 1.0
    assert g["gait_evidence"]["outer_pair_synchrony"] == 0.0
    ideal = gait_metrics(periodic_swing(1800, 0.9, 0.3, TETRAPOD), np.arange(1800) * DT, TOPOLOGY)
    assert ideal["gait_evidence"]["outer_pair_synchrony"] == 1.0


def test_one_synchronous_diagonal_pair_is_not_a_tetrapod() -> None:
    """Only HL+MR together (and only the outer pair FL+HR): neither mirror version holds."""
    for offsets in ({"HL": 0.0, "MR": 0.0, "ML": 0.25, "FR": 0.5, "FL": 0.75, "HR": 0.875},
                    {"FL": 0.0, "HR": 0.0, "HL": 0.25, "MR": 0.4, "ML": 0.6, "FR": 0.8}):
        swing = periodic_swing(4000, 1.6, 0.18, offsets)
        g = gait_metrics(swing, np.arange(4000) * DT, TOPOLOGY)
        assert g["gait_evidence"]["frac_gt2_swing"] == 0.0
        assert g["gait_class"] != "tetrapod", g["gait_evidence"]


def test_wave_gait_is_pentapod() -> None:
    swing = periodic_swing(2400, 1.2, 0.2, WAVE)
    t = np.arange(2400) * DT
    g = gait_metrics(swing[600:], t[600:], TOPOLOGY)
    assert g["gait_class"] == "pentapod"
    assert g["legs"]["ML"]["duty_factor"] == pytest.approx(5 / 6)
    assert g["ipsilateral_phase"]["ML/FL"] == pytest.approx((0.2 - 0.4) % 1.2 / 1.2)
    assert g["lag_3L1"]["left"] == pytest.approx(0.4)
    assert g["lag_3L1"]["mean"] == pytest.approx(0.4)


def test_other_gaits() -> None:
    pronk = periodic_swing(1000, 1.0, 0.4, dict.fromkeys(LEGS, 0.0))
    assert classify_gait(pronk, TOPOLOGY).name == "other"
    barely = periodic_swing(1000, 8.0, 0.4, TRIPOD)
    cls = classify_gait(barely, TOPOLOGY)
    assert cls.name == "other" and cls.evidence["min_steps"] < GaitTolerances().min_steps


def test_tolerance_is_a_parameter() -> None:
    swing = periodic_swing(2000, 1.0, 0.5, TRIPOD)
    swing[100:130, LEGS.index("ML")] = True  # 4 legs in swing for 1.5 % of the time
    assert classify_gait(swing, TOPOLOGY).name == "tripod"
    strict = GaitTolerances(max_outside_fraction=0.001)
    assert classify_gait(swing, TOPOLOGY, strict).name != "tripod"


# --- body ------------------------------------------------------------------------


def test_straight_path_speed_and_heading(tmp_path: Path) -> None:
    run = load_run(
        write_run(tmp_path / "r", walking_arrays(periodic_swing(2000, 1.0, 0.5, TRIPOD)))
    )
    b = summarize(run, t_start=2.0)["body"]
    assert b["mean_speed"] == pytest.approx(0.1)
    assert b["net_speed"] == pytest.approx(0.1)
    assert b["distance"] == pytest.approx(0.1 * (19.99 - 2.0))
    assert b["heading_change"] == pytest.approx(0.0, abs=1e-9)
    assert b["fell"] is False and b["fall_time"] is None


def test_turning_heading_is_unwrapped(tmp_path: Path) -> None:
    arrays = walking_arrays(periodic_swing(2000, 1.0, 0.5, TRIPOD), yaw_rate=1.0)
    b = summarize(load_run(write_run(tmp_path / "r", arrays)), t_start=0.0)["body"]
    assert b["heading_change"] == pytest.approx(19.99)


@pytest.mark.parametrize("what", ["height", "roll", "pitch"])
def test_fall_detection(tmp_path: Path, what: str) -> None:
    arrays = walking_arrays(periodic_swing(2000, 1.0, 0.5, TRIPOD))
    if what == "height":
        arrays["body_pos"][1200:, 2] = 0.05
    else:
        arrays["body_rpy"][1200:, 0 if what == "roll" else 1] = -0.8
    b = summarize(load_run(write_run(tmp_path / "r", arrays)))["body"]
    assert b["fell"] is True
    assert b["fall_time"] == pytest.approx(12.0)


# --- deafferented --------------------------------------------------------------


PHASES = {"FL": 0.0, "FR": 0.5, "ML": 0.25, "MR": 0.75, "HL": 0.1, "HR": 0.6}


def test_deafferented_bursts(tmp_path: Path) -> None:
    run = load_run(write_run(tmp_path / "d", frozen_arrays(deafferented_mn(3000, 2.0, PHASES))))
    s = summarize(run)
    assert s["kind"] == "deafferented"
    assert "body" not in s and "gait" in s
    d = s["deafferented"]
    for leg, phi in PHASES.items():
        L = d["legs"][leg]
        assert L["has_bursts"] is True
        assert L["depressor"]["period_mean"] == pytest.approx(2.0, abs=0.011)
        assert L["depressor"]["duty"] == pytest.approx(0.6, abs=0.01)
        assert L["retractor"]["duty"] == pytest.approx(0.5, abs=0.01)
        assert L["levator_depressor_ratio"] == pytest.approx(0.5, abs=0.02)
        assert circular_distance(L["phase"], phi) < 0.01
    for key in ("FR/FL", "MR/ML", "HR/HL"):
        assert d["contralateral_phase"][key] == pytest.approx(0.5, abs=0.01)
    assert d["all_in_phase"] is False and d["legs_without_bursts"] == []


def test_deafferented_in_phase_and_silent_leg() -> None:
    n = 3000
    t = np.arange(n) * DT
    jitter = {leg: 0.03 * k for k, leg in enumerate(LEGS)}
    rep = deafferented_metrics(deafferented_mn(n, 2.0, jitter), t, TOPOLOGY)
    assert rep.all_in_phase(tolerance=0.2)
    assert not rep.all_in_phase(tolerance=0.05)
    silent = deafferented_mn(n, 2.0, dict.fromkeys(LEGS, 0.0))
    silent[:, LEGS.index("HR"), :] = -50.0
    rep = deafferented_metrics(silent, t, TOPOLOGY)
    assert rep.legs_without_bursts() == ["HR"]
    assert np.isnan(rep.legs["HR"].phase.mean)
    assert not rep.all_in_phase()
    assert rep.to_dict()["legs"]["HR"]["has_bursts"] is False


def test_chatter_suppression() -> None:
    a = np.zeros(40, dtype=bool)
    a[5:15] = True
    a[9] = False  # 1-sample dropout inside a burst
    a[30] = True  # 1-sample spike
    cleaned = clean_activity(a, min_gap=3, min_duration=3)
    expected = np.zeros(40, dtype=bool)
    expected[5:15] = True
    assert np.array_equal(cleaned, expected)
    n = 2000
    t = np.arange(n) * DT
    mn = deafferented_mn(n, 2.0, dict.fromkeys(LEGS, 0.0))
    mn[50::97, :, 3] = -5.0  # dropouts that would split bursts
    noisy = deafferented_metrics(mn, t, TOPOLOGY)
    clean = deafferented_metrics(mn, t, TOPOLOGY, min_gap=3)
    assert (
        noisy.legs["FL"].channels["depressor"].n_bursts
        > clean.legs["FL"].channels["depressor"].n_bursts
    )
    assert clean.legs["FL"].channels["depressor"].period_mean == pytest.approx(2.0, abs=0.011)


def test_frozen_run_without_optional_arrays(tmp_path: Path) -> None:
    mn = deafferented_mn(1000, 1.0, dict.fromkeys(LEGS, 0.0))
    path = write_run(tmp_path / "f", frozen_arrays(mn, with_swing=False))
    s = analyze(path, quiet=True)
    assert set(s) >= {"deafferented", "run", "window"} and "gait" not in s and "body" not in s
    assert s["deafferented"]["all_in_phase"] is True
    assert (path / "motor_bursts.png").stat().st_size > 0
    assert not (path / "footfall.png").exists()


# --- files, loading, CLI --------------------------------------------------------


def test_analyze_writes_files(tmp_path: Path) -> None:
    arrays = walking_arrays(periodic_swing(2000, 1.0, 0.5, TRIPOD))
    arrays["mn"] = deafferented_mn(2000, 1.0, TRIPOD)
    path = write_run(tmp_path / "w", arrays)
    s = analyze(path, quiet=True)
    on_disk = json.loads((path / "summary.json").read_text())
    assert on_disk == s
    assert {"gait", "body", "deafferented"} <= set(on_disk)
    for name in ("footfall.png", "footfall.svg", "motor_bursts.png", "motor_bursts.svg"):
        assert (path / name).stat().st_size > 0
    assert (path / "footfall.png").read_bytes()[:4] == b"\x89PNG"
    assert "<svg" in (path / "footfall.svg").read_text()
    assert not list(path.glob("*.tmp"))


def test_nan_becomes_null(tmp_path: Path) -> None:
    swing = periodic_swing(1000, 1.0, 0.5, TRIPOD)
    swing[:, LEGS.index("HR")] = False
    path = write_run(tmp_path / "n", walking_arrays(swing))
    analyze(path, quiet=True)
    text = (path / "summary.json").read_text()
    assert "NaN" not in text
    assert json.loads(text)["gait"]["legs"]["HR"]["period_mean"] is None


def test_load_run_errors(tmp_path: Path) -> None:
    with pytest.raises(RunDirectoryError, match="does not exist"):
        load_run(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(RunDirectoryError, match="no manifest.json"):
        load_run(tmp_path / "empty")
    bad = write_run(tmp_path / "bad", walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD)))
    (bad / "trace.npz").write_bytes(b"not a zip")
    with pytest.raises(RunDirectoryError, match="trace.npz is not the file the run wrote"):
        load_run(bad)
    arrays = walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD))
    arrays["swing"] = arrays["swing"][:50]
    with pytest.raises(RunDirectoryError, match="swing"):
        load_run(write_run(tmp_path / "shape", arrays))
    arrays = walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD))
    arrays["mn"] = np.zeros((100, 6, 4))
    with pytest.raises(RunDirectoryError, match="channels"):
        load_run(write_run(tmp_path / "mn", arrays))
    write_run(tmp_path / "manifest", walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD)))
    (tmp_path / "manifest" / "manifest.json").write_text("{oops")
    with pytest.raises(RunDirectoryError, match="manifest"):
        load_run(tmp_path / "manifest")


def test_load_run_defaults(tmp_path: Path) -> None:
    arrays = walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD))
    del arrays["t"], arrays["legs"]
    run = load_run(write_run(tmp_path / "r", arrays, control_dt=0.02))
    assert run.legs == LEGS
    assert run.dt == pytest.approx(0.02) and run.t[-1] == pytest.approx(99 * 0.02)
    assert run.get("swing").any() and run.has_body_motion


def test_a_run_without_topology_is_refused_with_the_reason(tmp_path: Path) -> None:
    """The analysis keeps no leg table: a manifest without the topology cannot be analysed."""
    arrays = walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD))
    old = write_run(tmp_path / "old", arrays)
    manifest = json.loads((old / "manifest.json").read_text())
    del manifest["topology"]
    (old / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(RunDirectoryError, match="field 'topology': Field required"):
        load_run(old)
    manifest["topology"] = {**TOPOLOGY.to_json(), "side": {"FL": "up"}}
    (old / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(RunDirectoryError, match="leg 'FL'"):
        load_run(old)


def test_topology_relations_follow_sides_and_segments() -> None:
    """The relations the metrics use, derived from each leg's side and segment."""
    topo = TOPOLOGY
    assert topo.ipsilateral_pairs() == [("FL", "ML"), ("ML", "HL"), ("FR", "MR"), ("MR", "HR")]
    assert topo.contralateral_pairs() == [("FL", "FR"), ("ML", "MR"), ("HL", "HR")]
    assert topo.diagonal_pairs() == {"left": [("ML", "FR"), ("HL", "MR")], "right": [("MR", "FL"), ("HR", "ML")]}
    assert topo.tetrapod_versions()["left"][1] == ("FL", "HR")
    assert topo.tripod_triplets() == [("FL", "MR", "HL"), ("FR", "ML", "HR")]
    assert topo.hind_front() == {"left": ("HL", "FL"), "right": ("HR", "FR")}
    assert topo.plot_order() == ["FR", "MR", "HR", "FL", "ML", "HL"]
    assert Topology.from_json(topo.to_json()) == topo


def test_to_dataframe(tmp_path: Path) -> None:
    pytest.importorskip("pandas")
    arrays = walking_arrays(periodic_swing(100, 1.0, 0.5, TRIPOD))
    arrays["mn"] = deafferented_mn(100, 1.0, TRIPOD)
    df = load_run(write_run(tmp_path / "r", arrays)).to_dataframe()
    assert len(df) == 100
    assert {"swing_FL", "mn_HR_depressor", "body_yaw", "joint_pos_ML_beta", "unit_u0"} <= set(
        df.columns
    )


def _cli(argv: list[str]) -> tuple[int, str, str]:
    parser = argparse.ArgumentParser(prog="nwn analyze")
    add_analyze_arguments(parser)
    out, err = io.StringIO(), io.StringIO()
    rc = run_analyze(parser.parse_args(argv), out=out, err=err)
    return rc, out.getvalue(), err.getvalue()


def test_cli_missing_and_corrupt_dir(tmp_path: Path) -> None:
    rc, out, err = _cli([str(tmp_path / "nope")])
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "does not exist" in err and "Traceback" not in err
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "trace.npz").write_bytes(b"\x00" * 10)
    rc, _, err = _cli([str(tmp_path / "c")])
    assert rc == 2 and err.startswith("nwn analyze: error:")


def test_cli_table_json_and_bad_window(tmp_path: Path) -> None:
    path = write_run(tmp_path / "w", walking_arrays(periodic_swing(2000, 1.0, 0.5, TRIPOD)))
    rc, out, _ = _cli([str(path), "--t-start", "3"])
    assert rc == 0 and "tripod" in out and "FL" in out
    rc, out, _ = _cli([str(path), "--json"])
    assert rc == 0 and json.loads(out)["gait"]["gait_class"] == "tripod"
    rc, out, _ = _cli([str(path), "--quiet"])
    assert rc == 0 and out == ""
    rc, _, err = _cli([str(path), "--t-start", "500"])
    assert rc == 2 and "window" in err


def test_format_table_deafferented(tmp_path: Path) -> None:
    path = write_run(tmp_path / "d", frozen_arrays(deafferented_mn(2000, 2.0, PHASES)))
    text = format_table(analyze(path, quiet=True))
    assert "all in phase: no" in text and "depressor" in text


def test_default_window() -> None:
    assert analysis_window(np.arange(2000) * DT).t_start == pytest.approx(5.0)
    assert analysis_window(np.arange(10000) * DT).t_start == pytest.approx(10.0)


# --- properties ------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    period=st.floats(0.3, 3.0),
    lag=st.floats(0.0, 0.999),
    shift=st.floats(-1000.0, 1000.0),
    n=st.integers(3, 30),
)
def test_phase_invariant_to_common_time_shift(
    period: float, lag: float, shift: float, n: int
) -> None:
    ref = np.arange(n) * period
    other = ref + lag * period
    base = relative_phase(ref, other)
    moved = relative_phase(ref + shift, other + shift)
    assert base.n == moved.n == n - 1
    assert circular_distance(base.mean, lag) < 1e-6
    assert circular_distance(moved.mean, base.mean) < 1e-6


@settings(max_examples=25, deadline=None)
@given(start=st.integers(0, 299))
def test_gait_phases_invariant_to_window_start(start: int) -> None:
    swing = periodic_swing(1500, 0.9, 0.3, TETRAPOD)
    t = np.arange(1500) * DT
    g = gait_metrics(swing[start:], t[start:], TOPOLOGY)
    assert g["gait_class"] == "tetrapod"
    assert g["contralateral_phase"]["FR/FL"] == pytest.approx(2 / 3)


@settings(max_examples=40, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(2, 120), st.just(6))))
def test_arbitrary_swing_is_well_formed(swing: np.ndarray) -> None:
    t = np.arange(swing.shape[0]) * DT
    g = gait_metrics(swing, t, TOPOLOGY)
    assert sum(swing_count_fractions(swing)) == pytest.approx(1.0)
    assert g["gait_class"] in {"tripod", "tetrapod", "pentapod", "other"}
    for leg in LEGS:
        duty = g["legs"][leg]["duty_factor"]
        assert np.isnan(duty) or 0.0 <= duty <= 1.0
    for value in {**g["contralateral_phase"], **g["ipsilateral_phase"]}.values():
        assert np.isnan(value) or 0.0 <= value < 1.0


def test_ground_class_counts_only_legs_in_swing():
    """Four groups a quarter period apart: at most two legs swing, so 'tetrapod' by the ground."""
    from analysis import ground_class

    t = np.arange(0, 40, 0.01)
    phase_of = {"FR": 0.0, "ML": 0.0, "FL": 0.25, "HR": 0.5, "MR": 0.75, "HL": 0.75}
    legs = ["FL", "FR", "ML", "MR", "HL", "HR"]
    swing = np.stack([((t / 4.0 - phase_of[leg]) % 1.0) < 0.2 for leg in legs], axis=1)
    assert ground_class(swing) == "tetrapod"
    assert ground_class(swing[:, :1].repeat(6, axis=1)) == "other"
    wave = np.stack([((t / 6.0 - k / 6) % 1.0) < 1 / 6 - 0.01 for k in range(6)], axis=1)
    assert ground_class(wave) == "pentapod"
