"""Open-loop runs of many circuit copies in one engine: the batched path of frozen-body sweeps.

A frozen (or replayed) body ignores its commands, so copies of one compiled circuit on such
bodies can be stepped together as one :class:`~simulate.engine.Engine` batch ``[B, N]``, the
copies differing in their inputs (velocity schedules, body readings) and seeds. Each copy's
trace is assembled by its own :class:`~simulate.runner.Runner`, so it is bit-identical to
running that copy alone (tested).

Copies may come from different compilations (a swept parameter) when they have one
:func:`~simulate.engine.batch_key`: they differ only in start values, constant currents,
injection gains or program constants, which the engine keeps per copy
(:data:`~simulate.engine.PER_COPY`). Copies that differ in synaptic weights, capacitances or
structure need engines of their own (:func:`batch_groups` sorts them).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from .engine import Engine, batch_key
from .runner import OPEN_LOOP_CHUNK, Runner, RunResult, Timing, _Buffers

__all__ = ["BatchFloatingPointError", "batch_groups", "can_batch", "run_open_loop_batch"]


class BatchFloatingPointError(FloatingPointError):
    """A copy of the batch went non-finite.

    Parameters
    ----------
    copy : int
        Its position in the batch.
    message : str

    Attributes
    ----------
    copy : int
    """

    def __init__(self, copy: int, message: str) -> None:
        super().__init__(message)
        self.copy = copy


def _group_key(runner: Runner) -> tuple | None:
    """Runners with equal keys can share a batch; None for a body that needs its commands."""
    if not getattr(runner.body, "open_loop", False):
        return None
    return batch_key(runner.compiled), tuple(runner.rec_units), float(runner.body.control_dt)


def can_batch(runners: Sequence[Runner]) -> bool:
    """Whether runners can run as one engine batch.

    They can when their bodies are open-loop (no physics), their circuits have one
    :func:`~simulate.engine.batch_key`, and they record the same signals at the same control step.

    Parameters
    ----------
    runners : sequence of Runner

    Returns
    -------
    bool
    """
    if not runners:
        return False
    key = _group_key(runners[0])
    return key is not None and all(_group_key(r) == key for r in runners[1:])


def batch_groups(runners: Sequence[Runner]) -> list[list[int]]:
    """The runners' positions, grouped into batches that :func:`can_batch` accepts.

    A runner that cannot share a batch is a group of its own; groups are in order of first
    appearance.

    Parameters
    ----------
    runners : sequence of Runner

    Returns
    -------
    list of list of int
    """
    groups: dict[object, list[int]] = {}
    for k, r in enumerate(runners):
        key = _group_key(r)
        groups.setdefault(("alone", k) if key is None else key, []).append(k)
    return list(groups.values())


def _scheduled_inputs(runner: Runner, n: int, dt: float) -> np.ndarray:
    """The scheduled inputs of every tick, as :meth:`Runner.run` computes them."""
    t_start = np.arange(n) * dt
    sched = np.zeros((n, len(runner.compiled.input_names)))
    for i, s in runner.binding.scheduled.items():
        sched[:, i] = s.values(t_start + 1e-9 * dt)
    return sched


def run_open_loop_batch(runners: Sequence[Runner], duration: float,
                        seeds: Sequence[int | None] | None = None) -> list[RunResult]:
    """Run every runner's copy for ``duration`` s as one engine batch.

    Results are bit-identical to running each alone. Wall and neural time are shared equally among
    the copies in their timing.

    Parameters
    ----------
    runners : sequence of Runner
        Must pass :func:`can_batch`.
    duration : float
        Simulated seconds.
    seeds : sequence of int or None, optional
        One per runner (the bodies' seeds).

    Returns
    -------
    list of RunResult
        One per runner, in order.

    Raises
    ------
    ValueError
        The runners cannot be batched, or ``seeds`` has another length.
    BatchFloatingPointError
        A copy's state became non-finite (the message names the unit and the time).
    """
    if not can_batch(runners):
        raise ValueError("run_open_loop_batch needs open-loop bodies and circuits of one batch key")
    seeds = list(seeds) if seeds is not None else [None] * len(runners)
    wall0 = time.perf_counter()
    dt = float(runners[0].body.control_dt)
    n = int(round(duration / dt))
    if n < 1:
        raise ValueError(f"duration {duration} s is shorter than one control tick ({dt} s)")
    engine = Engine(runners[0].compiled, batch=len(runners), copies=[r.compiled for r in runners])
    record = list(runners[0].rec_units) or None
    scheds = [_scheduled_inputs(r, n, dt) for r in runners]
    for r, seed in zip(runners, seeds):
        r.body.reset(seed)
    bufs = [_Buffers(n, len(r.rec_units), len(r.binding.command_dst), r.body.observe()) for r in runners]
    neural = 0.0
    done = 0
    while done < n:
        m = min(OPEN_LOOP_CHUNK, n - done)
        inputs = np.stack([_copy_inputs(r, s, done, m) for r, s in zip(runners, scheds)], axis=1)
        t1 = time.perf_counter()
        out, recording = engine.run(m, inputs=inputs, record=record)
        values = None if recording is None else recording.values
        neural += time.perf_counter() - t1
        for k, (r, buf) in enumerate(zip(runners, bufs)):
            commands = np.zeros((m, r.binding.n_commands))
            commands[:, r.binding.command_dst] = out[:, k]
            r.body.receive_block(commands)
            buf.outputs[done:done + m] = out[:, k]
            if values is not None:
                buf.units[done:done + m] = values[:, k]
            buf.store_block(done, m, r.body.observe_block(done, m))
        done += m
        _check_finite(engine.v, runners, done, dt)
    results = []
    total = time.perf_counter() - wall0
    for r, buf in zip(runners, bufs):
        trace = r._assemble(n, dt, buf.as_dict())
        share = len(runners)
        timing = Timing(neural=neural / share, total=total / share)
        timing.bookkeeping = max(timing.total - timing.neural, 0.0)
        results.append(RunResult(trace, timing, n, dt, r.schedules))
    return results


def _copy_inputs(runner: Runner, sched: np.ndarray, start: int, m: int) -> np.ndarray:
    b = runner.binding
    from_body = np.flatnonzero(b.sensor_src >= 0)
    inputs = sched[start:start + m].copy()
    inputs[:, from_body] = runner.body.sensors_block(start, m)[:, b.sensor_src[from_body]]
    return inputs


def _check_finite(state: np.ndarray, runners: Sequence[Runner], done: int, dt: float) -> None:
    bad = ~np.isfinite(state)
    if bad.any():
        copy, unit = (int(x[0]) for x in np.nonzero(bad))
        name = runners[copy].compiled.names[unit]
        raise BatchFloatingPointError(copy, f"non-finite state of unit '{name}' at t = {done * dt:.2f} s")
