"""Inverted backward rules, the ipsilateral swing sequence and the phase-locking time."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.convergence import convergence_time
from analysis.sequence import ipsilateral_chains, ipsilateral_sequence, sequence_fractions
from analysis.topology import Topology
from nwn_dsl import compile_circuit

REPO = Path(__file__).resolve().parents[1]
CIRCUIT = REPO / "circuits" / "neurowalknet" / "hexapod.yaml"
BACKWARD = CIRCUIT.parent / "experiments" / "backward.yaml"
INVERTED = CIRCUIT.parent / "hypotheses" / "backward_inverted_rules.yaml"
WALK_SMALL = REPO / "tests" / "data" / "walk_small"


def _injections(compiled, prefix: str) -> dict[str, float]:
    return {name: float(g) for name, g in zip(compiled.inj_names, compiled.inj_gain, strict=True)
            if name.split(":")[0] == prefix}


def test_inverted_rules_run_from_anterior_to_posterior_in_backward_mode_only():
    backward = compile_circuit(CIRCUIT, [BACKWARD, INVERTED], {"R1a_inv": 1.0})
    relations = _injections(backward, "rule1a_inv")
    # every sender is the anterior member of an ipsilateral pair, every receiver the posterior one
    original = {n.split(": ")[1] for n in _injections(backward, "rule1a")}
    inverted = {n.split(": ")[1] for n in relations}
    swapped = {f"{b.split('.')[0]}.rule1a.out -> {a.split('.')[0]}.coord.stance_in"
               for a, b in (s.split(".rule1a.out -> ") for s in original)}
    assert inverted == swapped and len(inverted) == 4
    assert set(relations.values()) == {1.0}
    assert set(_injections(backward, "rule2i_inv").values()) == {3.0}
    forward = compile_circuit(CIRCUIT, [INVERTED], {"R1a_inv": 1.0})
    for rule in ("rule1a_inv", "rule1b_inv", "rule2i_inv"):
        assert set(_injections(forward, rule).values()) == {0.0}


def _onsets(period: float, offsets: list[float], n: int = 8) -> list[np.ndarray]:
    return [np.arange(n) * period + off for off in offsets]


@pytest.mark.parametrize(("offsets", "expected"), [
    ([0.0, 0.3, 0.6], "along"),          # hind, middle, front: a wave running forward
    ([0.0, 0.6, 0.3], "against"),          # hind, front, middle = front, middle, hind
    ([0.0, 0.5, 0.0], "undecided"),        # tripod: front and hind together
])
def test_sequence_fractions_of_synthetic_waves(offsets, expected):
    fractions = sequence_fractions(_onsets(1.0, offsets))
    assert fractions["n_cycles"] == 7
    assert fractions[expected] == 1.0
    assert sum(fractions[k] for k in ("along", "against", "undecided")) == pytest.approx(1.0)


def test_ipsilateral_sequence_per_chain_of_the_topology():
    legs = ["FL", "FR", "ML", "MR", "HL", "HR"]
    topology = Topology(tuple(legs), {leg: "left" if leg.endswith("L") else "right" for leg in legs},
                        {leg: {"F": "front", "M": "middle", "H": "hind"}[leg[0]] for leg in legs},
                        ("left", "right"), ("front", "middle", "hind"))
    chains = ipsilateral_chains(topology)
    assert chains == [["HL", "ML", "FL"], ["HR", "MR", "FR"]]
    by_leg = {"HL": 0.0, "ML": 0.3, "FL": 0.6, "HR": 0.0, "MR": 0.6, "FR": 0.3}
    result = ipsilateral_sequence(_onsets(1.0, [by_leg[leg] for leg in legs]), legs, chains)
    assert result["HL>ML>FL"]["dominant"] == "HL>ML>FL"
    assert result["HR>MR>FR"]["dominant"] == "FR>MR>HR"
    assert result["HR>MR>FR"]["FR>MR>HR"] == 1.0


def test_convergence_time_finds_when_the_phases_lock():
    dt = 0.01
    t = np.arange(0, 40, dt)
    period, swing_len = 1.0, 0.25
    lag = np.where(t < 12.0, 0.25, 0.5)          # the second leg locks to anti-phase at 12 s
    swing = np.stack([(t % period) < swing_len, ((t - lag * period) % period) < swing_len], axis=1)
    result = convergence_time(swing, t, ["A", "B"], "A")
    assert result["final_phase"]["B"] == pytest.approx(0.5, abs=0.02)
    assert 11.0 <= result["time"] <= 12.0
    drifting = np.stack([(t % 1.0) < swing_len, (t % 1.07) < swing_len], axis=1)
    assert convergence_time(drifting, t, ["A", "B"], "A")["time"] is None


def test_analyze_reports_the_sequence(tmp_path):
    run = tmp_path / "walk"
    shutil.copytree(WALK_SMALL, run)
    proc = subprocess.run([sys.executable, "-m", "nwn", "analyze", str(run)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "ipsilateral sequence HL>ML>FL" in proc.stdout and "FR>MR>HR" in proc.stdout
    gait = json.loads((run / "summary.json").read_text())["gait"]
    seq = gait["ipsilateral_sequence"]
    assert set(seq) == {"HL>ML>FL", "HR>MR>FR"}
    for entry in seq.values():
        forward, reverse = ">".join(entry["chain"]), ">".join(reversed(entry["chain"]))
        fractions = [entry[forward], entry[reverse], entry["undecided"]]
        if entry["n_cycles"]:
            assert sum(fractions) == pytest.approx(1.0)
        else:  # too short a run for a complete cycle: no fraction, and no claim
            assert fractions == [None, None, None] and entry["dominant"] is None
