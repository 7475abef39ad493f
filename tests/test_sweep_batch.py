"""The batched open-loop runner gives each copy exactly the trace it gets alone."""

from __future__ import annotations

import numpy as np
import pytest

from nwn.cli.common import default_circuit, experiment_overlay
from nwn_dsl import compile_circuit
from simulate.batch_runner import can_batch, run_open_loop_batch
from simulate.bodies.frozen import FrozenBody
from simulate.runner import Runner, Schedule


@pytest.fixture(scope="module")
def compiled():
    circuit = default_circuit()
    return compile_circuit(circuit, [str(experiment_overlay(circuit, "knebel_meta"))])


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


def test_only_open_loop_copies_of_one_circuit_batch(compiled) -> None:
    other = compile_circuit(default_circuit(), [str(experiment_overlay(default_circuit(), "knebel_meta"))],
                            {"R5chD": 0.25})
    assert can_batch([_runner(compiled, 0.0), _runner(compiled, 5.0)])
    assert not can_batch([_runner(compiled, 0.0), _runner(other, 0.0)])
    assert not can_batch([])
    with pytest.raises(ValueError):
        run_open_loop_batch([_runner(compiled, 0.0), _runner(other, 0.0)], 1.0)
