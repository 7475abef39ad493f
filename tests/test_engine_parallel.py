"""The threaded batch engine gives exactly what one engine with the whole batch gives."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from nwn.bench.engine import SyntheticShape, write_synthetic_circuit
from nwn_dsl import compile_circuit
from simulate import Engine, ParallelEngine
from simulate.parallel import split_batch


def test_split_batch_covers_every_copy_once():
    for batch in (1, 5, 16, 33, 64):
        for groups in (1, 2, 3, 7, 100):
            ranges = split_batch(batch, groups)
            assert ranges[0][0] == 0 and ranges[-1][1] == batch
            assert all(a[1] == b[0] and a[0] < a[1] for a, b in zip(ranges, ranges[1:]))


@pytest.mark.parametrize("threads, group_size", [(2, 4), (3, 5), (2, 32)])
def test_parallel_equals_single_engine(tmp_path: Path, threads: int, group_size: int):
    circuit = compile_circuit(write_synthetic_circuit(tmp_path, SyntheticShape(units=300, synapses=400,
                                                                               conditions=24, bandpass=12,
                                                                               injections=14)))
    batch = 11
    single, parallel = Engine(circuit, batch=batch), ParallelEngine(circuit, batch, threads, group_size)
    start = np.linspace(0, 40, batch)
    for engine in (single, parallel):
        engine.set_value("L2.u30", start)
    names = ["L1.u0", "R3.u31", "L2.u30"]
    out_a, rec_a = single.run(30, record=names, every="step")
    out_b, rec_b = parallel.run(30, record=names, every="step")
    parallel.close()
    assert np.array_equal(out_a, out_b)
    assert np.array_equal(rec_a.values, rec_b.values)
    assert np.array_equal(single.v, parallel.v)
    assert single.step_count == parallel.step_count == 30 * circuit.steps_per_tick
    assert len({tuple(row) for row in single.v}) > 1  # the copies really differ


def _excite_injection_sources(engine) -> None:
    for name in ("L1.u0", "L2.u0"):  # band-pass sources of injections: otherwise silent at the start
        engine.set_value(name, 20.0)


def test_copies_of_different_parameters_equal_their_own_engines(tmp_path: Path):
    """``copies=``: each copy runs with its own compilation's per-copy numbers (here injection gains)."""
    path = write_synthetic_circuit(tmp_path, SyntheticShape(units=300, synapses=400, conditions=24, bandpass=12,
                                                            injections=14))
    copies = [compile_circuit(path, params={"gain": g}) for g in (0.5, 0.9, 0.2, 1.3, 0.5)]
    names = ["L1.u1", "R3.u31", "L2.u30"]  # L1.u1: an injection target
    batched = Engine(copies[0], batch=len(copies), copies=copies)
    parallel = ParallelEngine(copies[0], len(copies), threads=2, group_size=2, copies=copies)
    for engine in (batched, parallel):
        _excite_injection_sources(engine)
    out_a, rec_a = batched.run(30, record=names, every="step")
    out_b, rec_b = parallel.run(30, record=names, every="step")
    parallel.close()
    assert np.array_equal(out_a, out_b) and np.array_equal(rec_a.values, rec_b.values)
    for k, circuit in enumerate(copies):
        alone = Engine(circuit)
        _excite_injection_sources(alone)
        out, rec = alone.run(30, record=names, every="step")
        assert np.array_equal(out[:, 0], out_a[:, k]) and np.array_equal(rec.values[:, 0], rec_a.values[:, k])
    assert np.array_equal(rec_a.values[:, 0], rec_a.values[:, 4])  # same gain, same trace
    assert not np.array_equal(rec_a.values[:, 0], rec_a.values[:, 1])
