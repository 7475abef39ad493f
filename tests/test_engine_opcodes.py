"""One opcode table: every engine computes each operation as the table's template says.

The table (:mod:`nwn_dsl.opcodes`) is checked for consistency; each lowered operation is run by
the compiled interpreter, one copy and a vector tile, on awkward numbers (signed zeros,
subnormals, infinities, NaN) and compared with the table's numpy meaning; the reference engine
runs with numba made unimportable.
"""

from __future__ import annotations

import itertools
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from nwn_testing import assert_bitwise_equal, write_rich

from nwn_dsl import compile_circuit
from nwn_dsl import opcodes as op

ROOT = Path(__file__).resolve().parents[1]
#: Numbers where IEEE operations differ in sign, rounding or NaN handling.
AWKWARD = [0.0, -0.0, 1.0, -1.5, 3.0, 0.1, 5e-324, -2.5e-310, 1e308, -1e308, np.inf, -np.inf, np.nan]


# ----------------------------------------------------------------------------- the table


def test_opcodes_and_spellings_are_unique():
    codes = [o.code for o in op.OPERATIONS]
    assert len(set(codes)) == len(codes)
    for form in ("name", "prefix", "infix", "call", "store"):
        spellings = [o.spelling for o in op.OPERATIONS if o.form == form]
        assert len(set(spellings)) == len(spellings), form


@pytest.mark.parametrize("operation", op.OPERATIONS, ids=lambda o: o.name)
def test_each_template_reads_exactly_its_operands(operation):
    reads = [p for p in operation.placeholders() if p != "d"]
    if operation.is_store:
        assert len(reads) == operation.arity and "b" not in reads  # b is the mask
    else:
        assert sorted(reads) == list(op.OPERANDS[:operation.arity]) and "d" not in operation.placeholders()


def test_the_language_spells_every_operation_but_the_lowered_copy():
    from nwn_dsl import expr as ex

    calls = op.by_spelling("call")
    assert set(calls) | {"iapp"} == set(ex.FUNCTIONS)
    assert ex.FUNCTIONS["min"] == (2, ex.MAX_ARGUMENTS) and ex.FUNCTIONS["clip"] == (3, 3)
    unspelled = [o.name for o in op.OPERATIONS if o.spelling is None]
    assert unspelled == ["COPY"]


@pytest.mark.parametrize("operation", [o for o in op.OPERATIONS if o.form != "store"], ids=lambda o: o.name)
def test_folding_and_numpy_evaluation_agree(operation):
    """Python floats (folding) and numpy give the same bits for every operation."""
    if operation.arity == 0:
        cases = [((), {"step": 7, "dt": 0.001})]
    else:
        cases = [(args, {}) for args in itertools.product(AWKWARD, repeat=operation.arity)]
    python, numpy = op.python_function(operation.code), op.numpy_function(operation.code)
    for args, keywords in cases:
        try:
            expected = python(*args, **keywords)
        except ZeroDivisionError:
            continue  # folding reports a constant division by zero as an error
        with np.errstate(all="ignore"):
            got = numpy(*(np.float64(x) for x in args), **keywords)
        assert_same(np.float64(got), np.float64(expected), f"{operation.name}{args}")


def assert_same(got, expected, what: str) -> None:
    """Equal bits (so signed zeros count), or both NaN."""
    got, expected = np.asarray(got, dtype=np.float64), np.asarray(expected, dtype=np.float64)
    same = (got.view(np.uint64) == expected.view(np.uint64)) | (np.isnan(got) & np.isnan(expected))
    assert same.all(), f"{what}: {got[~same][:5]} != {expected[~same][:5]}"


def test_no_engine_dispatches_on_ranges_of_opcode_numbers():
    for name in ("simulate/kernels.py", "simulate/lowering.py", "simulate/codegen.py", "simulate/dispatch.py",
                 "simulate/naive.py", "nwn_dsl/bytecode.py"):
        source = (ROOT / name).read_text(encoding="utf-8")
        assert not re.search(r"\bop\w*\s*[<>]=?\s*(\d|bc\.|opcodes\.)", source), name


# ----------------------------------------------------------------------------- the compiled interpreter


