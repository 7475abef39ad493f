"""Swing prolongation as data: a latch unit, ``t`` and parameter-selected conditions.

The mechanism of circuits/neurowalknet/swing_disturbance.yaml is built from plain language
constructs; the tiny circuit here uses the same ones with swings at known times, so the
answer is known step by step. Then the real file: dead (compiled away) by default, acting
on one leg's lanes when selected, and one short closed-loop run that prolongs a swing.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from nwn_testing import make_circuit, simulate

from analysis.events import all_intervals
from analysis.run_dir import load_run
from nwn.figures.attractors import Disturbance, load_map_spec
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import RunSpec, default_circuit
from nwn_dsl import compile_circuit
from simulate.runner import Schedule

REPO = Path(__file__).resolve().parents[1]
DT = 0.001
#: Swings of the tiny module, in s (open intervals), and the motor neuron's resting value.
SWINGS = ((0.010, 0.020), (0.040, 0.050), (0.070, 0.080))
MN = 10.0

MODULE = """
params: {number: 0}
aliases:
  swing: (t > 0.010 and t < 0.020) or (t > 0.040 and t < 0.050) or (t > 0.070 and t < 0.080)
units:
  - {name: mn, cm: 1, iapp: 10}
  - for: {k: 1..2}
    name: hold{k}.onset
    kind: constant
    init: 0
conditions:
  - for: {k: 1..2}
    name: hold{k}.arm
    phase: after_clip
    when: number == hold{k}_leg and hold{k}.onset == 0 and t > hold{k}_after and swing
    set:
      hold{k}.onset: t
  - for: {k: 1..2}
    name: hold{k}.silence
    phase: after_clip
    when: number == hold{k}_leg and hold{k}.onset > 0 and t < hold{k}.onset + hold{k}_by and swing
    set:
      mn: 0
"""


def _tiny(tmp_path: Path, **params: float):
    values = {"hold1_leg": 0, "hold1_after": 0, "hold1_by": 0, "hold2_leg": 0, "hold2_after": 0, "hold2_by": 0,
              **params}
    text = "params: {" + ", ".join(f"{k}: {v}" for k, v in values.items()) + "}\n"
    path = make_circuit(tmp_path, MODULE, dynamics=f"{{dt: {DT}}}", names=("A", "B"),
                        instance_params="{number: [1, 2]}", circuit=text)
    return compile_circuit(path)


def _expected_mn(steps: int, holds: list[tuple[float, float]]) -> np.ndarray:
    """MN per step: 0 while a hold (first swing moment after ``after``, for ``by`` s) lasts."""
    t = np.arange(1, steps + 1) * DT
    in_swing = np.zeros(steps, dtype=bool)
    for lo, hi in SWINGS:
        in_swing |= (t > lo) & (t < hi)
    mn = np.full(steps, MN)
    for after, by in holds:
        onset = t[np.flatnonzero(in_swing & (t > after))[0]]
        mn[in_swing & (t >= onset) & (t < onset + by)] = 0.0
    return mn


def test_latch_holds_the_first_swing_after_the_onset(tmp_path: Path) -> None:
    compiled = _tiny(tmp_path, hold1_leg=2, hold1_after=0.025, hold1_by=0.005)
    trace = simulate(compiled, 100)   # fast engine, checked bit for bit against the naive one
    np.testing.assert_array_equal(trace["B.mn"], _expected_mn(100, [(0.025, 0.005)]))
    np.testing.assert_array_equal(trace["A.mn"], _expected_mn(100, []))
    t = np.arange(1, 101) * DT
    onset = trace["B.hold1.onset"]
    first = int(np.flatnonzero(onset > 0)[0])
    assert onset[first] == t[first] and t[first] > 0.040 and np.all(onset[first:] == onset[first])
    assert np.all(trace["A.hold1.onset"] == 0)


def test_a_sequence_of_holds_and_a_hold_cut_short_by_the_swing_end(tmp_path: Path) -> None:
    """Slot 2 on the same leg later; slot 1 longer than the swing it holds stops at its end."""
    compiled = _tiny(tmp_path, hold1_leg=1, hold1_after=0.005, hold1_by=0.050,
                     hold2_leg=1, hold2_after=0.060, hold2_by=0.003)
    trace = simulate(compiled, 100)
    np.testing.assert_array_equal(trace["A.mn"], _expected_mn(100, [(0.005, 0.050), (0.060, 0.003)]))
    np.testing.assert_array_equal(trace["B.mn"], _expected_mn(100, []))


def test_unselected_slots_compile_away(tmp_path: Path) -> None:
    assert not _tiny(tmp_path).programs["after_clip"].code
    assert _tiny(tmp_path / "on", hold1_leg=1, hold1_by=0.01).programs["after_clip"].code


def test_real_circuit_dead_by_default_and_one_leg_when_selected() -> None:
    circuit = default_circuit()
    plain = compile_circuit(circuit)
    assert not plain.programs["after_clip"].code   # the reference's after-clip phase stays empty
    slot2 = Disturbance(leg_param="prolong2_leg", after_param="prolong2_after", by_param="prolong2_by",
                        leg_number="leg_number", onset_unit="prolong2.onset")
    numbers = slot2.leg_numbers(plain)
    assert sorted(numbers.values()) == list(range(1, len(numbers) + 1))
    leg = sorted(numbers)[0]
    chosen = compile_circuit(circuit, params=slot2.params(numbers[leg], 3.0, 0.5))
    touched = {chosen.names[i].split(".")[0] for i in chosen.programs["after_clip"].index}
    assert touched == {leg}
    assert chosen.content_hash() != plain.content_hash()


def test_closed_loop_run_prolongs_one_swing(tmp_path: Path) -> None:
    """``nwn run --set`` holds ML's first swing after 0.5 s for 1 s; before that, the run is the
    undisturbed one sample for sample."""
    slot = load_map_spec(default_circuit()).disturbance
    numbers = slot.leg_numbers(compile_circuit(default_circuit()))
    leg, after, by, duration = "ML", 0.5, 1.0, 5.0
    sets = [f"--set={k}={v:g}" for k, v in slot.params(numbers[leg], after, by).items()]
    out = tmp_path / "disturbed"
    proc = subprocess.run([str(Path(sys.executable).with_name("nwn")), "run", "--duration", f"{duration:g}",
                           "--velocity", "30", *sets, "--record", f"{leg}.{slot.onset_unit}", "--out", str(out),
                           "--quiet"], capture_output=True, text=True, timeout=300, cwd=REPO)
    assert proc.returncode == 0, proc.stderr
    run_experiment(RunSpec(circuit=default_circuit(), velocity=Schedule.parse(30), duration=duration),
                   tmp_path / "plain", quiet=True)
    disturbed, plain = load_run(out), load_run(tmp_path / "plain")
    held_at = float(disturbed.get("units")[-1, 0])
    assert after < held_at < duration - by
    column = disturbed.legs.index(leg)
    swing_d, swing_p = disturbed.get("swing")[:, column], plain.get("swing")[:, column]
    before = disturbed.t < held_at - 0.02
    np.testing.assert_array_equal(disturbed.get("swing")[before], plain.get("swing")[before])

    def held_swing(swing: np.ndarray) -> float:
        starts, ends = all_intervals(swing)
        k = int(np.flatnonzero((disturbed.t[starts] < held_at) & (disturbed.t[ends - 1] >= held_at - 0.02))[0])
        return float((ends[k] - starts[k]) * disturbed.dt)

    assert held_swing(swing_d) - held_swing(swing_p) == pytest.approx(by, abs=0.25)
