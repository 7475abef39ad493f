"""Run-time faults are located: extreme parameter values never crash a run or leave a run
directory that looks complete (issue: bad input at scale)."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from analysis.run_dir import RunDirectoryError, load_run
from nwn.run.experiments import experiment_path
from nwn.run.settings import default_circuit
from nwn_dsl import compile_circuit
from simulate.bodies.frozen import FrozenBody
from simulate.runner import NonFiniteState, Runner

REPO = Path(__file__).resolve().parents[1]
EXTREMES = (1e308, -1e308, 0.0, 5e-324)


def _outcome(compiled, duration: float = 2.0) -> str:
    """Run ``compiled`` on the frozen body: "finished", or "stopped" with a located message."""
    with FrozenBody(posture="default") as body:
        try:
            Runner(compiled, body, {"velocity": 30.0}).run(duration)
        except NonFiniteState as exc:
            assert exc.unit in compiled.names and 0 < exc.t <= duration
            assert exc.declared_at and ".yaml:" in exc.declared_at, exc.declared_at
            assert f"'{exc.unit}'" in str(exc) and "at t = " in str(exc)
            return "stopped"
    return "finished"


def outcomes(params: list[str], values_of) -> dict[tuple[str, float], str]:
    """Run each parameter at each of ``values_of(index)`` for 2 s; the outcome of every run."""
    circuit = default_circuit()
    overlay = experiment_path(circuit, "knebel_all")
    found = {}
    for i, name in enumerate(params):
        for value in values_of(i):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # overflow while folding 1e308 * 2
                compiled = compile_circuit(circuit, [overlay], {name: value})
            found[(name, value)] = _outcome(compiled)
    return found


def global_params() -> list[str]:
    circuit = default_circuit()
    return sorted(compile_circuit(circuit, [experiment_path(circuit, "knebel_all")]).params)


def test_every_global_parameter_at_an_extreme_value_finishes_or_stops_located() -> None:
    """Each global parameter at one of 1e308, -1e308, 0 and a denormal in turn, 2 s open loop.

    ``studies/extreme_params.py`` runs every parameter at every value, on either body.
    """
    params = global_params()
    found = outcomes(params, lambda i: [EXTREMES[i % len(EXTREMES)]])
    assert len(found) == len(params) and set(found.values()) <= {"finished", "stopped"}
    assert "stopped" in found.values() and "finished" in found.values()


def test_a_non_finite_run_exits_2_naming_unit_time_and_parameters(tmp_path) -> None:
    stopped = None
    for name in ("R3i", "R2i", "ampl", "R1a"):
        out = tmp_path / name
        proc = subprocess.run([sys.executable, "-m", "nwn", "run", "--experiment", "knebel_all", "--duration", "2",
                               "--set", f"{name}=1e308", "--out", str(out), "--quiet"],
                              capture_output=True, text=True, cwd=REPO, timeout=300)
        assert proc.returncode in (0, 2) and "Traceback" not in proc.stderr, proc.stderr
        if proc.returncode == 2:
            stopped = (name, proc.stderr, out)
            break
    assert stopped is not None, "no global parameter at 1e308 made the state non-finite"
    name, stderr, out = stopped
    assert "non-finite state of unit" in stderr and f"{name}=1e+308" in stderr and "marked incomplete" in stderr
    assert (out / "INCOMPLETE").exists() and not (out / "summary.json").exists()
    assert json.loads((out / "manifest.json").read_text())["completed"] is False
    with pytest.raises(RunDirectoryError, match="did not finish"):
        load_run(out)
