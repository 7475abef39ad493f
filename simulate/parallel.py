"""Many copies of one circuit on several cores.

:class:`ParallelEngine` splits a batch into contiguous groups of copies, gives each group its
own :class:`~simulate.engine.Engine` (own, small state arrays: they stay in the cache and no
cache line is shared) and advances the groups on a pool of threads; the compiled kernels
release the GIL. Copies are
independent, so the results are bit-identical to one :class:`Engine` with the whole batch.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from nwn_dsl.compiler import CompiledCircuit

from .engine import Engine, Recording
from .kernels import TILE

__all__ = ["GROUP_SIZE", "ParallelEngine", "split_batch"]

#: Copies per group, two of the widest tiles: large enough to vectorize, small enough for the
#: state to stay in cache.
GROUP_SIZE = 2 * TILE


def split_batch(batch: int, groups: int) -> list[tuple[int, int]]:
    """``groups`` contiguous ranges of copies covering ``0 .. batch - 1`` as evenly as possible.

    Parameters
    ----------
    batch, groups : int

    Returns
    -------
    list of (int, int)
        ``(start, stop)`` per group.

    Examples
    --------
    >>> split_batch(10, 3)
    [(0, 3), (3, 7), (7, 10)]
    """
    groups = max(1, min(groups, batch))
    bounds = [round(batch * g / groups) for g in range(groups + 1)]
    return list(zip(bounds[:-1], bounds[1:]))


class ParallelEngine:
    """The :class:`Engine` interface for a batch advanced by ``threads`` threads.

    ``v`` and ``iapp`` are copies here (the state lives in the groups); write with
    :meth:`set_value`, :meth:`set_input` and :meth:`set_inputs`.

    Parameters
    ----------
    threads:
        Worker threads (default: one per core, at most one per group).
    group_size:
        Copies per group, at most (a batch of up to this size is one group on one thread).
    copies:
        One compiled circuit per copy, as for :class:`~simulate.engine.Engine`.
    """

    def __init__(self, circuit: CompiledCircuit, batch: int, threads: int | None = None,
                 group_size: int = GROUP_SIZE, copies: Sequence[CompiledCircuit] | None = None):
        self.circuit = circuit
        self.batch = batch
        groups = max(1, -(-batch // group_size))
        self.threads = max(1, min(threads or os.cpu_count() or 1, groups))
        self.ranges = split_batch(batch, groups)
        if copies is not None and len(copies) != batch:
            raise ValueError(f"copies: expected {batch} compiled circuits (one per copy), got {len(copies)}")
        self.parts = [Engine(circuit, batch=hi - lo, copies=None if copies is None else copies[lo:hi])
                      for lo, hi in self.ranges]
        self._pool = ThreadPoolExecutor(self.threads)

    @property
    def step_count(self) -> int:
        return self.parts[0].step_count

    @property
    def time(self) -> float:
        return self.parts[0].time

    @property
    def v(self) -> np.ndarray:
        return np.concatenate([p.v for p in self.parts])

    @property
    def iapp(self) -> np.ndarray:
        return np.concatenate([p.iapp for p in self.parts])

    def reset(self) -> None:
        for p in self.parts:
            p.reset()

    def value(self, name: str) -> np.ndarray:
        return np.concatenate([p.value(name) for p in self.parts])

    def _per_part(self, value) -> list:
        value = np.asarray(value, dtype=np.float64)
        if value.ndim == 0:
            return [value] * len(self.parts)
        return [value[lo:hi] for lo, hi in self.ranges]

    def set_value(self, name: str, value) -> None:
        for p, part_value in zip(self.parts, self._per_part(value)):
            p.set_value(name, part_value)

    def set_input(self, name: str, value) -> None:
        for p, part_value in zip(self.parts, self._per_part(value)):
            p.set_input(name, part_value)

    def set_inputs(self, values: np.ndarray) -> None:
        values = np.asarray(values, dtype=np.float64).reshape(self.batch, -1)
        for p, (lo, hi) in zip(self.parts, self.ranges):
            p.set_inputs(values[lo:hi])

    def tick(self, inputs: np.ndarray | None = None) -> np.ndarray:
        outputs, _ = self.run(1, inputs=None if inputs is None else np.asarray(inputs)[None])
        return outputs[0]

    def run(self, n_ticks: int, inputs: np.ndarray | None = None, record: list[str] | None = None,
            every: str = "tick") -> tuple[np.ndarray, Recording | None]:
        """As :meth:`Engine.run`; the groups run concurrently."""
        if inputs is not None:
            inputs = np.asarray(inputs, dtype=np.float64).reshape(n_ticks, self.batch, -1)
        futures = [self._pool.submit(p.run, n_ticks, None if inputs is None else inputs[:, lo:hi], record, every)
                   for p, (lo, hi) in zip(self.parts, self.ranges)]
        results = [f.result() for f in futures]
        outputs = np.concatenate([r[0] for r in results], axis=1)
        if not record:
            return outputs, None
        values = np.concatenate([r[1].values for r in results], axis=1)
        return outputs, Recording(list(record), values, every)

    def close(self) -> None:
        self._pool.shutdown(wait=True)
