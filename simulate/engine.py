"""The engine: steps a compiled circuit, a batch of independent copies at a time.

The public state is ``[B, N]`` (copy, unit); internally the arrays are unit-major
(``[N, B]``) so that the batch is the innermost, contiguous dimension of every loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nwn_dsl import bytecode as bc
from nwn_dsl.compiler import PROGRAM_PHASES, CompiledCircuit

from . import kernels


def _concatenate_programs(circuit: CompiledCircuit) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]:
    codes, idxs, consts, bounds = [], [], [], [0]
    idx_base = const_base = 0
    lanes = regs = 1
    for phase in PROGRAM_PHASES:
        prog = circuit.programs[phase]
        code, idx, cst = prog.arrays()
        code = code.copy()
        code[:, 6] += idx_base  # store targets
        for ref, mode in ((2, 7), (3, 8), (4, 9)):
            is_const = (code[:, mode] == bc.CONST) & (code[:, ref] >= 0)
            is_index = ((code[:, mode] == bc.VALUE) | (code[:, mode] == bc.CURRENT)) & (code[:, ref] >= 0)
            code[is_const, ref] += const_base
            code[is_index, ref] += idx_base
        codes.append(code)
        idxs.append(idx)
        consts.append(cst)
        idx_base += len(idx)
        const_base += len(cst)
        bounds.append(bounds[-1] + len(code))
        lanes = max(lanes, prog.max_lanes)
        regs = max(regs, prog.max_registers)
    return (np.concatenate(codes).astype(np.int64).reshape(-1, bc.N_COLUMNS), np.concatenate(idxs).astype(np.int64),
            np.concatenate(consts).astype(np.float64), np.asarray(bounds, dtype=np.int64), lanes, regs)


@dataclass
class Recording:
    """Unit values recorded during :meth:`Engine.run`: ``values[T, B, K]``."""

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
    """

    def __init__(self, circuit: CompiledCircuit, batch: int = 1):
        if batch < 1:
            raise ValueError("batch must be at least 1")
        self.circuit = circuit
        self.batch = batch
        n = circuit.n_units
        self._code, self._idx, self._consts, self._bounds, lanes, regs = _concatenate_programs(circuit)
        dyn = circuit.dynamics
        rng = dyn.get("range") or (-np.inf, np.inf)
        out = dyn.get("output_range") or (-np.inf, np.inf)
        cap = dyn.get("input_cap") or np.inf
        b = batch
        dynamic = np.zeros(n, dtype=bool)
        dynamic[circuit.dynamic_units] = True

        def per_element(values: np.ndarray) -> np.ndarray:
            return np.repeat(values.astype(np.float64), b)

        order = np.argsort(circuit.dyn_post, kind="stable")
        dyn_ptr = np.zeros(n + 1, dtype=np.int64)
        np.add.at(dyn_ptr, circuit.dyn_post + 1, 1)
        late = np.zeros(n, dtype=bool)
        late[circuit.late_clip_units] = True
        clip_early = dynamic & ~late
        clip_early[circuit.bandpass_units] = False
        self._circuit_arrays = (
            dynamic,
            np.where(dynamic, circuit.cm, np.inf),
            np.where(dynamic, rng[0], -np.inf).astype(np.float64),
            np.where(clip_early, np.minimum(circuit.vmax, rng[1]), np.where(dynamic, circuit.vmax, np.inf)),
            np.where(dynamic, rng[0], -np.inf).astype(np.float64),
            np.where(dynamic, rng[1], np.inf).astype(np.float64),
            circuit.late_clip_units,
            np.array([i for i in circuit.bandpass_units if not late[i]], dtype=np.int64),
            np.array([out[0], out[1], cap], dtype=np.float64),
            circuit.we.indptr.astype(np.int64), circuit.we.indices.astype(np.int64), circuit.we.data,
            circuit.wi.indptr.astype(np.int64), circuit.wi.indices.astype(np.int64), circuit.wi.data,
            np.cumsum(dyn_ptr), order.astype(np.int64), circuit.dyn_pre, circuit.dyn_excitatory,
            circuit.bandpass_units, circuit.bandpass_rise, circuit.bandpass_fall,
            circuit.inj_source, circuit.inj_target, circuit.inj_gain, circuit.reset_units,
            np.int64(circuit.steps_per_tick), np.float64(circuit.dt), np.int64(b),
        )
        n_bp = len(circuit.bandpass_units)
        self._vbuf = np.zeros((2, n * b))
        self._cur = 0
        self._iapp = np.zeros(n * b)
        self._aux = np.zeros(n_bp * b)
        self._bout = np.zeros(n_bp * b)
        self._wdyn = np.zeros(len(circuit.dyn_post) * b)
        self._wscale = np.ones(len(circuit.dyn_post) * b)
        self._acc = np.zeros(len(circuit.output_names) * b)
        self._batch_scratch = (np.zeros(b), np.zeros(b))
        self._regs = np.zeros((regs + 3) * lanes * b)  # three scratch rows for gathered operands
        self._scratch_row = np.int64(regs)
        self._empty3 = np.zeros((0, 0, b))
        self._empty_idx = np.zeros(0, dtype=np.int64)
        self.reset()

    # -- state ---------------------------------------------------------------------------------
    def reset(self) -> None:
        """Initial state: unit ``init`` values and constant currents; band-pass state and step count 0."""
        self._cur = 0
        self._vbuf[:] = np.repeat(self.circuit.init, self.batch)[None]
        self._iapp[:] = np.repeat(self.circuit.iapp_init, self.batch)
        self._aux[:] = 0.0
        self._bout[:] = 0.0
        self._wdyn[:] = 0.0
        self._acc[:] = 0.0
        self.step_count = 0

    @property
    def v(self) -> np.ndarray:
        """Unit values ``[B, N]`` (a view; writing to it changes the state)."""
        return self._vbuf[self._cur].reshape(-1, self.batch).T

    @property
    def iapp(self) -> np.ndarray:
        """Applied currents ``[B, N]`` (a view)."""
        return self._iapp.reshape(-1, self.batch).T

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
        if self.circuit.kind[i] != 3:
            raise ValueError(f"'{name}' is not an input unit")
        self.v[:, i] = value

    def set_inputs(self, values: np.ndarray) -> None:
        """Write all input units: ``values[B, n_inputs]`` in ``circuit.input_names`` order."""
        values = np.asarray(values, dtype=np.float64).reshape(self.batch, -1)
        self.v[:, self.circuit.input_units] = values

    # -- stepping ------------------------------------------------------------------------------
    def tick(self, inputs: np.ndarray | None = None) -> np.ndarray:
        """One control tick; returns the accumulated outputs ``[B, n_outputs]``."""
        outputs, _ = self.run(1, inputs=None if inputs is None else np.asarray(inputs)[None])
        return outputs[0]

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
            inputs_arr = np.zeros((0, n_in, b))
            set_inputs = False
        else:
            inputs_arr = np.ascontiguousarray(np.asarray(inputs, dtype=np.float64).reshape(n_ticks, b, n_in)
                                              .transpose(0, 2, 1))
            set_inputs = True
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
        state = (self._vbuf, self._iapp, self._aux, self._bout, self._wdyn, self._wscale, self._acc,
                 *self._batch_scratch, self._regs)
        program = (self._code, self._idx, self._consts, self._bounds, self._scratch_row)
        io = (self.circuit.input_units, inputs_arr, set_inputs, outputs, rec_idx, rec_step, rec_idx, rec_tick)
        step, cur = kernels.run_ticks(n_ticks, self.step_count, self._cur, state, self._circuit_arrays, program, io)
        self.step_count, self._cur = int(step), int(cur)
        recording = None
        if record:
            data = rec_step if every == "step" else rec_tick
            recording = Recording(list(record), np.ascontiguousarray(data.transpose(0, 2, 1)), every)
        return np.ascontiguousarray(outputs.transpose(0, 2, 1)), recording