def test_tiles_compute_every_operation_on_vectors_but_sine_and_cosine():
    from simulate.dispatch import lowered_operations, vector_expression

    scalar_only = [o.name for o in lowered_operations()
                   if vector_expression(op.masked(o) if o.is_store else o.template, lambda s: "v" + s) is None]
    assert scalar_only == ["SIN", "COS"]


def _run_one_instruction(code: int, operands: dict[str, np.ndarray], width: int, masked: bool,
                         step: int = 7, dt: float = 0.001) -> np.ndarray:
    """Run one lowered instruction over ``lanes`` lanes of ``width`` copies; returns slot 0 of each."""
    from simulate import kernels
    from simulate.simd import width_token

    items = ["d", "a", "b", "c"]
    lanes = len(operands["d"]) // width
    mem = np.concatenate([operands[s] for s in items]).astype(np.float64)
    addr = np.array([(k * lanes + lane) * width for k in range(4) for lane in range(lanes)], dtype=np.int32)
    if op.BY_CODE[code].is_store and not masked:
        addr[2 * lanes:3 * lanes] = -1
    program = kernels.Program(np.array([code], dtype=np.int64), np.array([lanes], dtype=np.int64),
                              np.zeros(1, dtype=np.int64), addr, np.array([0, 1], dtype=np.int64))
    kernels.execute(program, mem, 0, 1, 0, width_token(width), step, dt)
    return mem[:lanes * width]


@pytest.mark.parametrize("width", [1, 4])
@pytest.mark.parametrize("operation", [o for o in op.OPERATIONS if o.lowered_as is None], ids=lambda o: o.name)
def test_the_interpreter_computes_the_tables_meaning(operation, width):
    """Scalar lanes and vector tiles, with and without a store's mask, bit for bit against numpy."""
    reads = operation.placeholders()  # every combination of awkward numbers in the slots it reads
    combos = np.array(list(itertools.product(AWKWARD, repeat=len(reads))), dtype=np.float64)
    combos = combos.reshape(len(AWKWARD) ** len(reads), len(reads))
    rng = np.random.default_rng(operation.code)
    n = len(combos) + (-len(combos)) % width
    columns = {s: rng.choice(AWKWARD, size=n) for s in "dabc"}
    for k, s in enumerate(reads):
        columns[s][:len(combos)] = combos[:, k]
    for masked in ([False, True] if operation.is_store else [False]):
        if masked:
            columns["b"] = rng.choice([0.0, 1.0, -0.0, np.nan], size=n)
        got = _run_one_instruction(operation.code, {s: v.copy() for s, v in columns.items()}, width, masked)
        with np.errstate(all="ignore"):
            value = op.numpy_function(operation.code)(columns["a"], columns["b"], columns["c"], d=columns["d"],
                                                      step=7, dt=0.001)
        expected = np.where(columns["b"] != 0.0, value, columns["d"]) if masked else value
        assert_same(got, np.broadcast_to(expected, got.shape), f"{operation.name} width {width} masked {masked}")


# ----------------------------------------------------------------------------- the reference engine

_NAIVE_WITHOUT_NUMBA = """
import json, sys
sys.modules["numba"] = None  # any import of numba now fails
from nwn_dsl import compile_circuit
from simulate.naive import NaiveEngine

circuit = compile_circuit(sys.argv[1], [sys.argv[2]])
engine = NaiveEngine(circuit)
print(json.dumps([engine.tick().tolist() for _ in range(5)] + [engine.v.tolist()]))
"""


def test_the_naive_engine_needs_no_numba(tmp_path):
    path = write_rich(tmp_path)
    proc = subprocess.run([sys.executable, "-c", _NAIVE_WITHOUT_NUMBA, str(path), str(tmp_path / "o.yaml")],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    *outputs, state = json.loads(proc.stdout)
    from simulate import Engine

    engine = Engine(compile_circuit(path, [tmp_path / "o.yaml"]), specialise=False)
    for t, out in enumerate(outputs):
        assert_bitwise_equal(engine.tick()[0], np.array(out), f"outputs of tick {t}")
    assert_bitwise_equal(engine.v[0], np.array(state), "state after 5 ticks")
