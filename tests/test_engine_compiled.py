"""Compiled arrays, batches, determinism, and the fast engine against the naive reference."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from nwn_testing import assert_bitwise_equal, compile_module, run_fast, run_naive, write_rich

from nwn_dsl import compile_circuit
from simulate import Engine
from simulate.naive import NaiveEngine

REPO = Path(__file__).resolve().parents[1]
HEXAPOD = REPO / "circuits" / "neurowalknet" / "hexapod.yaml"
EXPERIMENTS = HEXAPOD.parent / "experiments"


def test_compiled_matrices_equal_a_hand_written_circuit(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a}
          - {name: a.inh, twin_of: a, sign: inhibitory}
          - {name: b}
          - {name: c}
          - {name: d}
          - {name: e, kind: input}
        synapses:
          e -> a: 1.5
          a -> b: 2
          c -> b: 0.5
          a.inh -| c: 3
          b -> d: e * 2
          d -| a: 1
        conditions:
          - {name: boost, phase: pre, when: e > 1, scale: {d -| a: 4}}
        """)
    assert c.names == ["A.a", "A.a.inh", "A.b", "A.c", "A.d", "A.e"]
    a, ai, b, cc, d, e = range(6)
    we = np.zeros((6, 6))
    we[a, e] = 1.5
    we[ai, e] = 1.5  # the twin gets the inputs of its original
    we[b, a] = 2.0
    we[b, cc] = 0.5
    wi = np.zeros((6, 6))
    wi[cc, ai] = 3.0
    assert c.we.toarray().tolist() == we.tolist()
    assert c.wi.toarray().tolist() == wi.tolist()
    # the modulated synapse and the scaled one (with its twin copy) are per-step weights
    assert sorted(c.dyn_names) == sorted(["A.b -> A.d", "A.d -| A.a", "A.d -| A.a.inh"])
    assert sorted(zip(c.dyn_pre.tolist(), c.dyn_post.tolist())) == sorted([(b, d), (d, a), (d, ai)])
    assert c.kind.tolist()[e] != c.kind.tolist()[a]
    assert c.input_units.tolist() == [e]


