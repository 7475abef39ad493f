"""The engine: steps a compiled circuit, a batch of independent copies at a time.

The public state is ``[B, N]`` (copy, unit); internally the arrays are unit-major
(``[N, B']``, ``B'`` the batch padded to an odd number of whole tiles) so that the batch is the innermost,
contiguous dimension of every loop. The circuit is lowered once per engine
(:mod:`simulate.lowering`) and handed to the kernels as typed records.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from nwn_dsl.compiler import PROGRAM_CONSTANTS, CompiledCircuit
from nwn_dsl.kinds import INPUT

from . import codegen, kernels
from .lowering import aligned_zeros, lower, program_constants

__all__ = ["PER_COPY", "Engine", "Recording", "batch_key"]

#: Environment variable that turns on generated straight-line kernels by default.
SPECIALISE_ENV = "NWN_SPECIALISE"
#: The numbers that may differ between the copies of one engine (``Engine(copies=...)``): start
#: values, constant currents, injection gains and the programs' constants. Parameters that reach
#: only these (e.g. coordination-rule gains, a constant drive) can be swept in one batch.
PER_COPY = ("init", "iapp_init", "inj_gain", PROGRAM_CONSTANTS)


def batch_key(circuit: CompiledCircuit) -> str:
    """A key that is equal for circuits that can be copies of one engine (they differ at most in :data:`PER_COPY`).

    Parameters
    ----------
    circuit : CompiledCircuit

    Returns
    -------
    str
        A content hash that leaves out the per-copy numbers (start values, constant currents,
        injection gains, program constants).
    """
    return circuit.content_hash(exclude=PER_COPY)


@dataclass
class Recording:
    """Unit values recorded during :meth:`Engine.run`.

    Attributes
    ----------
    names : list of str
        The recorded units.
    values : numpy.ndarray, shape (T, B, K)
        Per sample, copy and unit.
    every : str
        ``"step"`` (every neural step) or ``"tick"`` (every control tick).
    """

    names: list[str]
    values: np.ndarray
    every: str  # "step" or "tick"


class Engine:
    """Steps ``batch`` independent copies of a compiled circuit synchronously.

    Parameters
    ----------
    circuit:
        The compiled circuit.
    batch:
        Number of independent copies (state ``[batch, n_units]``).
    specialise:
        Use straight-line code generated for the circuit where it pays (one copy of a large
        circuit, see :mod:`simulate.codegen`): about 1.4x faster per step than the
        interpreter, but a new program structure first compiles for 10-30 s. ``None``
        (default) follows the environment variable ``NWN_SPECIALISE`` (``1``: on). Results
        are identical either way.
    copies:
        One compiled circuit per copy (``None``: every copy is ``circuit``). They must have
        ``circuit``'s :func:`batch_key`: they may differ only in the numbers of
        :data:`PER_COPY`, which each copy then takes from its own circuit. Copy ``k`` behaves
        exactly as a one-copy engine of ``copies[k]``.
    """

    def __init__(self, circuit: CompiledCircuit, batch: int = 1, specialise: bool | None = None,
                 copies: Sequence[CompiledCircuit] | None = None):
        if batch < 1:
            raise ValueError("batch must be at least 1")
        self.circuit = circuit
        self.batch = batch
        low = lower(circuit, batch)
        self._per_copy = _per_copy_numbers(circuit, [circuit] * batch if copies is None else list(copies), batch,
                                           low.layout.padded)
        self._lowered = low
        #: The compiled stepping function: straight-line code generated for this circuit's
        #: program (one copy of a large circuit), else the interpreter.
        if specialise is None:
            specialise = os.environ.get(SPECIALISE_ENV, "") not in ("", "0")
        self._run_ticks = (codegen.generated_run_ticks(low.program, batch) if specialise else None) \
            or kernels.run_ticks
        #: True when the generated straight-line kernels run this engine (else the interpreter).
        self.specialised = self._run_ticks is not kernels.run_ticks
        lay = low.layout
        pb, n = lay.padded, circuit.n_units
        self._mem = aligned_zeros(low.mem_size)
        self._aux = aligned_zeros(len(circuit.bandpass_units) * pb)
        self._bout = aligned_zeros(len(circuit.bandpass_units) * pb)
        width = lay.width
        self._state = kernels.State(self._mem, self._aux, self._bout, aligned_zeros((n, width)),
                                    np.zeros((n, width)), np.zeros((n, width)), np.zeros(n))
        self._v = self._mem[lay.v0:lay.v0 + n * pb].reshape(n, pb)
        self._i = self._mem[lay.i0:lay.i0 + n * pb].reshape(n, pb)
        self._empty3 = np.zeros((0, 0, batch))
        self._empty_idx = np.zeros(0, dtype=np.int64)
        self._no_inputs = np.zeros((0, len(circuit.input_units), batch))
        self._tick_io = kernels.Io(circuit.input_units, np.zeros((1, len(circuit.input_units), batch)), True,
                                   np.zeros((1, len(circuit.output_names), batch)), self._empty_idx, self._empty3,
                                   self._empty_idx, self._empty3)
        self.reset()

    # -- state ---------------------------------------------------------------------------------
    def reset(self) -> None:
        """Initial state: unit ``init`` values and constant currents; band-pass state and step count 0."""
        self._mem[:] = 0.0
        first = self._lowered.const_slots[0]
        init, iapp, consts, gains = self._per_copy
        self._v[:] = init
        self._i[:] = iapp
        self._mem[first:first + consts.size] = consts.ravel()
        self._lowered.stages.inj_gain[:] = gains.ravel()
        self._aux[:] = 0.0
        self._bout[:] = 0.0
        self.step_count = 0

    @property
    def v(self) -> np.ndarray:
        """Unit values ``[B, N]`` (a view; writing to it changes the state)."""
        return self._v[:, :self.batch].T

    @property
    def iapp(self) -> np.ndarray:
        """Applied currents ``[B, N]`` (a view)."""
        return self._i[:, :self.batch].T

    @property
    def time(self) -> float:
        return self.step_count * self.circuit.dt

    def value(self, name: str) -> np.ndarray:
        """Current value of one unit in every copy, ``[B]``."""
        return self.v[:, self.circuit.index(name)].copy()

    def set_value(self, name: str, value: float | np.ndarray) -> None:
        self.v[:, self.circuit.index(name)] = value

    def set_input(self, name: str, value: float | np.ndarray) -> None:
        """Write an input unit (e.g. the velocity command) in every copy."""
        i = self.circuit.index(name)
        if self.circuit.kind[i] != INPUT:
            raise ValueError(f"'{name}' is not an input unit")
        self.v[:, i] = value

    def set_inputs(self, values: np.ndarray) -> None:
        """Write all input units: ``values[B, n_inputs]`` in ``circuit.input_names`` order."""
        values = np.asarray(values, dtype=np.float64).reshape(self.batch, -1)
        self.v[:, self.circuit.input_units] = values

    # -- stepping ------------------------------------------------------------------------------
    def tick(self, inputs: np.ndarray | None = None) -> np.ndarray:
        """One control tick; returns the accumulated outputs ``[B, n_outputs]``.

        The closed loop calls this 100 times per simulated second, so it reuses one set of
        one-tick buffers instead of allocating them (same result as ``run(1, ...)``).
        """
        io = self._tick_io
        if inputs is None:
            io = io._replace(set_inputs=False)
        else:
            io.inputs[0] = np.asarray(inputs, dtype=np.float64).reshape(self.batch, -1).T
        low = self._lowered
        self.step_count = int(self._run_ticks(1, self.step_count, low.units, low.synapses, low.stages, low.program,
                                                low.layout, self._state, io))
        return io.outputs[0].T.copy()

    def run(self, n_ticks: int, inputs: np.ndarray | None = None, record: list[str] | None = None,
            every: str = "tick") -> tuple[np.ndarray, Recording | None]:
        """Advance ``n_ticks`` ticks in one compiled call.

        Parameters
        ----------
        inputs:
            ``[n_ticks, B, n_inputs]`` input values written at the start of each tick
            (``None``: inputs keep their values).
        record:
            Flat unit names to record; ``every`` is ``"tick"`` (after each tick) or ``"step"``.

        Returns ``(outputs[n_ticks, B, n_outputs], recording or None)``.
        """
        b = self.batch
        n_in = len(self.circuit.input_units)
        if inputs is None:
            inputs_arr = self._no_inputs
        else:
            inputs_arr = np.ascontiguousarray(np.asarray(inputs, dtype=np.float64).reshape(n_ticks, b, n_in)
                                              .transpose(0, 2, 1))
        outputs = np.zeros((n_ticks, len(self.circuit.output_names), b))
        rec_idx = self._empty_idx
        rec_step = rec_tick = self._empty3
        if record:
            rec_idx = self.circuit.indices(record)
            if every == "step":
                rec_step = np.zeros((n_ticks * self.circuit.steps_per_tick, len(rec_idx), b))
            elif every == "tick":
                rec_tick = np.zeros((n_ticks, len(rec_idx), b))
            else:
                raise ValueError("every is 'tick' or 'step'")
        low = self._lowered
        io = kernels.Io(self.circuit.input_units, inputs_arr, inputs is not None, outputs, rec_idx, rec_step, rec_idx,
                        rec_tick)
        step = self._run_ticks(n_ticks, self.step_count, low.units, low.synapses, low.stages, low.program,
                                 low.layout, self._state, io)
        self.step_count = int(step)
        recording = None
        if record:
            data = rec_step if every == "step" else rec_tick
            recording = Recording(list(record), np.ascontiguousarray(data.transpose(0, 2, 1)), every)
        return np.ascontiguousarray(outputs.transpose(0, 2, 1)), recording


def _per_copy_numbers(circuit: CompiledCircuit, copies: list[CompiledCircuit], batch: int,
                      padded: int) -> tuple[np.ndarray, ...]:
    """The :data:`PER_COPY` numbers as ``[item, slot]`` arrays (padding slots repeat copy 0)."""
    if len(copies) != batch:
        raise ValueError(f"copies: expected {batch} compiled circuits (one per copy), got {len(copies)}")
    others = [k for k, c in enumerate(copies) if c is not circuit]
    key = batch_key(circuit) if others else None
    for k in others:
        if batch_key(copies[k]) != key:
            raise ValueError(f"copies[{k}] differs from the engine's circuit in more than {', '.join(PER_COPY)}: "
                             "it needs an engine of its own")
    slots = copies + [copies[0]] * (padded - batch)

    def stacked(numbers) -> np.ndarray:
        return np.ascontiguousarray(np.stack([np.asarray(numbers(c), dtype=np.float64) for c in slots], axis=1))

    return (stacked(lambda c: c.init), stacked(lambda c: c.iapp_init), stacked(program_constants),
            stacked(lambda c: c.inj_gain))

