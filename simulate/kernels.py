"""Compiled kernels of the engine (numba, nopython).

One call advances a whole batch of circuit copies by any number of control ticks. The
step follows docs/language.md ("One step, exactly").

The engine hands the kernels typed records (:class:`Units`, :class:`Synapses`,
:class:`Stages`, :class:`Program`, :class:`State`, :class:`Io`); numba compiles against
the record types, so a field is named where it is used.

Memory. Every per-copy quantity the programs read or write (unit values, applied
currents, modulated weights and their scales, output accumulators, constants, registers)
lives in one flat array ``mem``; an item occupies ``padded`` consecutive slots, one per
copy. The programs are *lowered* per circuit (:mod:`simulate.lowering`): each instruction
holds, per lane, the slot addresses of its destination and operands, so the interpreter
does no operand-mode dispatch and gathers nothing into scratch rows.

Dispatch. The opcode of an instruction is decoded once; its branch loops over the lanes
(and, in a tile, computes all copies of a lane as one vector). The branches are not written
here: :mod:`simulate.dispatch` generates them from the opcode table of :mod:`nwn_dsl.opcodes`
and they are compiled at import (``_instruction``, ``_instruction_tile``), inlined into
:func:`execute`.

Batches. Copies are processed in tiles of a compile-time width ``W`` (one of
:data:`WIDTHS`; a batch is padded to whole tiles, see :func:`simulate.lowering.tile_width`,
and the item stride to an odd number of tiles, see :func:`simulate.lowering.padded_batch`).
The width travels as the type of ``Layout.token`` (a tuple of ``W`` floats), so each width
compiles its own kernels. A tile computes on LLVM vectors of ``W`` float64
(:mod:`simulate.simd`): an item's ``W`` slots are loaded as one value, so there are no loops
over copies, no run-time alias checks, and synaptic accumulators stay in registers. A tile
runs all ticks of a call before the next tile starts, so its working set stays in the cache.
One copy (``W = 1``) runs scalar code over units (synaptic sums in jagged-diagonal passes).

Division. The membrane update divides by the capacitance; where that divisor has a short
significand (neuroWalknet's 4.5 = 9 / 2), tiles compute the correctly rounded quotient by a
multiplication and two fused multiply-adds (:func:`_quotient`, with the proof), which costs
less than a vector division and is bit-identical to it.

Floating-point order is part of the semantics (bit-exact reproduction of reference
implementations): sums run in the compiled order, and no fast-math contraction is used.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import NamedTuple

import numba as nb
import numpy as np
from numba.core.dispatcher import Dispatcher

from nwn_dsl import opcodes

from . import dispatch, simd
from .simd import (
    vabs,
    vadd,
    vand,
    vany,
    vdiv,
    vfma,
    vgt,
    vload,
    vlt,
    vmax,
    vmin,
    vmul,
    vneg,
    vor,
    vselect,
    vsplat,
    vstore,
    vsub,
    vugt,
)

__all__ = ["SOURCES_KEY", "TILE", "TINY", "WIDTHS", "Io", "Layout", "Program", "Stages", "State", "Synapses", "Units",
           "execute", "pick", "run_ticks"]

_JIT = dict(cache=True, error_model="numpy", boundscheck=False, nogil=True)

#: Tile widths of batches (copies processed together, a compile-time vector width each).
WIDTHS = tuple(4 << k for k in range(3))  # 4, 8 and 16: 32 to 128 bytes per item
#: Largest tile (two 64-byte cache lines of float64 per item; a tile of 32 copies works on
#: twice the data, about the whole 2 MB L2 cache of a core, and costs 1.3x more per copy).
TILE = WIDTHS[-1]

#: Smallest normal float64: state updates flush subnormal numbers to a zero of their sign
#: (see :data:`nwn_dsl.opcodes.TINY`).
TINY = opcodes.TINY


def _sources_key() -> int:
    """60 bits of the hash of the sources compiled into these kernels (see :func:`_drop_stale_cache`)."""
    h = hashlib.sha256()
    for module in (opcodes, dispatch, simd):
        h.update(Path(module.__file__).read_bytes())
    h.update(Path(__file__).read_bytes())
    return int(h.hexdigest()[:15], 16)


#: Identity of the sources the kernels are compiled from: this file, the opcode table, the
#: generated dispatch and the vector intrinsics (:mod:`simulate.codegen` writes it into its modules).
SOURCES_KEY = _sources_key()


class Units(NamedTuple):
    """Per-unit constants of the membrane update (see :func:`run_ticks` for the clip folding).

    Attributes
    ----------
    dynamic, plain, plain_f, other, early_bp, late_clip : numpy.ndarray
        Index sets of units by how their step is computed.
    cm, inv_cm : numpy.ndarray
        Membrane constants and their exact inverses (0: divide).
    floor, vmax, lo, hi : numpy.ndarray
        Bounds of the update and of the range clip.
    out_lo, out_hi : float
        Output range.
    cap : float
        Clip of each sign's summed synaptic input.
    """

    dynamic: np.ndarray  # bool [N]: leaky, band-pass and population units
    cm: np.ndarray
    inv_cm: np.ndarray  # 1 / cm rounded, where the exact quotient of :func:`_quotient` holds; else 0
    floor: np.ndarray  # lower bound of the update (range low; -inf for non-dynamic units)
    vmax: np.ndarray  # upper bound of the update (unit max, folded with the range high where allowed)
    lo: np.ndarray  # range clip of step 6
    hi: np.ndarray
    late_clip: np.ndarray  # units clipped after the before_clip program
    plain: np.ndarray  # int64 [P, 5] per plain unit (see _membrane_tile): slot offset, static row ranges
    plain_f: np.ndarray  # float64 [P, 4] per plain unit: cm, inv_cm, floor, vmax
    other: np.ndarray  # the other dynamic units (modulated synapses, or a divided quotient)
    early_bp: np.ndarray  # band-pass units clipped right after their stage
    out_lo: float  # presynaptic output range
    out_hi: float
    cap: float  # input cap of each of the two synaptic sums


class Synapses(NamedTuple):
    """Static synapses (CSR, row = post-synaptic unit, and jagged-diagonal forms) and the modulated ones, by sign.

    Attributes
    ----------
    we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val : numpy.ndarray
        Excitatory and inhibitory CSR matrices.
    je_*, ji_* : numpy.ndarray
        The same in jagged-diagonal form (:func:`simulate.lowering.jagged`) for batches.
    de_*, di_*, d_post, d_k, d_pre, d_exc : numpy.ndarray
        Modulated synapses.
    pre : numpy.ndarray
        Units that are pre-synaptic to anything.
    """

    we_ptr: np.ndarray
    we_idx: np.ndarray
    we_val: np.ndarray
    wi_ptr: np.ndarray
    wi_idx: np.ndarray
    wi_val: np.ndarray
    de_ptr: np.ndarray  # modulated excitatory: row pointers, weight numbers, presynaptic units
    de_k: np.ndarray
    de_pre: np.ndarray
    di_ptr: np.ndarray
    di_k: np.ndarray
    di_pre: np.ndarray
    je_rows: np.ndarray  # the static synapses again, jagged-diagonal (see simulate.lowering.jagged)
    je_empty: np.ndarray  # rows without synapses
    je_ptr: np.ndarray
    je_idx: np.ndarray
    je_val: np.ndarray
    ji_rows: np.ndarray
    ji_empty: np.ndarray
    ji_ptr: np.ndarray
    ji_idx: np.ndarray
    ji_val: np.ndarray
    d_post: np.ndarray  # modulated synapses sorted by postsynaptic unit (stable)
    d_k: np.ndarray
    d_pre: np.ndarray
    d_exc: np.ndarray
    pre: np.ndarray  # units read by any synapse (a tile takes the outputs of these only)


class Stages(NamedTuple):
    """The fixed stages between programs: band-pass, resets, injections.

    Attributes
    ----------
    bp_idx, bp_rise, bp_fall : numpy.ndarray
        Band-pass units and their rates.
    reset_idx : numpy.ndarray
        Units reset where an injection with ``reset`` applies.
    inj_src, inj_tgt, inj_gain : numpy.ndarray
        Injections (``inj_gain`` per copy).
    """

    bp_idx: np.ndarray
    bp_rise: np.ndarray
    bp_fall: np.ndarray
    reset_idx: np.ndarray
    inj_src: np.ndarray
    inj_tgt: np.ndarray
    inj_gain: np.ndarray  # [n_inj * padded]: the gain of injection m in copy c at m * padded + c


class Program(NamedTuple):
    """Lowered instructions.

    ``ops[k]`` runs over ``lanes[k]`` lanes; ``addr[tab[k] + s * lanes[k] + l]`` is slot ``s``
    (0 destination, 1-3 operands, -1 absent) of lane ``l``.

    Attributes
    ----------
    ops, lanes, tab, addr : numpy.ndarray
    bounds : numpy.ndarray
        Where each phase's instructions start and stop.
    """

    ops: np.ndarray
    lanes: np.ndarray
    tab: np.ndarray
    addr: np.ndarray
    bounds: np.ndarray  # start of each phase program plus the end (see PROGRAM_PHASES)


class Layout(NamedTuple):
    """Where the items live in ``mem`` and the sizes of a step.

    Attributes
    ----------
    n_units, batch, padded, width : int
        Units, copies, slots per item (:func:`simulate.lowering.padded_batch`) and tile width.
    v0, i0, wd0, ws0, acc0 : int
        Starts of the values, applied currents, modulated weights, scaled weights and sums.
    n_w, n_out : int
        Modulated weights and outputs.
    steps_per_tick : int
    dt : float
    token : tuple
        :func:`simulate.simd.width_token` of the tile width.
    """

    n_units: int
    batch: int  # real copies
    padded: int  # slots per item (the batch rounded up to an odd number of tiles)
    width: int  # copies per tile
    v0: int  # first slot of the unit values
    i0: int  # applied currents
    wd0: int  # modulated weights
    ws0: int  # their scales
    acc0: int  # output accumulators
    n_w: int
    n_out: int
    steps_per_tick: int
    dt: float
    token: tuple  # ``width`` floats: its type tells the kernels the tile width (simulate.simd)


class State(NamedTuple):
    """The mutable arrays: ``mem`` (all per-copy slots), band-pass state and tile scratch.

    Attributes
    ----------
    mem, aux, bout, g, es, si, acc : numpy.ndarray
    """

    mem: np.ndarray
    aux: np.ndarray  # band-pass integrator [n_bp * padded]
    bout: np.ndarray  # band-pass output before rectification
    g: np.ndarray  # presynaptic outputs of one tile [N, width]
    es: np.ndarray  # excitatory sums (one copy: of every unit; a tile: of one unit at a time)
    si: np.ndarray  # inhibitory sums
    acc: np.ndarray  # one copy: row sums in jagged-diagonal order [N]


class Io(NamedTuple):
    """Inputs written each tick, outputs and recordings (``[tick or step, item, copy]``).

    Attributes
    ----------
    input_idx, inputs : numpy.ndarray
        Input units and their values per tick.
    set_inputs : bool
        Whether ``inputs`` are written (False: the caller set them).
    outputs : numpy.ndarray
    rec_step_idx, rec_step, rec_tick_idx, rec_tick : numpy.ndarray
        Units recorded every step or every tick, and the recordings.
    """

    input_idx: np.ndarray
    inputs: np.ndarray
    set_inputs: bool
    outputs: np.ndarray
    rec_step_idx: np.ndarray
    rec_step: np.ndarray
    rec_tick_idx: np.ndarray
    rec_tick: np.ndarray


@nb.njit(**_JIT)
def pick(c, x, y):
    """``x if c else y``: a call, so generated straight-line code has no branches to compile.

    Examples
    --------
    >>> pick(True, 1.0, 2.0), pick(False, 1.0, 2.0)
    (1.0, 2.0)
    """
    return x if c else y


@nb.njit(inline="always", **_JIT)
def _pick(c, x, y):
    """:func:`pick`, inlined (the interpreter's loops)."""
    return x if c else y


@nb.njit(inline="always", **_JIT)
def _flush(x):
    """``x``, or a zero of its sign when ``x`` is subnormal."""
    return x * 0.0 if abs(x) < TINY else x


@nb.njit(inline="always", **_JIT)
def _slot(addr, t, off):
    """Slot address ``addr[t]`` of copy ``off`` (unsigned: the loops index without wrap-around)."""
    return np.uint64(addr[t]) + off


@nb.njit(inline="always", **_JIT)
def _vflush(x, tok):
    """:func:`_flush` per element."""
    return vselect(vlt(vabs(x), vsplat(TINY, tok)), vmul(x, vsplat(0.0, tok)), x)


#: Numerators outside ``[QUOTIENT_LO, QUOTIENT_HI]`` in magnitude (but not 0, inf or NaN) are
#: divided; see :func:`_quotient`.
QUOTIENT_LO, QUOTIENT_HI = 2.0 ** -900, 2.0 ** 900


@nb.njit(inline="always", **_JIT)
def _quotient(a, c, y, ny, tok):
    """``a / c`` correctly rounded, by a multiplication and two fused corrections.

    Valid for a divisor ``c`` in ``[2**-60, 2**60]`` whose significand has at most 50
    significant bits, with ``y`` = ``1 / c`` rounded and ``ny = -y``
    (:func:`simulate.lowering.exact_inverse` selects such divisors, e.g. 4.5 = 9 * 2**-1).
    Proof: ``q0 = RN(a y)`` is within ``2**-52 |a / c|`` of the quotient; the remainder
    ``r = a - q0 c`` is then exact (its granularity is at least ``2**(e(a) - 52 - s)`` for an
    ``s``-bit divisor), so ``RN(q0 + r y)`` differs from ``a / c`` by at most
    ``2**-105 |a / c|`` before rounding, while a quotient of an ``s``-bit divisor is at least
    ``2**(e(q) - 53 - s)`` from any rounding midpoint: for ``s <= 50`` both round to the same
    number. The code forms ``-r`` (``q0 c - a``, exact as well) and adds ``(-r)(-y)``: the same
    value, and a zero numerator keeps its sign (``-0 / c`` is ``-0``; ``q0 + r y`` gives ``+0``).
    The proof needs normal operands, so a vector with a numerator of magnitude below
    ``2**-900`` (other than zero), above ``2**900``, infinite or NaN is divided.
    """
    q0 = vmul(a, y)
    q1 = vfma(vfma(q0, c, vneg(a)), ny, q0)
    mag = vabs(a)
    if vany(vor(vugt(mag, vsplat(QUOTIENT_HI, tok)),
                vand(vlt(mag, vsplat(QUOTIENT_LO, tok)), vgt(mag, vsplat(0.0, tok))))):
        return vdiv(a, c)
    return q1


def _compile_dispatch() -> tuple:
    """``_instruction`` and ``_instruction_tile``, generated from the opcode table (:mod:`simulate.dispatch`).

    They are inlined into :func:`execute`, which numba caches; they have no file of their own to
    cache against.
    """
    names = {name: getattr(simd, name) for name in simd.__all__}
    names.update(_slot=_slot, pick=_pick, sin=np.sin, cos=np.cos)
    exec(compile(dispatch.interpreter_source(), "<simulate.dispatch>", "exec"), names)  # generated from the table
    jit = {key: value for key, value in _JIT.items() if key != "cache"}
    return (nb.njit(inline="always", **jit)(names["_instruction"]),
            nb.njit(inline="always", **jit)(names["_instruction_tile"]))


_instruction, _instruction_tile = _compile_dispatch()


@nb.njit(**_JIT)
def execute(p, mem, start, stop, off, tok, step, dt):
    """Run instructions ``start:stop`` for every lane and the copies of a tile from ``off``.

    The tile width is ``len(tok)`` (see :func:`simulate.simd.width_token`), a compile-time
    constant: one copy runs scalar lane code, a tile vector code. A store's operands are
    registers (the lowering copies unit values into one first), so no lane of a store reads what
    another lane of it writes.

    Parameters
    ----------
    p : Program
    mem : numpy.ndarray
    start, stop : int
        Instruction range.
    off : int
        First copy of the tile.
    tok : tuple
        Width token.
    step : int
        The neural step (for ``t``).
    dt : float
    """
    ops, lanes, tab, addr = p.ops, p.lanes, p.tab, p.addr
    uoff = np.uint64(off)
    for k in range(start, stop):
        if len(tok) == 1:
            _instruction(ops[k], mem, addr, tab[k], lanes[k], uoff, np.uint64(1), step, dt)
        else:
            _instruction_tile(ops[k], mem, addr, tab[k], lanes[k], uoff, tok, step, dt)


#: Program ranges run between the fixed stages: (first, end) phase of PROGRAM_PHASES.
PHASE_GROUPS = ((0, 1), (1, 2), (2, 5), (5, 6))


@nb.njit(**_JIT)
def _phase(group, p, mem, off, tok, step, dt):
    """Run phase group ``group`` (see :data:`PHASE_GROUPS`) by interpretation.

    :mod:`simulate.codegen` compiles the tile loop again against straight-line versions of
    this function; the loop itself is written once, here.
    """
    if group == 0:
        execute(p, mem, p.bounds[0], p.bounds[1], off, tok, step, dt)
    elif group == 1:
        execute(p, mem, p.bounds[1], p.bounds[2], off, tok, step, dt)
    elif group == 2:
        execute(p, mem, p.bounds[2], p.bounds[5], off, tok, step, dt)
    else:
        execute(p, mem, p.bounds[5], p.bounds[6], off, tok, step, dt)


@nb.njit(inline="always", **_JIT)
def _jagged_sums(rows, empty, ptr, idx, val, g, acc, out):
    """Row sums of a jagged-diagonal matrix into ``out`` (rows without synapses: 0).

    Pass ``k`` adds the ``k``-th synapse of every row that has one; rows are sorted by
    length, so a pass covers a prefix of ``acc`` and each row still sums in column order
    (the first pass adds to 0.0, as a sum starting from zero does).
    """
    if ptr.shape[0] > 1:
        for r in range(ptr[1]):
            acc[r] = 0.0 + val[r] * g[idx[r]]
    for k in range(1, ptr.shape[0] - 1):
        start = ptr[k]
        for r in range(ptr[k + 1] - start):
            acc[r] += val[start + r] * g[idx[start + r]]
    for m in range(empty.shape[0]):
        out[empty[m]] = 0.0
    for r in range(rows.shape[0]):
        out[rows[r]] = acc[r]


@nb.njit(**_JIT)
def _membrane_single(u, s, v, iapp, wdyn, g, es, si, acc):
    """One copy: synaptic sums and membrane update of every unit, vectorized over units.

    Each row sums its static synapses in stored (column) order, then its modulated ones,
    over presynaptic outputs clipped to the output range (``g``, taken before any unit
    changes: the update is synchronous); the two sums are capped separately. Units without
    dynamics (inputs, constants) keep their value.
    """
    n = v.shape[0]
    olo, ohi, cap = u.out_lo, u.out_hi, u.cap
    for i in range(n):
        x = v[i]
        x = olo if olo > x else x
        g[i] = ohi if ohi < x else x
    _jagged_sums(s.je_rows, s.je_empty, s.je_ptr, s.je_idx, s.je_val, g, acc, es)
    _jagged_sums(s.ji_rows, s.ji_empty, s.ji_ptr, s.ji_idx, s.ji_val, g, acc, si)
    for m in range(s.d_post.shape[0]):
        x = wdyn[s.d_k[m]] * g[s.d_pre[m]]
        if s.d_exc[m]:
            es[s.d_post[m]] += x
        else:
            si[s.d_post[m]] += x
    dynamic, cm, floor, vmax = u.dynamic, u.cm, u.floor, u.vmax
    for i in range(n):
        e_sum = es[i]
        e_sum = cap if cap < e_sum else e_sum
        i_sum = si[i]
        i_sum = cap if cap < i_sum else i_sum
        x = v[i]
        y = _flush(x + (((-x) + (e_sum + (-i_sum))) + iapp[i]) / cm[i])
        y = floor[i] if floor[i] > y else y
        y = vmax[i] if vmax[i] < y else y
        v[i] = y if dynamic[i] else x


@nb.njit(**_JIT)
def _membrane_tile(u, s, mem, lay, off, tok, g):
    """The membrane update of one tile of ``W = len(tok)`` copies (as :func:`_membrane_single`).

    The outputs ``g`` (``[N * W]``) of the presynaptic units are taken first (the update is
    synchronous); then each unit sums its synapses into two vector accumulators, which stay
    in registers, and is updated, ``W`` copies at a time. Units are independent here, so
    they run in two lists: the *plain* ones (only static synapses, an exact quotient; one
    record of row ranges and one of constants each, no branches) and the few others.
    """
    w = len(tok)
    pb = lay.padded
    v0, i0, wd0 = lay.v0 + off, lay.i0 + off, lay.wd0 + off
    olo, ohi, cap = vsplat(u.out_lo, tok), vsplat(u.out_hi, tok), vsplat(u.cap, tok)
    for m in range(s.pre.shape[0]):
        i = s.pre[m]
        vstore(g, i * w, vmin(vmax(vload(mem, v0 + i * pb, tok), olo), ohi))
    zero = vsplat(0.0, tok)
    uw = np.uint64(w)
    plain, pf = u.plain, u.plain_f
    for m in range(plain.shape[0]):
        j = plain[m, 0]
        er = zero
        for k in range(np.uint64(plain[m, 1]), np.uint64(plain[m, 2])):
            er = vadd(er, vmul(vsplat(s.we_val[k], tok), vload(g, s.we_idx[k] * uw, tok)))
        ir = zero
        for k in range(np.uint64(plain[m, 3]), np.uint64(plain[m, 4])):
            ir = vadd(ir, vmul(vsplat(s.wi_val[k], tok), vload(g, s.wi_idx[k] * uw, tok)))
        x = vload(mem, v0 + j, tok)
        drive = vadd(vadd(vneg(x), vadd(vmin(er, cap), vneg(vmin(ir, cap)))), vload(mem, i0 + j, tok))
        inv = pf[m, 1]
        q = _quotient(drive, vsplat(pf[m, 0], tok), vsplat(inv, tok), vsplat(-inv, tok), tok)
        y = _vflush(vadd(x, q), tok)
        vstore(mem, v0 + j, vmin(vmax(y, vsplat(pf[m, 2], tok)), vsplat(pf[m, 3], tok)))
    for m in range(u.other.shape[0]):
        i = u.other[m]
        er = zero
        for k in range(np.uint64(s.we_ptr[i]), np.uint64(s.we_ptr[i + 1])):
            er = vadd(er, vmul(vsplat(s.we_val[k], tok), vload(g, s.we_idx[k] * uw, tok)))
        for k in range(s.de_ptr[i], s.de_ptr[i + 1]):
            er = vadd(er, vmul(vload(mem, wd0 + s.de_k[k] * pb, tok), vload(g, s.de_pre[k] * w, tok)))
        ir = zero
        for k in range(np.uint64(s.wi_ptr[i]), np.uint64(s.wi_ptr[i + 1])):
            ir = vadd(ir, vmul(vsplat(s.wi_val[k], tok), vload(g, s.wi_idx[k] * uw, tok)))
        for k in range(s.di_ptr[i], s.di_ptr[i + 1]):
            ir = vadd(ir, vmul(vload(mem, wd0 + s.di_k[k] * pb, tok), vload(g, s.di_pre[k] * w, tok)))
        x = vload(mem, v0 + i * pb, tok)
        drive = vadd(vadd(vneg(x), vadd(vmin(er, cap), vneg(vmin(ir, cap)))), vload(mem, i0 + i * pb, tok))
        inv = u.inv_cm[i]
        if inv != 0.0:
            q = _quotient(drive, vsplat(u.cm[i], tok), vsplat(inv, tok), vsplat(-inv, tok), tok)
        else:
            q = vdiv(drive, vsplat(u.cm[i], tok))
        y = _vflush(vadd(x, q), tok)
        vstore(mem, v0 + i * pb, vmin(vmax(y, vsplat(u.floor[i], tok)), vsplat(u.vmax[i], tok)))


@nb.njit(**_JIT)
def _clip(mem, units, lo_u, hi_u, base, pb, tok):
    """Clip the listed units to their range."""
    for m in range(units.shape[0]):
        i = units[m]
        if len(tok) == 1:
            x = mem[base + i * pb]
            x = lo_u[i] if lo_u[i] > x else x
            mem[base + i * pb] = hi_u[i] if hi_u[i] < x else x
        else:
            x = vmax(vload(mem, base + i * pb, tok), vsplat(lo_u[i], tok))
            vstore(mem, base + i * pb, vmin(x, vsplat(hi_u[i], tok)))


@nb.njit(**_JIT)
def _bandpass(st, stages, mem, base, pb, off, tok):
    """Band-pass stage of step 4 on the tile's copies."""
    for m in range(stages.bp_idx.shape[0]):
        j = base + stages.bp_idx[m] * pb
        rise = stages.bp_rise[m]
        fall = stages.bp_fall[m]
        if len(tok) == 1:
            a_prev = st.aux[m]
            a_new = _flush(a_prev + st.bout[m])
            k_leak = rise if a_new > a_prev else fall
            y = _flush(mem[j] - k_leak * a_new)
            st.aux[m] = a_new
            st.bout[m] = y
            mem[j] = y if y > 0.0 else 0.0
        else:
            q = m * pb + off
            a_prev = vload(st.aux, q, tok)
            a_new = _vflush(vadd(a_prev, vload(st.bout, q, tok)), tok)
            k_leak = vselect(vgt(a_new, a_prev), vsplat(rise, tok), vsplat(fall, tok))
            y = _vflush(vsub(vload(mem, j, tok), vmul(k_leak, a_new)), tok)
            vstore(st.aux, q, a_new)
            vstore(st.bout, q, y)
            vstore(mem, j, vselect(vgt(y, vsplat(0.0, tok)), y, vsplat(0.0, tok)))


@nb.njit(**_JIT)
def _injections(stages, mem, base, pb, off, tok):
    """Resets, then the injections in their exact order (steps 10-11); gains are per copy."""
    for m in range(stages.reset_idx.shape[0]):
        j = base + stages.reset_idx[m] * pb
        if len(tok) == 1:
            mem[j] = 0.0
        else:
            vstore(mem, j, vsplat(0.0, tok))
    for m in range(stages.inj_src.shape[0]):
        src = base + stages.inj_src[m] * pb
        tgt = base + stages.inj_tgt[m] * pb
        if len(tok) == 1:
            mem[tgt] = mem[tgt] + stages.inj_gain[m * pb + off] * mem[src]
        else:
            gain = vload(stages.inj_gain, m * pb + off, tok)
            vstore(mem, tgt, vadd(vload(mem, tgt, tok), vmul(gain, vload(mem, src, tok))))


@nb.njit(**_JIT)
def _fill(mem, start, count, pb, off, value, tok):
    """Set ``count`` items from slot ``start`` to ``value`` in the tile's copies."""
    for k in range(count):
        j = start + k * pb + off
        if len(tok) == 1:
            mem[j] = value
        else:
            vstore(mem, j, vsplat(value, tok))


@nb.njit(**_JIT)
def _run_tile(n_ticks, step, off, tok, u, s, stages, prog, lay, st, io):
    """All ticks of one tile (copies ``off .. off + len(tok) - 1``); returns the step count."""
    mem = st.mem
    pb = lay.padded
    v0 = lay.v0
    bounds = prog.bounds
    live = min(len(tok), lay.batch - off)  # copies of the tile that are real (not padding)
    n = lay.n_units
    v_single = mem[v0:v0 + n]
    i_single = mem[lay.i0:lay.i0 + n]
    wd_single = mem[lay.wd0:lay.wd0 + lay.n_w]
    g, es, si = st.g.reshape(st.g.size), st.es.reshape(st.es.size), st.si.reshape(st.si.size)
    step_record = 0
    for tick in range(n_ticks):
        if io.set_inputs:
            for m in range(io.input_idx.shape[0]):
                j = v0 + io.input_idx[m] * pb + off
                for e in range(live):
                    mem[j + e] = io.inputs[tick, m, off + e]
        for _sub in range(lay.steps_per_tick):
            step += 1
            # 1-2: pre phase (currents, clamps, conditions, population codes, weights)
            _fill(mem, lay.ws0, lay.n_w, pb, off, 1.0, tok)
            if bounds[1] > bounds[0]:
                _phase(0, prog, mem, off, tok, step, lay.dt)
            # 3-4: synaptic sums, membrane update, floor and unit bound, band-pass stage
            if len(tok) == 1:
                _membrane_single(u, s, v_single, i_single, wd_single, g, es, si, st.acc)
            else:
                _membrane_tile(u, s, mem, lay, off, tok, g)
            _bandpass(st, stages, mem, v0 + off, pb, off, tok)
            # 5-7: before_clip, range clip, after_clip
            _clip(mem, u.early_bp, u.lo, u.hi, v0 + off, pb, tok)
            if bounds[2] > bounds[1]:
                _phase(1, prog, mem, off, tok, step, lay.dt)
            _clip(mem, u.late_clip, u.lo, u.hi, v0 + off, pb, tok)
            # after_clip, outputs, post
            if bounds[5] > bounds[2]:
                _phase(2, prog, mem, off, tok, step, lay.dt)
            # 10-11: injections in their exact order, then after_injections
            _injections(stages, mem, v0 + off, pb, off, tok)
            if bounds[6] > bounds[5]:
                _phase(3, prog, mem, off, tok, step, lay.dt)
            if io.rec_step.shape[0] > 0:
                for m in range(io.rec_step_idx.shape[0]):
                    j = v0 + io.rec_step_idx[m] * pb + off
                    for e in range(live):
                        io.rec_step[step_record, m, off + e] = mem[j + e]
                step_record += 1
        for o in range(lay.n_out):
            j = lay.acc0 + o * pb + off
            for e in range(live):
                io.outputs[tick, o, off + e] = mem[j + e]
        _fill(mem, lay.acc0, lay.n_out, pb, off, 0.0, tok)
        if io.rec_tick.shape[0] > 0:
            for m in range(io.rec_tick_idx.shape[0]):
                j = v0 + io.rec_tick_idx[m] * pb + off
                for e in range(live):
                    io.rec_tick[tick, m, off + e] = mem[j + e]
    return step


@nb.njit(**_JIT)
def run_ticks(n_ticks, step, u, s, stages, prog, lay, st, io):
    """Advance every copy by ``n_ticks`` control ticks.

    The range clip of step 6 is folded into the membrane update (``u.vmax`` already holds the
    smaller of the unit bound and the range) for every unit that neither passes the band-pass
    stage nor is written or read by a before_clip condition; the other band-pass units
    (``early_bp``) are clipped right after their stage, and the ``late_clip`` units after the
    before_clip conditions. The result is the same as clipping every unit after the before_clip
    phase (docs/language.md, "The exact semantics of a step").

    Parameters
    ----------
    n_ticks : int
    step : int
        Neural steps done so far.
    u, s, stages, prog, lay, st, io
        :class:`Units`, :class:`Synapses`, :class:`Stages`, :class:`Program`, :class:`Layout`,
        :class:`State`, :class:`Io` of the lowered circuit.

    Returns
    -------
    int
        The new step count.
    """
    end = step
    for off in range(0, lay.batch, len(lay.token)):
        end = _run_tile(n_ticks, step, off, lay.token, u, s, stages, prog, lay, st, io)
    return end


@nb.njit(**_JIT)
def _compiled_sources_key():
    """:data:`SOURCES_KEY` as it was when the cached kernels were compiled."""
    return SOURCES_KEY


def _drop_stale_cache() -> None:
    """Forget the cached machine code of this module when it was compiled from other sources.

    numba's cache checks the time stamp of this file only, while the opcode table, the dispatch
    generator and the vector intrinsics are compiled in from other files: a change there would
    otherwise keep running the old code. ``recompile()`` empties a dispatcher's cache index.
    """
    if _compiled_sources_key() == SOURCES_KEY:
        return
    for value in list(globals().values()):
        if isinstance(value, Dispatcher) and value.py_func.__module__ == __name__:
            value.recompile()


_drop_stale_cache()