def test_compiled_unit_arrays(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, init: 2, cm: 5, max: 7, ref: 11}
          - {name: y, kind: bandpass, bandpass: {rise: 0.25, fall: 0.5}}
          - {name: k, kind: constant, init: 3}
        """, dynamics="{cm: 4}")
    assert c.init.tolist() == [2.0, 0.0, 3.0]
    assert c.cm.tolist()[:2] == [5.0, 4.0]
    assert c.vmax.tolist()[:2] == [7.0, np.inf]
    assert c.unit_ref.tolist() == [11, -1, -1]
    assert c.bandpass_units.tolist() == [1]
    assert (c.bandpass_rise.tolist(), c.bandpass_fall.tolist()) == ([0.25], [0.5])
    assert c.dynamic_units.tolist() == [0, 1]


def test_the_content_hash_is_stable_and_changes_with_the_dynamics(tmp_path):
    path = write_rich(tmp_path)
    assert compile_circuit(path).content_hash() == compile_circuit(path).content_hash()
    assert compile_circuit(path).content_hash() != compile_circuit(path, [tmp_path / "o.yaml"]).content_hash()


def test_the_content_hash_changes_with_a_constant_current(tmp_path):
    """A constant ``iapp:`` is folded into the initial currents, not into a program: the hash must see it."""
    hashes = []
    for current in (1.5, 2.5):
        folder = tmp_path / str(current)
        folder.mkdir()
        c = compile_module(folder, f"""
            units:
              - {{name: x, iapp: {current}}}
            """)
        assert c.iapp_init.tolist() == [current]
        hashes.append(c.content_hash())
    assert hashes[0] != hashes[1]


def _rich_inputs(c, n_ticks: int, batch: int = 1, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 60.0, size=(n_ticks, batch, len(c.input_units)))


@pytest.mark.parametrize("with_overlay", [False, True])
def test_fast_engine_equals_the_naive_engine_on_the_rich_circuit(tmp_path, with_overlay):
    path = write_rich(tmp_path)
    c = compile_circuit(path, [tmp_path / "o.yaml"] if with_overlay else [])
    inputs = _rich_inputs(c, 60)
    fast, fast_out = run_fast(c, 60, inputs)
    naive, naive_out = run_naive(c, 60, inputs)
    assert_bitwise_equal(fast, naive, "states")
    assert_bitwise_equal(fast_out, naive_out, "outputs")
    assert np.ptp(fast, axis=0).max() > 1.0  # the circuit really moves


def test_a_batch_of_copies_equals_single_runs(tmp_path):
    c = compile_circuit(write_rich(tmp_path))
    batch, n_ticks = 4, 40
    inputs = _rich_inputs(c, n_ticks, batch, seed=3)
    starts = np.array([c.init + 0.7 * k for k in range(batch)])
    engine = Engine(c, batch=batch)
    engine.v[:] = starts
    out, rec = engine.run(n_ticks, inputs=inputs, record=list(c.names), every="step")
    for k in range(batch):
        single = Engine(c, batch=1)
        single.v[0] = starts[k]
        s_out, s_rec = single.run(n_ticks, inputs=inputs[:, k:k + 1], record=list(c.names), every="step")
        assert_bitwise_equal(rec.values[:, k], s_rec.values[:, 0], f"copy {k} states")
        assert_bitwise_equal(out[:, k], s_out[:, 0], f"copy {k} outputs")
    assert not np.array_equal(rec.values[:, 0], rec.values[:, 1])  # the copies really differ


def test_two_runs_are_bitwise_equal_and_reset_restarts(tmp_path):
    c = compile_circuit(write_rich(tmp_path), [tmp_path / "o.yaml"])
    inputs = _rich_inputs(c, 30, 2)
    first = Engine(c, batch=2).run(30, inputs=inputs, record=list(c.names), every="step")
    engine = Engine(c, batch=2)
    second = engine.run(30, inputs=inputs, record=list(c.names), every="step")
    engine.reset()
    third = engine.run(30, inputs=inputs, record=list(c.names), every="step")
    for other in (second, third):
        assert_bitwise_equal(first[0], other[0], "outputs")
        assert_bitwise_equal(first[1].values, other[1].values, "states")


def test_ticks_one_at_a_time_equal_one_long_run(tmp_path):
    c = compile_circuit(write_rich(tmp_path))
    inputs = _rich_inputs(c, 20)
    long_out, _ = Engine(c).run(20, inputs=inputs)
    engine = Engine(c)
    ticks = np.array([engine.tick(inputs[t]) for t in range(20)])
    assert_bitwise_equal(long_out, ticks, "outputs")


# ----------------------------------------------------------------------------- the neuroWalknet hexapod


def _hexapod_inputs(c, n_ticks: int, velocity: float = 30.0) -> np.ndarray:
    """Slowly varying sensor values around the initial ones (no body needed for engine agreement)."""
    base = c.init[c.input_units]
    t = np.arange(n_ticks)[:, None]
    phase = np.arange(len(base))[None, :]
    values = base[None, :] + 10.0 * np.sin(0.05 * t + phase)
    values[:, [i for i, n in enumerate(c.input_names) if n == "velocity"]] = velocity
    return values[:, None, :]


def _sync(naive: NaiveEngine, engine: Engine, c) -> None:
    """Copy the complete state of a single-copy fast engine into the naive one."""
    naive.v = engine.v[0].copy()
    naive.iapp = engine.iapp[0].copy()
    naive.aux[:] = 0.0
    naive.out[:] = 0.0
    naive.aux[c.bandpass_units] = engine._aux
    naive.out[c.bandpass_units] = engine._bout
    naive.step_count = engine.step_count


@pytest.fixture(scope="module", params=[[], ["backward.yaml"], ["knebel_all.yaml"]],
                ids=["forward", "backward", "knebel_all"])
def hexapod(request):
    return compile_circuit(HEXAPOD, [EXPERIMENTS / o for o in request.param])


def test_hexapod_fast_engine_equals_the_naive_engine(hexapod):
    """200 ticks of the fast engine; the naive engine runs the first ticks from the start and one tick
    from each of several synchronisation points along the whole run (it is ~1000x slower)."""
    c = hexapod
    n_ticks = 200
    inputs = _hexapod_inputs(c, n_ticks)
    engine = Engine(c)
    states, outputs, snapshots = [], [], {}
    sync_points = {40, 80, 120, 160, 198}
    for t in range(n_ticks):
        if t in sync_points:
            naive = NaiveEngine(c)
            _sync(naive, engine, c)
            snapshots[t] = naive
        outputs.append(engine.tick(inputs[t])[0].copy())
        states.append(engine.v[0].copy())
    assert np.ptp(np.array(states), axis=0).max() > 1.0
    naive = NaiveEngine(c)
    for t in range(4):
        out = naive.tick(inputs[t, 0])
        assert_bitwise_equal(naive.v, states[t], f"state after tick {t}")
        assert_bitwise_equal(out, outputs[t], f"outputs of tick {t}")
    for t, naive in sorted(snapshots.items()):
        out = naive.tick(inputs[t, 0])
        assert_bitwise_equal(naive.v, states[t], f"state after tick {t}")
        assert_bitwise_equal(out, outputs[t], f"outputs of tick {t}")


def test_hexapod_batch_with_different_velocities_equals_single_runs():
    c = compile_circuit(HEXAPOD)
    velocities = [10.0, 30.0, 50.0]
    n_ticks = 60
    inputs = np.concatenate([_hexapod_inputs(c, n_ticks, v) for v in velocities], axis=1)
    record = [n for n in c.names if n.startswith("FL.")][:50] + ["velocity"]
    out, rec = Engine(c, batch=3).run(n_ticks, inputs=inputs, record=record)
    for k in range(3):
        s_out, s_rec = Engine(c).run(n_ticks, inputs=inputs[:, k:k + 1], record=record)
        assert_bitwise_equal(out[:, k], s_out[:, 0], f"copy {k} outputs")
        assert_bitwise_equal(rec.values[:, k], s_rec.values[:, 0], f"copy {k} states")
    assert not np.array_equal(out[:, 0], out[:, 2])


def test_a_tile_divides_where_the_capacitance_has_no_exact_inverse(tmp_path):
    path = write_rich(tmp_path)
    path.write_text(path.read_text().replace("  cm: 4.5", "  cm: 0.7"))  # 0.7: 53 significant bits
    c = compile_circuit(path, [tmp_path / "o.yaml"])
    batch = 16  # one tile of 16 copies: the tile's divided update, not the single-copy loop
    inputs = _rich_inputs(c, 30, batch, seed=5)
    fast, fast_out = run_fast(c, 30, inputs, batch=batch)
    for k in (0, batch - 1):
        naive, naive_out = run_naive(c, 30, inputs[:, k:k + 1])
        assert_bitwise_equal(fast[:, k:k + 1], naive, f"copy {k} states")
        assert_bitwise_equal(fast_out[:, k:k + 1], naive_out, f"copy {k} outputs")
    assert np.ptp(fast, axis=0).max() > 1.0
