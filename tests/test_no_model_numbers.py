"""Knowledge is data: no neuroWalknet number appears as a literal in the Python packages.

The model's numbers are taken from the compiled circuit itself (parameters, membrane
constants, bounds, band-pass leaks, initial values and currents, synaptic weights,
injection gains, dynamics). Numbers with three or more significant digits are searched in
every package; numbers with two (4.5, 43, 0.93, ...) are common in plotting and layout
code, so they are searched in the modules that define and run the dynamics, where no
such number has any business.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from nwn_dsl import compile_circuit

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("nwn_dsl", "simulate", "analysis", "nwn")
CIRCUIT = ROOT / "circuits" / "neurowalknet" / "hexapod.yaml"


DYNAMICS_MODULES = ("nwn_dsl/expr.py", "nwn_dsl/model.py", "nwn_dsl/checks.py", "nwn_dsl/graph.py",
                    "nwn_dsl/compiler.py", "nwn_dsl/schema.py", "simulate/engine.py", "simulate/kernels.py",
                    "simulate/naive.py", "simulate/runner.py", "simulate/bodies/frozen.py", "simulate/bodies/replay.py")


def _digits(value: float) -> int:
    return len(f"{abs(float(value)):.10e}".split("e")[0].replace(".", "").rstrip("0"))


def _distinctive(value: float, min_digits: int = 2) -> bool:
    value = abs(float(value))
    if value == 0 or not np.isfinite(value) or (value == int(value) and value >= 100):
        return False
    return _digits(value) >= min_digits


def model_numbers() -> set[float]:
    c = compile_circuit(CIRCUIT)
    arrays = [c.cm, c.init, c.vmax, c.iapp_init, c.bandpass_rise, c.bandpass_fall, c.we.data, c.wi.data,
              c.inj_gain, np.array(list(c.params.values()), dtype=float)]
    for params in c.graph.graph["instance_params"].values():
        arrays.append(np.array(list(params.values()), dtype=float))
    dyn = c.dynamics
    arrays.append(np.array([dyn["cm"], *dyn["range"], *dyn["output_range"], dyn["input_cap"]], dtype=float))
    return {abs(float(v)) for arr in arrays for v in np.ravel(arr) if _distinctive(v)}


def python_literals(package: str) -> dict[float, list[str]]:
    found: dict[float, list[str]] = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and type(node.value) in (int, float):
                found.setdefault(abs(float(node.value)), []).append(f"{path.relative_to(ROOT)}:{node.lineno}")
    return found


def test_the_model_numbers_are_found():
    numbers = model_numbers()
    for value in (4.5, 3.5, 43.0, 0.0013392, 0.0015 * 0.45):  # C_m, forward/backward C_m, middle AEP, gains
        assert any(np.isclose(value, n, rtol=1e-12) for n in numbers), value
    assert not _distinctive(0.5) and not _distinctive(10) and _distinctive(4.5) and _distinctive(0.0013392, 3)


@pytest.mark.parametrize("package", PACKAGES)
def test_no_precise_model_number_in_python(package):
    numbers = {v for v in model_numbers() if _digits(v) >= 3}
    hits = {v: locs for v, locs in python_literals(package).items() if v in numbers}
    assert not hits, f"neuroWalknet numbers in Python (they belong in circuits/): {hits}"


def test_no_model_number_in_the_dynamics_code():
    numbers = model_numbers()
    hits = {}
    for package in PACKAGES:
        for v, locs in python_literals(package).items():
            inside = [loc for loc in locs if loc.split(":")[0] in DYNAMICS_MODULES]
            if v in numbers and inside:
                hits[v] = inside
    assert not hits, f"neuroWalknet numbers in the dynamics code (they belong in circuits/): {hits}"
