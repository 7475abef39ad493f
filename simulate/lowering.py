"""Specialise a compiled circuit for the kernels: memory layout, addressed programs, records.

The bytecode of :mod:`nwn_dsl.bytecode` names its operands by mode (register, unit value,
applied current, constant) and per-lane table offsets. Lowering resolves all of that once per
circuit and batch size into slot addresses of the engine's flat memory (see
:mod:`simulate.kernels`), concatenates the phase programs, drops the load of constant
currents and skips empty phases, so a step spends its time on arithmetic, not on decoding.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nwn_dsl import bytecode as bc
from nwn_dsl import opcodes
from nwn_dsl.compiler import CompiledCircuit
from nwn_dsl.kinds import PROGRAM_PHASES

from .kernels import WIDTHS, Layout, Program, Stages, Synapses, Units
from .simd import width_token

__all__ = ["ALIGN", "Lowered", "aligned_zeros", "exact_inverse", "jagged", "lower", "lower_program", "padded_batch",
           "program_constants", "tile_width"]

#: The memory region each store writes (a store of a unit value and of a current lower to one
#: opcode: the slot address tells them apart).
_STORE_REGION = {opcodes.STORE_V: "v", opcodes.STORE_IAPP: "i", opcodes.SCALE_W: "ws", opcodes.STORE_W: "wd",
                 opcodes.ACC: "acc"}


#: Alignment in bytes of the kernels' arrays: a tile's item of ``W`` floats then starts on a
#: cache line (an unaligned 64-byte vector load touches two lines).
ALIGN = 64


def aligned_zeros(shape: int | tuple[int, ...]) -> np.ndarray:
    """Zeros of float64 starting on an :data:`ALIGN`-byte boundary (NumPy only guarantees 16).

    Parameters
    ----------
    shape : int or tuple of int

    Returns
    -------
    numpy.ndarray

    Examples
    --------
    >>> a = aligned_zeros(10)
    >>> a.ctypes.data % ALIGN, a.shape
    (0, (10,))
    """
    size = int(np.prod(shape))
    raw = np.zeros(size + ALIGN // 8)
    first = (-raw.ctypes.data % ALIGN) // 8
    return raw[first:first + size].reshape(shape)


#: Relative cost of one step of a tile, by width, as measured on the hexapod (aligned memory):
#: 12.5, 14.2 and 24.1 us for 4, 8 and 16 copies (4 copies use half-width vectors).
_TILE_COST = {4: 5, 8: 6, 16: 10}


def tile_width(batch: int) -> int:
    """Copies per tile for a batch.

    1 for one copy, else the width of :data:`~simulate.kernels.WIDTHS` (at most
    :data:`~simulate.kernels.TILE`) whose tiles cost least for the batch (:data:`_TILE_COST`; on a
    tie, the wider).

    Parameters
    ----------
    batch : int

    Returns
    -------
    int

    Examples
    --------
    >>> tile_width(1), tile_width(16)
    (1, 16)
    """
    if batch == 1:
        return 1
    return min(WIDTHS, key=lambda w: (-(-batch // w) * _TILE_COST[w], -w))


def _aligned(values: np.ndarray) -> np.ndarray:
    """``values`` (1-d) in :func:`aligned_zeros` memory."""
    out = aligned_zeros(values.size)
    out[:] = values
    return out


def padded_batch(batch: int) -> int:
    """Slots per item: the batch rounded up to whole tiles, and to an odd number of tiles.

    A tile reads ``W`` slots of every item, one item stride apart. A stride of an even number of
    tiles (64 copies: 512 bytes) maps a tile's lines to a fraction of the cache's sets, so its
    working set no longer fits; an odd number spreads them over all sets. The slots of the extra
    tile are never computed.

    Parameters
    ----------
    batch : int

    Returns
    -------
    int

    Examples
    --------
    >>> padded_batch(1), padded_batch(16)
    (1, 16)
    """
    width = tile_width(batch)
    return (-(-batch // width) | 1) * width


def exact_inverse(c: float) -> float:
    """``1 / c`` where the kernels may multiply by it instead of dividing by ``c`` without changing a bit; else 0.

    That holds for ``c`` in ``[2**-60, 2**60]`` with at most 50 significant bits (the kernels'
    :func:`simulate.kernels._quotient` then divides exactly).

    Parameters
    ----------
    c : float

    Returns
    -------
    float
        0.0 means "divide".

    Examples
    --------
    >>> exact_inverse(4.5) == 1 / 4.5, exact_inverse(1 / 3)
    (True, 0.0)
    """
    if not (math.isfinite(c) and 2.0 ** -60 <= c <= 2.0 ** 60):
        return 0.0
    significand = int(math.frexp(c)[0] * 2 ** 53)
    while significand % 2 == 0:
        significand //= 2
    return 1.0 / c if significand.bit_length() <= 50 else 0.0


def _reads_a_write(dest: list[int], value: list[int]) -> bool:
    """Whether a lane of a store would read a slot that an earlier lane of it wrote."""
    first_write = {}
    for lane, d in enumerate(dest):
        first_write.setdefault(d, lane)
    return any(first_write.get(v, lane) < lane for lane, v in enumerate(value))


@dataclass
class Lowered:
    """Everything :func:`simulate.kernels.run_ticks` needs about one circuit at one batch size.

    Attributes
    ----------
    layout : Layout
    units : Units
    synapses : Synapses
    stages : Stages
    program : Program
    mem_size : int
        Slots of ``mem``.
    const_slots : (int, numpy.ndarray)
        Where the program constants start in ``mem``, and their values.
    """

    layout: Layout
    units: Units
    synapses: Synapses
    stages: Stages
    program: Program
    mem_size: int
    const_slots: tuple[int, np.ndarray]  # (first slot, values) of the replicated constants


class _Emitter:
    """Collects lowered instructions."""

    def __init__(self) -> None:
        self.ops: list[int] = []
        self.lanes: list[int] = []
        self.tab: list[int] = []
        self.addr: list[int] = []

    def emit(self, op: int, slots: list[list[int]]) -> None:
        """``slots``: four lists (destination, operands 1-3) of one address per lane, or ``[]``."""
        n = len(slots[0])
        self.ops.append(op)
        self.lanes.append(n)
        self.tab.append(len(self.addr))
        for column in slots:
            self.addr.extend(column if column else [-1] * n)

    def __len__(self) -> int:
        return len(self.ops)


def lower_program(circuit: CompiledCircuit, pb: int) -> tuple[Program, int, np.ndarray, dict]:
    """Lower the phase programs for ``pb`` slots per item.

    Parameters
    ----------
    circuit : CompiledCircuit
    pb : int
        Slots per item (:func:`padded_batch`).

    Returns
    -------
    (Program, int, numpy.ndarray, dict)
        The program, the total memory size, the constants and the region starts.
    """
    n, n_w, n_out = circuit.n_units, len(circuit.dyn_post), len(circuit.output_names)
    progs = [circuit.programs[phase] for phase in PROGRAM_PHASES]
    n_const = sum(len(p.consts) for p in progs)
    max_lanes = max([p.max_lanes for p in progs] + [1])
    spare = max([p.max_registers for p in progs] + [1])  # the register COPY writes
    base = {"v": 0, "i": n * pb, "wd": 2 * n * pb}
    base["ws"] = base["wd"] + n_w * pb
    base["acc"] = base["ws"] + n_w * pb
    base["c"] = base["acc"] + n_out * pb
    base["r"] = base["c"] + n_const * pb
    size = base["r"] + (spare + 1) * max_lanes * pb

    def reg(r: int, lanes: int) -> list[int]:
        return [base["r"] + (r * max_lanes + lane) * pb for lane in range(lanes)]

    out = _Emitter()
    bounds = [0]
    consts: list[float] = []
    for prog in progs:
        code, idx, cst = prog.arrays()
        cbase = len(consts)
        consts.extend(cst.tolist())

        def operand(mode: int, ref: int, lanes: int, idx=idx, cbase=cbase) -> list[int]:
            if mode == bc.REG:
                return reg(ref, lanes)
            if mode == bc.CONST:
                return [base["c"] + (cbase + ref + lane) * pb for lane in range(lanes)]
            region = base["v"] if mode == bc.VALUE else base["i"]
            return [region + int(idx[ref + lane]) * pb for lane in range(lanes)]

        for op, dst, a, b, c, lanes, offset, ma, mb, mc in code.tolist():
            if not opcodes.BY_CODE[op].is_store:
                refs = [(ma, a), (mb, b), (mc, c)][:opcodes.BY_CODE[op].arity]
                slots = [reg(dst, lanes)] + [operand(m, r, lanes) for m, r in refs]
                out.emit(opcodes.LOWERED[op], slots + [[]] * (4 - len(slots)))
                continue
            value = operand(ma, a, lanes)
            targets = [int(t) for t in idx[offset:offset + lanes]]
            dest = [base[_STORE_REGION[op]] + t * pb for t in targets]
            if _reads_a_write(dest, value):  # every lane reads before any lane writes
                out.emit(opcodes.COPY, [reg(spare, lanes), value, [], []])
                value = reg(spare, lanes)
            mask = reg(b, lanes) if b >= 0 else []
            scale = [base["ws"] + t * pb for t in targets] if op == opcodes.STORE_W else []
            out.emit(opcodes.LOWERED[op], [dest, value, mask, scale])
        bounds.append(len(out))
    slot_type = np.int32 if size <= np.iinfo(np.int32).max else np.int64  # small tables: one copy's stay in L1
    program = Program(np.asarray(out.ops, dtype=np.int64), np.asarray(out.lanes, dtype=np.int64),
                      np.asarray(out.tab, dtype=np.int64), np.asarray(out.addr, dtype=slot_type),
                      np.asarray(bounds, dtype=np.int64))
    return program, size, np.asarray(consts, dtype=np.float64), base


def program_constants(circuit: CompiledCircuit) -> np.ndarray:
    """The constants of the phase programs, in the order :func:`lower_program` gives them slots.

    Parameters
    ----------
    circuit : CompiledCircuit

    Returns
    -------
    numpy.ndarray
    """
    parts = [circuit.programs[phase].arrays()[2] for phase in PROGRAM_PHASES]
    return np.concatenate(parts).astype(np.float64) if parts else np.zeros(0)


def _split_dynamic(circuit: CompiledCircuit, excitatory: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row pointers, weight numbers and presynaptic units of the modulated synapses of one sign,
    each row in the order of the synapse list."""
    n = circuit.n_units
    ks = np.flatnonzero(circuit.dyn_excitatory == excitatory)
    order = ks[np.argsort(circuit.dyn_post[ks], kind="stable")]
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(ptr, circuit.dyn_post[order] + 1, 1)
    return np.cumsum(ptr), order.astype(np.int64), circuit.dyn_pre[order].astype(np.int64)


