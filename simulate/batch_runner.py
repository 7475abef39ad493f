"""Open-loop runs of many circuit copies in one engine: the batched path of frozen-body sweeps.

A frozen (or replayed) body ignores its commands, so copies of one compiled circuit on such
bodies can be stepped together as one :class:`~simulate.engine.Engine` batch ``[B, N]``, the
copies differing in their inputs (velocity schedules, body readings) and seeds. Each copy's
trace is assembled by its own :class:`~simulate.runner.Runner`, so it is bit-identical to
running that copy alone (tested).

Copies whose compiled numbers differ (a swept parameter) cannot share a batch: the engine's
weights, constants and gains are shared by all copies of a batch. Stacking them as extra
lanes of one circuit was tried and measured: bit-identical, but only about 1.2x faster per
copy than one run after another (the kernel's per-unit loops do not vectorize at batch 1),
so such points run one by one until the engine takes per-copy parameter arrays.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from .engine import Engine
from .runner import OPEN_LOOP_CHUNK, Runner, RunResult, Timing, _Buffers

__all__ = ["BatchFloatingPointError", "can_batch", "run_open_loop_batch"]


class BatchFloatingPointError(FloatingPointError):
    """A copy of the batch went non-finite; ``copy`` is its position in the batch."""

    def __init__(self, copy: int, message: str) -> None:
        super().__init__(message)
        self.copy = copy


def can_batch(runners: Sequence[Runner]) -> bool:
    """Open-loop bodies, one compiled circuit (same content hash), the same recording and control step."""
    if not runners or not all(getattr(r.body, "open_loop", False) for r in runners):
        return False
    first = runners[0]
    key = first.compiled.content_hash()
    return all(r.rec_units == first.rec_units and r.body.control_dt == first.body.control_dt
               and (r.compiled is first.compiled or r.compiled.content_hash() == key) for r in runners[1:])


def _scheduled_inputs(runner: Runner, n: int, dt: float) -> np.ndarray:
    """The scheduled inputs of every tick, as :meth:`Runner.run` computes them."""
    t_start = np.arange(n) * dt
    sched = np.zeros((n, len(runner.compiled.input_names)))
    for i, s in runner.binding.scheduled.items():
        sched[:, i] = s.values(t_start + 1e-9 * dt)
    return sched


def run_open_loop_batch(runners: Sequence[Runner], duration: float,
                        seeds: Sequence[int | None] | None = None) -> list[RunResult]:
    """Run every runner's copy for ``duration`` s as one engine batch; one result per runner.

    The runners must pass :func:`can_batch`. Wall and neural time are shared equally among
    the copies in their timing.
    """
    if not can_batch(runners):
        raise ValueError("run_open_loop_batch needs open-loop bodies and circuits of one structure")
    seeds = list(seeds) if seeds is not None else [None] * len(runners)
    wall0 = time.perf_counter()
    dt = float(runners[0].body.control_dt)
    n = int(round(duration / dt))
    if n < 1:
        raise ValueError(f"duration {duration} s is shorter than one control tick ({dt} s)")
    engine = Engine(runners[0].compiled, batch=len(runners))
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
