"""The lowered engine: tiles and padding of large batches, jagged sums, store ordering, cache."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import scipy.sparse as sp
from nwn_testing import assert_bitwise_equal, write_rich

from nwn.bench.startup import import_times
from nwn_dsl import compile_circuit
from nwn_dsl.cache import cache_dir, compile_cached
from simulate import Engine
from simulate.kernels import TILE
from simulate.lowering import _reads_a_write, jagged, padded_batch, tile_width


def test_jagged_form_keeps_every_row_in_stored_order():
    rng = np.random.default_rng(3)
    m = sp.random(40, 40, density=0.08, random_state=rng, format="csr")
    rows, empty, ptr, idx, val = jagged(m)
    assert sorted(rows.tolist() + empty.tolist()) == list(range(40))
    per_row: dict[int, list[tuple[int, float]]] = {}
    for k in range(len(ptr) - 1):
        for r in range(ptr[k + 1] - ptr[k]):
            per_row.setdefault(int(rows[r]), []).append((int(idx[ptr[k] + r]), float(val[ptr[k] + r])))
    for i in range(40):
        stored = list(zip(m.indices[m.indptr[i]:m.indptr[i + 1]].tolist(), m.data[m.indptr[i]:m.indptr[i + 1]]))
        assert per_row.get(i, []) == stored


def test_a_store_copies_its_value_only_when_a_lane_reads_an_earlier_lanes_target():
    assert _reads_a_write([10, 20], [20, 30]) is False  # lane 0 reads 20 before lane 1 writes it
    assert _reads_a_write([10, 20], [30, 10]) is True  # lane 1 would read what lane 0 wrote
    assert _reads_a_write([10, 20], [10, 20]) is False  # each lane reads its own target first


@pytest.mark.parametrize("batch", [TILE + 5, 2 * TILE])
def test_batches_of_several_tiles_equal_single_copies(tmp_path, batch):
    c = compile_circuit(write_rich(tmp_path), [tmp_path / "o.yaml"])
    assert padded_batch(batch) % tile_width(batch) == 0 and padded_batch(batch) >= batch
    rng = np.random.default_rng(1)
    inputs = rng.uniform(0.0, 60.0, size=(25, batch, len(c.input_units)))
    engine = Engine(c, batch=batch)
    out, rec = engine.run(25, inputs=inputs, record=list(c.names), every="tick")
    for k in (0, TILE - 1, TILE, batch - 1):
        single = Engine(c)
        s_out, s_rec = single.run(25, inputs=inputs[:, k:k + 1], record=list(c.names), every="tick")
        assert_bitwise_equal(out[:, k], s_out[:, 0], f"copy {k} outputs")
        assert_bitwise_equal(rec.values[:, k], s_rec.values[:, 0], f"copy {k} states")
        assert_bitwise_equal(engine.v[k], single.v[0], f"copy {k} final state")
    assert engine.v.shape == (batch, c.n_units)


def test_state_views_write_through_to_the_engine(tmp_path):
    c = compile_circuit(write_rich(tmp_path))
    engine = Engine(c, batch=TILE + 3)
    engine.v[TILE + 1] = c.init + 3.0
    assert np.array_equal(engine.v[TILE + 1], c.init + 3.0)
    engine.iapp[2] = 7.0
    assert np.all(engine.iapp[2] == 7.0) and not np.all(engine.iapp[1] == 7.0)


# ----------------------------------------------------------------------------- compiled-circuit cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("NWN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("NWN_NO_CACHE", raising=False)
    return cache_dir()


def _entries(folder):
    return sorted(folder.glob("*.npz")) if folder.exists() else []


def test_cache_returns_the_same_circuit_and_notices_an_edited_include(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    first = compile_cached(path, [tmp_path / "c" / "o.yaml"])
    assert len(_entries(cache)) == 1
    again = compile_cached(path, [tmp_path / "c" / "o.yaml"])
    assert again.content_hash() == first.content_hash() == compile_circuit(path, [tmp_path / "c" / "o.yaml"]
                                                                            ).content_hash()
    included = [f for f in first.files if not f.endswith("c.yaml")][0]
    text = open(included).read()
    edited = text.replace("cm: 4", "cm: 5") if "cm: 4" in text else text + "\n# edited\n"
    open(included, "w").write(edited)
    fresh = compile_cached(path, [tmp_path / "c" / "o.yaml"])
    assert fresh.content_hash() == compile_circuit(path, [tmp_path / "c" / "o.yaml"]).content_hash()


def test_cache_keys_include_params_and_overlays(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    compile_cached(path)
    compile_cached(path, [tmp_path / "c" / "o.yaml"])
    assert len(_entries(cache)) == 2


def test_corrupt_cache_entry_is_recompiled_and_rewritten(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    good = compile_cached(path)
    [entry] = _entries(cache)
    entry.write_bytes(b"not an entry")
    again = compile_cached(path)
    assert again.content_hash() == good.content_hash()
    with np.load(entry, allow_pickle=False) as npz:  # rewritten: plain arrays, readable without pickle
        assert "meta.json" in npz.files
    assert "_packed_graph" in compile_cached(path).__dict__  # and read back from the cache


def test_cache_can_be_turned_off(tmp_path, cache, monkeypatch):
    monkeypatch.setenv("NWN_NO_CACHE", "1")
    compile_cached(write_rich(tmp_path / "c"))
    assert _entries(cache) == []


def test_import_times_are_read_from_python_importtime():
    proc = subprocess.run([sys.executable, "-X", "importtime", "-c", "import yaml"], capture_output=True, text=True)
    times = import_times(proc.stderr)
    assert "yaml" in times and times["yaml"] > 0


# ----------------------------------------------------------------------------- generated kernels


def test_generated_kernels_equal_the_interpreter_on_the_rich_circuit(tmp_path, monkeypatch):
    """Every instruction kind of the rich circuit, straight-line against interpreted, bit for bit."""
    from simulate import codegen, kernels

    monkeypatch.setattr(codegen, "MIN_LANE_OPS", 0)
    c = compile_circuit(write_rich(tmp_path), [tmp_path / "o.yaml"])
    rng = np.random.default_rng(2)
    inputs = rng.uniform(0.0, 60.0, size=(40, 1, len(c.input_units)))
    generated = Engine(c, specialise=True)
    assert generated._run_ticks is not kernels.run_ticks
    out_g, rec_g = generated.run(40, inputs=inputs, record=list(c.names), every="step")
    out_i, rec_i = Engine(c, specialise=False).run(40, inputs=inputs, record=list(c.names), every="step")
    assert_bitwise_equal(out_g, out_i, "outputs")
    assert_bitwise_equal(rec_g.values, rec_i.values, "states")


def test_generated_kernels_equal_the_naive_engine_on_the_hexapod():
    from nwn_dsl.library import library_path
    from simulate import kernels
    from simulate.naive import NaiveEngine

    c = compile_cached(library_path("neurowalknet/hexapod.yaml"))
    generated = Engine(c, specialise=True)
    assert generated._run_ticks is not kernels.run_ticks
    naive = NaiveEngine(c)
    for t in range(3):
        assert_bitwise_equal(generated.tick()[0], naive.tick(), f"outputs of tick {t}")
        assert_bitwise_equal(generated.v[0], naive.v, f"state after tick {t}")
    interpreted = Engine(c, specialise=False)
    interpreted.run(3)
    out_g, _ = generated.run(60)
    out_i, _ = interpreted.run(60)
    assert_bitwise_equal(out_g, out_i, "outputs over 60 ticks")
    assert_bitwise_equal(generated.v, interpreted.v, "state after 63 ticks")