def jagged(matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A CSR matrix in jagged-diagonal form: ``(rows, empty, ptr, idx, val)``.

    ``rows`` are the non-empty rows by decreasing length (stable), ``empty`` the others; pass ``k``
    holds the ``k``-th stored entry of each row that has more than ``k``, at ``ptr[k]:ptr[k + 1]``
    in ``rows`` order. Summing pass by pass adds every row's entries in their stored order. Unit
    numbers are unsigned: the kernels index with them without wrap-around checks.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix

    Returns
    -------
    tuple of numpy.ndarray

    Examples
    --------
    >>> import scipy.sparse as sp
    >>> rows, empty, ptr, idx, val = jagged(sp.csr_matrix([[0, 1.0, 2.0], [0, 0, 0], [3.0, 0, 0]]))
    >>> rows.tolist(), empty.tolist(), ptr.tolist(), idx.tolist(), val.tolist()
    ([0, 2], [1], [0, 2, 3], [1, 0, 2], [1.0, 3.0, 2.0])
    """
    lengths = np.diff(matrix.indptr)
    rows = np.argsort(-lengths, kind="stable")
    rows = rows[lengths[rows] > 0]
    n_pass = int(lengths.max()) if len(rows) else 0
    idx, val, ptr = [], [], [0]
    for k in range(n_pass):
        live = rows[lengths[rows] > k]
        pos = matrix.indptr[live] + k
        idx.append(matrix.indices[pos])
        val.append(matrix.data[pos])
        ptr.append(ptr[-1] + len(live))
    empty = np.flatnonzero(lengths == 0).astype(np.uint64)
    return (rows.astype(np.uint64), empty, np.asarray(ptr, dtype=np.int64), _concat(idx, np.uint32),
            _concat(val, np.float64))


def _concat(parts: list[np.ndarray], dtype) -> np.ndarray:
    return np.concatenate(parts).astype(dtype) if parts else np.zeros(0, dtype=dtype)


def lower(circuit: CompiledCircuit, batch: int) -> Lowered:
    """Specialise a compiled circuit for ``batch`` copies: memory layout, kernels' constants, lowered program.

    Parameters
    ----------
    circuit : CompiledCircuit
    batch : int

    Returns
    -------
    Lowered
    """
    pb = padded_batch(batch)
    n = circuit.n_units
    dyn = circuit.dynamics
    rng = dyn.get("range") or (-np.inf, np.inf)
    out = dyn.get("output_range") or (-np.inf, np.inf)
    cap = dyn.get("input_cap") or np.inf
    dynamic = np.zeros(n, dtype=bool)
    dynamic[circuit.dynamic_units] = True
    late = np.zeros(n, dtype=bool)
    late[circuit.late_clip_units] = True
    clip_early = dynamic & ~late
    clip_early[circuit.bandpass_units] = False
    cm = np.where(dynamic, circuit.cm, np.inf).astype(np.float64)
    inv_cm = np.array([exact_inverse(float(c)) if d else 0.0 for c, d in zip(circuit.cm, dynamic)])
    floor = np.where(dynamic, rng[0], -np.inf).astype(np.float64)
    vmax = np.where(clip_early, np.minimum(circuit.vmax, rng[1]), np.where(dynamic, circuit.vmax, np.inf)) \
        .astype(np.float64)
    de, di = _split_dynamic(circuit, True), _split_dynamic(circuit, False)
    modulated = (np.diff(de[0]) > 0) | (np.diff(di[0]) > 0)
    is_plain = dynamic & ~modulated & (inv_cm != 0.0)
    plain = np.flatnonzero(is_plain)
    we, wi = circuit.we.indptr.astype(np.int64), circuit.wi.indptr.astype(np.int64)
    units = Units(
        dynamic=dynamic, cm=cm, inv_cm=inv_cm, floor=floor, vmax=vmax,
        lo=np.where(dynamic, rng[0], -np.inf).astype(np.float64),
        hi=np.where(dynamic, rng[1], np.inf).astype(np.float64),
        late_clip=circuit.late_clip_units.astype(np.int64),
        plain=np.ascontiguousarray(np.stack([plain * pb, we[plain], we[plain + 1], wi[plain], wi[plain + 1]], axis=1),
                                   dtype=np.int64),
        plain_f=np.ascontiguousarray(np.stack([cm[plain], inv_cm[plain], floor[plain], vmax[plain]], axis=1)),
        other=np.flatnonzero(dynamic & ~is_plain).astype(np.int64),
        early_bp=np.array([i for i in circuit.bandpass_units if not late[i]], dtype=np.int64),
        out_lo=float(out[0]), out_hi=float(out[1]), cap=float(cap),
    )
    dyn_order = np.argsort(circuit.dyn_post, kind="stable")
    synapses = Synapses(
        we, circuit.we.indices.astype(np.uint32), circuit.we.data.astype(np.float64),
        wi, circuit.wi.indices.astype(np.uint32), circuit.wi.data.astype(np.float64),
        *de, *di, *jagged(circuit.we), *jagged(circuit.wi),
        circuit.dyn_post[dyn_order].astype(np.int64), dyn_order.astype(np.int64),
        circuit.dyn_pre[dyn_order].astype(np.int64), circuit.dyn_excitatory[dyn_order].astype(np.bool_),
        np.unique(np.concatenate([circuit.we.indices, circuit.wi.indices, circuit.dyn_pre])).astype(np.int64),
    )
    stages = Stages(circuit.bandpass_units.astype(np.int64), circuit.bandpass_rise.astype(np.float64),
                    circuit.bandpass_fall.astype(np.float64), circuit.reset_units.astype(np.int64),
                    circuit.inj_source.astype(np.int64), circuit.inj_target.astype(np.int64),
                    _aligned(np.repeat(circuit.inj_gain.astype(np.float64), pb)))
    program, size, consts, base = lower_program(circuit, pb)
    layout = Layout(n_units=n, batch=batch, padded=pb, width=tile_width(batch), v0=base["v"], i0=base["i"],
                    wd0=base["wd"], ws0=base["ws"], acc0=base["acc"], n_w=len(circuit.dyn_post),
                    n_out=len(circuit.output_names), steps_per_tick=circuit.steps_per_tick, dt=circuit.dt,
                    token=width_token(tile_width(batch)))
    return Lowered(layout, units, synapses, stages, program, size, (base["c"], consts))

