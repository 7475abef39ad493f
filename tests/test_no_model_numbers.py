"""Knowledge is data: no neuroWalknet number appears as a literal in the Python packages.

The model's numbers are taken from the compiled circuit itself (parameters, membrane
constants, bounds, band-pass leaks, initial values and currents, synaptic weights,
injection gains, dynamics). Numbers with three or more significant digits are searched in
every package; numbers with two (4.5, 43, 0.93, ...) are common in plotting and layout
code, so they are searched in the modules that define and run the dynamics (the language's
semantics and checks, the bytecode, every engine module), where no such number has any
business. Every listed module must exist, so a renamed one cannot drop out of the search, and
the search is shown to find a known-bad snippet.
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


#: Modules (and folders, ending in ``/``) that define or run the dynamics.
DYNAMICS_MODULES = ("nwn_dsl/expr.py", "nwn_dsl/model.py", "nwn_dsl/checks/", "nwn_dsl/graph.py",
                    "nwn_dsl/compiler.py", "nwn_dsl/schema.py", "nwn_dsl/opcodes.py", "nwn_dsl/bytecode.py",
                    "nwn_dsl/kinds.py", "nwn_dsl/statements.py", "simulate/engine.py", "simulate/kernels.py",
                    "simulate/dispatch.py", "simulate/simd.py", "simulate/lowering.py", "simulate/codegen.py",
                    "simulate/parallel.py", "simulate/batch_runner.py", "simulate/naive.py", "simulate/runner.py",
                    "simulate/bodies/frozen.py", "simulate/bodies/replay.py")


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


def literals(paths: list[Path]) -> dict[float, list[str]]:
    """Every int and float literal of the files: magnitude -> ``path:line`` (relative to the repository)."""
    found: dict[float, list[str]] = {}
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and type(node.value) in (int, float):
                where = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
                found.setdefault(abs(float(node.value)), []).append(f"{where}:{node.lineno}")
    return found


def python_literals(package: str) -> dict[float, list[str]]:
    return literals(sorted((ROOT / package).rglob("*.py")))


def dynamics_files() -> list[Path]:
    paths = []
    for entry in DYNAMICS_MODULES:
        paths += sorted((ROOT / entry).rglob("*.py")) if entry.endswith("/") else [ROOT / entry]
    return paths


def model_numbers_in(found: dict[float, list[str]], numbers: set[float]) -> dict[float, list[str]]:
    return {v: locs for v, locs in found.items() if v in numbers}


def test_the_model_numbers_are_found():
    numbers = model_numbers()
    for value in (4.5, 3.5, 43.0, 0.0013392, 0.0015 * 0.45):  # C_m, forward/backward C_m, middle AEP, gains
        assert any(np.isclose(value, n, rtol=1e-12) for n in numbers), value
    assert not _distinctive(0.5) and not _distinctive(10) and _distinctive(4.5) and _distinctive(0.0013392, 3)


@pytest.mark.parametrize("package", PACKAGES)
def test_no_precise_model_number_in_python(package):
    numbers = {v for v in model_numbers() if _digits(v) >= 3}
    hits = model_numbers_in(python_literals(package), numbers)
    assert not hits, f"neuroWalknet numbers in Python (they belong in circuits/): {hits}"


def test_no_model_number_in_the_dynamics_code():
    hits = model_numbers_in(literals(dynamics_files()), model_numbers())
    assert not hits, f"neuroWalknet numbers in the dynamics code (they belong in circuits/): {hits}"


def test_every_dynamics_module_is_searched():
    missing = [entry for entry in DYNAMICS_MODULES if not (ROOT / entry).exists()]
    assert not missing, f"listed but absent (renamed? list the new path): {missing}"
    assert any(path.parent.name == "checks" for path in dynamics_files())


def test_the_search_finds_a_model_number_in_code(tmp_path):
    numbers = model_numbers()
    precise = min(v for v in numbers if _digits(v) >= 3)
    bad = tmp_path / "bad.py"
    bad.write_text(f"GAIN = {precise!r}\n\n\ndef membrane(x):\n    return x / -4.5 + 43 * GAIN\n", encoding="utf-8")
    found = literals([bad])
    assert set(model_numbers_in(found, {v for v in numbers if _digits(v) >= 3})) == {precise}
    assert set(model_numbers_in(found, numbers)) == {precise, 4.5, 43.0}
    assert found[4.5] == [f"{bad}:5"]
