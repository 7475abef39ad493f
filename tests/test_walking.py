"""Closed-loop walking acceptance on PyBullet Hector (real physics, real run directories).

The body's default physics step (2 ms; docs/body.md shows the gait table does not change from
the authors' 1 ms to 2 ms).
The full eight-velocity sweep (80–300 s runs) is studies/gait_sweep.py; these are the
short versions that keep the suite fast.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis import analyze, load_run
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import RunSpec, default_circuit
from simulate.bodies import load_body_description
from simulate.runner import Schedule


def walk(tmp_path_factory, velocity, duration: float, posture: str = "start", physics_dt: float | None = None):
    out = tmp_path_factory.mktemp("walk") / "run"
    config = RunSpec(circuit=default_circuit(), velocity=Schedule.parse(velocity), duration=duration,
                              posture=posture, physics_dt=physics_dt)
    run = run_experiment(config, out, quiet=True)
    return load_run(run.path), run.summary


@pytest.fixture(scope="module")
def fast(tmp_path_factory):
    return walk(tmp_path_factory, 40, 30.0)


@pytest.fixture(scope="module")
def slow(tmp_path_factory):
    return walk(tmp_path_factory, 20, 30.0)


def test_stands_still_at_zero_velocity(tmp_path_factory) -> None:
    """At 0 mV the robot stands; the one leg the start posture puts behind its PEP (FR) makes a
    single slow swing to its AEP, nothing else steps and the body does not travel."""
    run, summary = walk(tmp_path_factory, 0, 10.0)
    a, t = run.arrays, run.t
    onsets = np.diff(a["swing"].astype(int), axis=0) == 1
    assert not onsets[t[1:] > 1.0].any(), "no swing starts after the posture correction"
    assert not a["swing"][t > 8.0].any()
    assert np.abs(a["body_pos"][:, :2] - a["body_pos"][0, :2]).max() < 0.03
    assert np.abs(a["body_rpy"]).max() < np.radians(5)
    assert np.ptp(a["body_pos"][t > 8.0, :2], axis=0).max() < 0.002
    assert a["contact"][t > 9.0].all()
    assert summary["body"]["fell"] is False


def test_fast_walk_is_a_tripod(fast) -> None:
    run, summary = fast
    assert summary["gait"]["gait_class"] == "tripod", summary["gait"]
    assert summary["body"]["fell"] is False
    assert run.arrays["body_pos"][-1, 0] - run.arrays["body_pos"][0, 0] > 1.5


def test_slow_walk_is_a_tetrapod(slow) -> None:
    run, summary = slow
    assert summary["gait"]["gait_class"] == "tetrapod", summary["gait"]
    assert summary["body"]["fell"] is False
    assert run.arrays["body_pos"][-1, 0] - run.arrays["body_pos"][0, 0] > 0.5


def test_slowest_tetrapod_couples_two_diagonal_pairs(tmp_path_factory) -> None:
    """15 mV: HL+MR and ML+FR swing together (the paper's D1 + D2); FL and HR, which no rule
    couples, swing a quarter period apart (docs/body.md)."""
    run, summary = walk(tmp_path_factory, 15, 60.0)
    gait = summary["gait"]
    assert gait["gait_class"] == "tetrapod", gait
    assert gait["gait_evidence"]["pair_synchrony"] >= 0.9
    assert gait["gait_evidence"]["frac_gt2_swing"] == 0.0
    phase = gait["phase"]
    assert abs(phase["MR"] - phase["HL"]) < 0.05 and abs(phase["FR"] - phase["ML"]) < 0.05
    assert summary["body"]["fell"] is False


@pytest.mark.parametrize(("velocity", "duration", "gait"), [(50, 30.0, "tripod"), (10, 60.0, "pentapod")])
def test_gait_at_the_ends_of_the_range(tmp_path_factory, velocity, duration, gait) -> None:
    run, summary = walk(tmp_path_factory, velocity, duration)
    assert summary["gait"]["gait_class"] == gait, summary["gait"]
    assert summary["body"]["fell"] is False


def test_the_default_physics_step_walks_like_the_authors_step(tmp_path_factory, slow) -> None:
    """20 mV for 30 s at the authors' 1 ms against the default step: the same steps, tick by tick."""
    from simulate.bodies.description import load_body_description

    reference = load_body_description().physics.reference_physics_dt
    run, summary = walk(tmp_path_factory, 20, 30.0, physics_dt=reference)
    default_run, default_summary = slow
    assert run.manifest.body.physics_dt == reference != default_run.manifest.body.physics_dt
    agreement = (run.arrays["swing"] == default_run.arrays["swing"]).mean(axis=0)
    assert agreement.min() > 0.98, agreement
    travel = run.arrays["body_pos"][-1] - run.arrays["body_pos"][0]
    default_travel = default_run.arrays["body_pos"][-1] - default_run.arrays["body_pos"][0]
    assert np.abs(travel[:2] - default_travel[:2]).max() < 0.03
    assert summary["gait"]["gait_class"] == default_summary["gait"]["gait_class"]


def test_faster_at_higher_velocity(fast, slow) -> None:
    assert fast[1]["body"]["mean_speed"] > 1.5 * slow[1]["body"]["mean_speed"]
    fast_period = np.mean([leg["period_mean"] for leg in fast[1]["gait"]["legs"].values()])
    slow_period = np.mean([leg["period_mean"] for leg in slow[1]["gait"]["legs"].values()])
    assert fast_period < slow_period


def test_start_and_stop(tmp_path_factory) -> None:
    """0 → 30 mV at 2 s → 0 at 17 s: it walks in between; after the stop, swings finish, all six
    feet end on the ground and the body comes to rest."""
    start, stop, end = 2.0, 17.0, 30.0
    run, _ = walk(tmp_path_factory, [(0, 0), (start, 30), (stop, 0)], end)
    a, t = run.arrays, run.t
    swing, x = a["swing"], a["body_pos"][:, 0]
    onsets = np.diff(swing.astype(int), axis=0) == 1
    assert not onsets[(t[1:] > 1.0) & (t[1:] <= start)].any(), "standing until the start"
    assert swing[(t > start) & (t < stop)].any(axis=0).all(), "every leg steps while walking"
    assert x[np.searchsorted(t, stop)] - x[np.searchsorted(t, start)] > 0.5
    settled = t > end - 3.0
    assert not swing[settled].any(), "legs in swing finish their swing"
    assert a["contact"][t > end - 1.0].all(), "all six legs end on the ground"
    assert np.ptp(x[settled]) < 0.002
    summary = analyze(run.path, t_start=start, quiet=True)
    assert summary["body"]["fell"] is False


def test_random_start_posture_through_the_cli(tmp_path) -> None:
    """``nwn run --posture random --seed K``: same seed, same bytes; another seed, another
    posture; the manifest records the drawn angles and every foot is loaded at the first tick."""
    nwn = str(Path(sys.executable).with_name("nwn"))
    runs = {}
    for name, seed in (("a", 3), ("a_again", 3), ("b", 4)):
        out = tmp_path / name
        proc = subprocess.run([nwn, "run", "--posture", "random", "--seed", str(seed), "--velocity", "30",
                               "--duration", "1", "--quiet", "--out", str(out)],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr
        manifest = json.loads((out / "manifest.json").read_text())
        assert manifest["body"]["posture"] == "random" and manifest["seed"] == seed
        runs[name] = (manifest["body"]["posture_angles"], (out / "trace.npz").read_bytes(), load_run(out))
    assert runs["a"][0] == runs["a_again"][0] and runs["a"][1] == runs["a_again"][1]
    assert runs["a"][0] != runs["b"][0]
    start = load_body_description().legs
    for angles, _, run in runs.values():
        assert run.arrays["contact"][0].all()
        assert set(angles) == set(start) and all(set(angles[leg]) == set(start[leg].joints) for leg in start)


def _fr_swing_onsets(tmp_path, bus: bool, reference_threshold: bool, duration: float = 16.0) -> tuple[int, float]:
    """Curve walking (45 mV) on Hector from ``start``: swing onsets of the inner front leg FR
    and the final heading. ``reference_threshold`` undoes curve.yaml's body compensation."""
    from nwn.run.experiments import experiment_path
    from nwn_dsl import compile_circuit
    from simulate.bodies import PyBulletHector
    from simulate.runner import Runner

    circuit = default_circuit()
    overlays = [str(experiment_path(circuit, "curve"))]
    if reference_threshold:
        reference = compile_circuit(circuit).graph.graph["instance_params"]
        legs = list(reference)
        row = ", ".join(f"{reference[leg]['curve_aepload']:g}" for leg in legs)
        undo = tmp_path / f"reference_threshold_{int(bus)}.yaml"
        undo.write_text(f"nwn: 1\noverlay: undo\ninstances:\n  params:\n    curve_aepload: [{row}]\n")
        overlays.append(str(undo))
    compiled = compile_circuit(circuit, overlays)
    with PyBulletHector(posture="start", bus_encoding=bus) as body:
        velocity = Schedule.parse(float(compiled.init[compiled.index("velocity")]))
        trace = Runner(compiled, body, {"velocity": velocity}).run(duration).trace
    legs = [str(leg) for leg in trace["legs"]]
    swing = trace["swing"][:, legs.index("FR")]
    return int(np.sum(swing[1:] & ~swing[:-1])), float(trace["body_rpy"][-1, 2])


def test_curve_inner_front_leg_steps_and_why(tmp_path) -> None:
    """docs/body.md, deviation 12: with float sensors and the reference's threshold (20 mV, the
    set point itself) FR makes its first swing and never ends it; the authors' 14-bit bus, or
    curve.yaml's one-count-lower threshold on our float body, let it step."""
    stalled, _ = _fr_swing_onsets(tmp_path, bus=False, reference_threshold=True)
    compensated, heading = _fr_swing_onsets(tmp_path, bus=False, reference_threshold=False)
    with_bus, _ = _fr_swing_onsets(tmp_path, bus=True, reference_threshold=True)
    assert stalled == 1
    assert compensated >= 2 and with_bus >= 2  # FR ends its first swing and steps again
    assert heading < -0.3  # turning right (clockwise), about 3 degrees per second
