"""The batched open-loop runner gives each copy exactly the trace it gets alone."""

from __future__ import annotations

import numpy as np
import pytest

from nwn.run.experiments import experiment_path
from nwn.run.settings import default_circuit
from nwn_dsl import compile_circuit
from simulate.batch_runner import batch_groups, can_batch, run_open_loop_batch
from simulate.bodies.frozen import FrozenBody
from simulate.runner import Runner, Schedule


@pytest.fixture(scope="module")
def compiled():
    circuit = default_circuit()
    return compile_circuit(circuit, [str(experiment_path(circuit, "knebel_meta"))])


def _runner(compiled, velocity) -> Runner:
    return Runner(compiled, FrozenBody(), {"velocity": Schedule.parse(velocity)}, record=["FL.state.swing"])


def test_batch_equals_single_runs(compiled) -> None:
    velocities = [0.0, [(0.0, 10.0), (1.0, 40.0)], 25.0]
    batched = run_open_loop_batch([_runner(compiled, v) for v in velocities], 2.5, seeds=[0, 1, 2])
    for velocity, seed, result in zip(velocities, [0, 1, 2], batched):
        alone = _runner(compiled, velocity).run(2.5, seed=seed)
        assert sorted(result.trace) == sorted(alone.trace)
        for key, value in alone.trace.items():
            assert np.array_equal(result.trace[key], value), key
            assert result.trace[key].dtype == value.dtype
        assert result.n_ticks == alone.n_ticks
    assert not np.array_equal(batched[0].trace["mn"], batched[2].trace["mn"])


def test_only_open_loop_copies_of_one_batch_key_batch(compiled) -> None:
    other_weights = compile_circuit(default_circuit())  # without the overlay: other synaptic weights
    assert not np.array_equal(other_weights.we.data, compiled.we.data)
    assert can_batch([_runner(compiled, 0.0), _runner(compiled, 5.0)])
    assert not can_batch([_runner(compiled, 0.0), _runner(other_weights, 0.0)])
    assert not can_batch([])
    with pytest.raises(ValueError, match="batch key"):
        run_open_loop_batch([_runner(compiled, 0.0), _runner(other_weights, 0.0)], 1.0)
    groups = batch_groups([_runner(compiled, 0.0), _runner(other_weights, 0.0), _runner(compiled, 9.0)])
    assert groups == [[0, 2], [1]]


def test_copies_differing_in_parameters_batch_and_equal_their_single_runs() -> None:
    """Rule gains (injection gains) and a constant drive (constant currents) are kept per copy."""
    overlay = [str(experiment_path(default_circuit(), "knebel_meta"))]
    params = [{}, {"R5chD": 0.65}, {"R5iD": 0.8, "ampl": 30.0}]
    variants = [compile_circuit(default_circuit(), overlay, p) for p in params]
    assert len({c.content_hash() for c in variants}) == len(params)
    runners = [_runner(c, 25.0) for c in variants]
    assert can_batch(runners)
    batched = run_open_loop_batch(runners, 3.0)
    for c, result in zip(variants, batched):
        alone = _runner(c, 25.0).run(3.0)
        for key, value in alone.trace.items():
            assert np.array_equal(result.trace[key], value), key
    for result in batched[1:]:  # the parameters matter here, so a shared number would show
        assert not np.array_equal(result.trace["mn"], batched[0].trace["mn"])


def test_engine_copies_must_match_the_batch_and_its_key(compiled) -> None:
    from simulate.engine import Engine

    other_weights = compile_circuit(default_circuit())
    with pytest.raises(ValueError, match="expected 2 compiled circuits"):
        Engine(compiled, batch=2, copies=[compiled])
    with pytest.raises(ValueError, match=r"copies\[1\] differs .* needs an engine of its own"):
        Engine(compiled, batch=2, copies=[compiled, other_weights])
