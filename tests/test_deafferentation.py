"""The deafferentation experiments of the paper's Fig 8 (Knebel et al.), as the reference runs them.

Joints frozen at the reference's start posture, pilocarpine on all legs (the reference's
settings for every Kn case), 60 s, depressor bursts = MN > 0 on float32 values (as the authors
recorded them), analysed from 10 s on (the analysis default). The expected numbers are the
measured results of this reproduction; docs/experiments.md tabulates them and explains them.

* KnAll, KnPro, KnMes: every leg in phase (paper Fig 8A-C).
* KnMet: left and right legs are bit-identical only with a mirror-symmetric posture; the
  reference's own start posture is slightly asymmetric, and then the contralateral phase drifts
  and locks at 0.36 (not the paper's 0.5, Fig 8D). Breaking the symmetry by the initial state
  (hypotheses/knebel_symmetry_break.yaml) gives the mirror-image lock, 0.35 with the right legs
  leading.
* The best rule-5 change found for Fig 8D (hypotheses/knebel_hind_antiphase.yaml) gives it in
  KnMet but breaks KnAll's in-phase pattern.
* The literal "deafferented, no pilocarpine" reading of the untreated ganglia
  (hypotheses/knebel_meta_deafferented_only.yaml) silences the untreated legs (MR excepted:
  the ipsilateral rule 5 drives it from HR).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from nwn_testing import hexapod_topology

from analysis.deafferented import DeafferentedReport, deafferented_metrics
from analysis.events import cycle_phases, rising_edges
from analysis.window import analysis_window
from nwn_dsl import compile_circuit
from simulate.bodies.frozen import FrozenBody
from simulate.bodies.protocol import SENSOR_KINDS
from simulate.runner import run_circuit

REPO = Path(__file__).resolve().parents[1]
CIRCUIT = REPO / "circuits" / "neurowalknet" / "hexapod.yaml"
EXPERIMENTS = CIRCUIT.parent / "experiments"
HYPOTHESES = CIRCUIT.parent / "hypotheses"
DURATION = 60.0
LEFT_RIGHT = ((0, 1), (2, 3), (4, 5))
DEPRESSOR = "depressor"
#: Tolerances: periods to two control ticks, phases to 0.02 cycles.
PERIOD_TOL = 0.02
PHASE_TOL = 0.02
#: Measured depressor / retractor periods (s) of every leg, and levator : depressor duty.
PUBLISHED = {
    "knebel_all": (6.828, 11.253),
    "knebel_pro": (6.607, 10.940),
    "knebel_meso": (6.767, 11.167),
}
LEV_DEP_RATIO = 0.51
LEV_DEP_TOL = 0.05
#: Where the contralateral phase of KnMet locks once the symmetry is broken: by the reference
#: posture (right lags), and by the overlay on the mirrored posture (right leads).
KNMET_LOCK = 0.36
KNMET_LOCK_MIRRORED = 0.353
#: Depressor periods (s) of HL and HR when only the hind legs get pilocarpine.
DEAFF_ONLY_PERIODS = (5.569, 5.789)


class MirroredFrozenBody(FrozenBody):
    """The reference start posture with every right leg set to the mirror image of its left partner."""

    def __init__(self) -> None:
        super().__init__()
        angles = self._angles.copy()
        for left, right in LEFT_RIGHT:
            angles[right] = -angles[left]
        flat = angles.reshape(-1)
        per_kind = {"motor_angle": flat, "joint_angle": flat, "speed": np.zeros_like(flat)}
        self._angles = angles
        self._sensors = np.stack([per_kind[k] for k in SENSOR_KINDS], axis=1).reshape(-1)


@dataclass
class Run:
    mn: np.ndarray  # [T, legs, channels], float32 like the authors' recordings
    t: np.ndarray
    legs: list[str]
    channels: list[str]

    def report(self) -> DeafferentedReport:
        sl = analysis_window(self.t).slice
        topology = hexapod_topology()
        assert list(topology.legs) == self.legs and list(topology.mn_channels) == self.channels
        return deafferented_metrics(self.mn[sl], self.t[sl], topology)

    def onsets(self, leg: str) -> np.ndarray:
        active = self.mn[:, self.legs.index(leg), self.channels.index(DEPRESSOR)] > 0
        return self.t[rising_edges(active)]

    def cycle_phases(self, leg: str, ref: str) -> np.ndarray:
        return cycle_phases(self.onsets(ref), self.onsets(leg))


def simulate(experiment: str, *hypotheses: str, body: FrozenBody | None = None) -> Run:
    overlays = [EXPERIMENTS / f"{experiment}.yaml", *(HYPOTHESES / f"{h}.yaml" for h in hypotheses)]
    compiled = compile_circuit(CIRCUIT, overlays)
    body = body or FrozenBody()
    result = run_circuit(compiled, body, DURATION, {"velocity": float(compiled.init[compiled.index("velocity")])})
    rec = compiled.recordings or {}
    channels = rec["signals"]["mn"]["channels"]
    return Run(np.asarray(result.trace["mn"], dtype=np.float32), result.trace["t"], list(result.trace["legs"]),
               channels)


_RUNS: dict[tuple, Run] = {}


def cached(experiment: str, *hypotheses: str, mirrored: bool = False) -> Run:
    key = (experiment, hypotheses, mirrored)
    if key not in _RUNS:
        _RUNS[key] = simulate(experiment, *hypotheses, body=MirroredFrozenBody() if mirrored else None)
    return _RUNS[key]


def test_cli_knebel_all(tmp_path: Path) -> None:
    """The real command line: all legs in phase, depressor 6.83 s, retractor 11.25 s, lev:dep 1:2."""
    out = tmp_path / "knebel_all"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-m", "nwn", "run", "--experiment", "knebel_all",
                           "--duration", str(DURATION), "--out", str(out), "--quiet", "--plots"],
                          cwd=REPO, capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    deaff = json.loads((out / "summary.json").read_text())["deafferented"]
    assert deaff["all_in_phase"]
    assert deaff["legs_without_bursts"] == []
    for leg in deaff["legs"].values():
        assert leg["depressor"]["period_mean"] == pytest.approx(PUBLISHED["knebel_all"][0], abs=PERIOD_TOL)
        assert leg["retractor"]["period_mean"] == pytest.approx(PUBLISHED["knebel_all"][1], abs=PERIOD_TOL)
        assert leg["levator_depressor_ratio"] == pytest.approx(LEV_DEP_RATIO, abs=LEV_DEP_TOL)
    assert (out / "motor_bursts.png").is_file()


@pytest.mark.parametrize("experiment", ["knebel_all", "knebel_pro", "knebel_meso"])
def test_treated_ganglia_in_phase(experiment: str) -> None:
    """Paper Fig 8A-C: all six legs burst in phase, with the measured periods and a 1:2 lev:dep ratio."""
    report = cached(experiment).report()
    assert report.all_in_phase(), {k: v.phase.mean for k, v in report.legs.items()}
    dep, ret = PUBLISHED[experiment]
    for leg in report.legs.values():
        assert leg.channels["depressor"].period_mean == pytest.approx(dep, abs=PERIOD_TOL)
        assert leg.channels["retractor"].period_mean == pytest.approx(ret, abs=PERIOD_TOL)
        assert leg.levator_depressor_ratio == pytest.approx(LEV_DEP_RATIO, abs=LEV_DEP_TOL)
        assert leg.phase.concentration > 0.99


def test_knmet_mirrored_posture_left_right_bit_identical() -> None:
    """KnMet with a mirror-symmetric posture: every beta and gamma MN of a right leg equals its left partner.

    The reference's kick is the same in every leg, so nothing breaks the symmetry: all legs stay
    in phase and the paper's contralateral anti-phase (Fig 8D) cannot appear. (Alpha differs:
    the reference's CPGfrequ and alpha offsets are not left/right symmetric.)
    """
    run = cached("knebel_meta", mirrored=True)
    for left, right in LEFT_RIGHT:
        for ch in ("levator", "depressor", "flexor", "extensor"):
            k = run.channels.index(ch)
            assert np.array_equal(run.mn[:, left, k], run.mn[:, right, k]), (run.legs[left], ch)
    report = run.report()
    assert report.all_in_phase()
    assert all(v.mean == 0.0 for v in report.contralateral_phase.values())


def test_knmet_reference_posture_drifts_to_036() -> None:
    """KnMet at the reference's own (slightly asymmetric) start posture: contralateral phase 0 → 0.36.

    Ipsilateral legs stay in phase; every contralateral pair drifts through the first cycles and
    locks near 0.36 by about 40 s: not in phase, and not the paper's anti-phase either.
    """
    run = cached("knebel_meta")
    for leg, ref in (("FR", "FL"), ("MR", "ML"), ("HR", "HL")):
        phases = run.cycle_phases(leg, ref)
        assert phases[0] == pytest.approx(0.0, abs=PHASE_TOL)
        assert np.all(np.diff(phases[1:6]) > 0), phases
        assert phases[-3:] == pytest.approx(KNMET_LOCK, abs=PHASE_TOL)
    for leg, ref in (("ML", "FL"), ("HL", "ML"), ("MR", "FR"), ("HR", "MR")):
        assert np.all(np.abs((run.cycle_phases(leg, ref) + 0.5) % 1 - 0.5) < PHASE_TOL)
    assert not run.report().all_in_phase()


def test_knmet_symmetry_break_overlay_locks_at_035() -> None:
    """The symmetry-breaking initial state (overlay) on the mirrored posture: a drift to ±0.35, not 0.5.

    The right legs start ahead, so they lead: right relative to left locks at 1 − 0.35.
    """
    run = cached("knebel_meta", "knebel_symmetry_break", mirrored=True)
    for leg, ref in (("FR", "FL"), ("MR", "ML"), ("HR", "HL")):
        phases = run.cycle_phases(leg, ref)
        assert np.ptp(phases[-3:]) < 0.005, phases
        assert 1.0 - phases[-1] == pytest.approx(KNMET_LOCK_MIRRORED, abs=PHASE_TOL)


def test_symmetry_break_keeps_knall_in_phase() -> None:
    """The same overlay on KnAll: the in-phase 5c coupling pulls every leg back in phase (Fig 8A holds)."""
    report = cached("knebel_all", "knebel_symmetry_break").report()
    assert report.all_in_phase()
    assert all(abs(v.mean - 0.5) > 0.45 for v in report.contralateral_phase.values())


def test_knmet_deafferented_only_silences_untreated_legs() -> None:
    """Literal "deafferented but not treated" (no pilo on front and middle legs): the untreated legs stop.

    FL, FR and ML have no depressor bursts; MR is not silent but entrained by HR through the
    ipsilateral rule 5 (same period, in phase). The two hind legs then burst with different
    periods, so they are not phase-locked at all.
    """
    report = cached("knebel_meta", "knebel_meta_deafferented_only").report()
    assert sorted(report.legs_without_bursts()) == ["FL", "FR", "ML"]
    mr, hl, hr = (report.legs[leg].channels["depressor"] for leg in ("MR", "HL", "HR"))
    assert mr.period_mean == pytest.approx(hr.period_mean, abs=PERIOD_TOL)
    assert hl.period_mean == pytest.approx(DEAFF_ONLY_PERIODS[0], abs=PERIOD_TOL)
    assert hr.period_mean == pytest.approx(DEAFF_ONLY_PERIODS[1], abs=PERIOD_TOL)


def test_hind_antiphase_gains_give_8d_but_break_8a() -> None:
    """hypotheses/knebel_hind_antiphase.yaml (R5chD 0.5, R5iD 0.3): KnMet anti-phase, KnAll no longer in phase.

    The best rule-5 change found (docs/notes/fig8_research_log.md §4): every contralateral pair ends near 0.5
    with the ipsilateral legs in phase, but the same gains pull HL out of KnAll's in-phase group.
    """
    meta = cached("knebel_meta", "knebel_hind_antiphase", "knebel_symmetry_break")
    for leg, ref in (("FR", "FL"), ("MR", "ML"), ("HR", "HL")):
        assert meta.cycle_phases(leg, ref)[-1] == pytest.approx(0.5, abs=0.05)
    for leg, ref in (("ML", "FL"), ("HL", "ML"), ("MR", "FR"), ("HR", "MR")):
        assert np.all(np.abs((meta.cycle_phases(leg, ref)[2:] + 0.5) % 1 - 0.5) < PHASE_TOL)
    knall = cached("knebel_all", "knebel_hind_antiphase", "knebel_symmetry_break").report()
    assert not knall.all_in_phase()
    assert knall.legs["HL"].phase.mean == pytest.approx(0.68, abs=PHASE_TOL)
