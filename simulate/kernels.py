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

Batches. Copies are processed in tiles of :data:`TILE` (one copy: a tile of one). A tile
runs all ticks of a call before the next tile starts, so its working set stays in the
cache; the inner loop over the tile's copies has a constant trip count and vectorizes.
One copy runs the membrane update vectorized over units instead.

Floating-point order is part of the semantics (bit-exact reproduction of reference
implementations): sums run in the compiled order, and no fast-math contraction is used.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from nwn_dsl import bytecode as bc

_JIT = dict(cache=True, error_model="numpy", boundscheck=False, nogil=True)

#: Largest tile: copies processed together (a larger batch is padded to a multiple of it).
TILE = 4 * 8  # four 64-byte cache lines of float64 per unit and tile

LOAD_STEP, LOAD_TIME = bc.LOAD_STEP, bc.LOAD_TIME
ADD, SUB, MUL, DIV, MIN, MAX = bc.ADD, bc.SUB, bc.MUL, bc.DIV, bc.MIN, bc.MAX
LT, LE, GT, GE, EQ, NE, AND, OR = bc.LT, bc.LE, bc.GT, bc.GE, bc.EQ, bc.NE, bc.AND, bc.OR
NEG, ABS, NOT, SIN, COS, COPY = bc.NEG, bc.ABS, bc.NOT, bc.SIN, bc.COS, bc.COPY
WHERE, CLIP = bc.WHERE, bc.CLIP
STORE_V, SCALE_W, STORE_W, ACC = bc.STORE_V, bc.SCALE_W, bc.STORE_W, bc.ACC
#: Smallest normal float64. Decaying states end up a few units of the last place above zero,
#: where ``x - x / cm`` rounds back to ``x`` forever; such subnormal numbers cost about a
#: hundred times a normal operation on x86, so state updates flush them to a zero of the
#: same sign (as the CPU's flush-to-zero mode would, but portable and explicit).
TINY = float(np.finfo(np.float64).tiny)


class Units(NamedTuple):
    """Per-unit constants of the membrane update (see :func:`run_ticks` for the clip folding)."""

    dynamic: np.ndarray  # bool [N]: leaky, band-pass and population units
    cm: np.ndarray
    floor: np.ndarray  # lower bound of the update (range low; -inf for non-dynamic units)
    vmax: np.ndarray  # upper bound of the update (unit max, folded with the range high where allowed)
    lo: np.ndarray  # range clip of step 6
    hi: np.ndarray
    late_clip: np.ndarray  # units clipped after the before_clip program
    early_bp: np.ndarray  # band-pass units clipped right after their stage
    out_lo: float  # presynaptic output range
    out_hi: float
    cap: float  # input cap of each of the two synaptic sums


class Synapses(NamedTuple):
    """Static synapses (CSR, row = postsynaptic unit) and the modulated ones, by sign."""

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
    je_ptr: np.ndarray
    je_idx: np.ndarray
    je_val: np.ndarray
    ji_rows: np.ndarray
    ji_ptr: np.ndarray
    ji_idx: np.ndarray
    ji_val: np.ndarray
    d_post: np.ndarray  # modulated synapses sorted by postsynaptic unit (stable)
    d_k: np.ndarray
    d_pre: np.ndarray
    d_exc: np.ndarray


class Stages(NamedTuple):
    """The fixed stages between programs: band-pass, resets, injections."""

    bp_idx: np.ndarray
    bp_rise: np.ndarray
    bp_fall: np.ndarray
    reset_idx: np.ndarray
    inj_src: np.ndarray
    inj_tgt: np.ndarray
    inj_gain: np.ndarray


class Program(NamedTuple):
    """Lowered instructions: ``ops[k]`` over ``lanes[k]`` lanes; ``addr[tab[k] + s * lanes[k] + l]``
    is slot ``s`` (0 destination, 1-3 operands, -1 absent) of lane ``l``."""

    ops: np.ndarray
    lanes: np.ndarray
    tab: np.ndarray
    addr: np.ndarray
    bounds: np.ndarray  # start of each phase program plus the end (see PROGRAM_PHASES)


class Layout(NamedTuple):
    """Where the items live in ``mem`` and the sizes of a step."""

    n_units: int
    batch: int  # real copies
    padded: int  # slots per item (batch rounded up to whole tiles)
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


class State(NamedTuple):
    """Mutable arrays: ``mem`` (all per-copy slots), band-pass state and tile scratch."""

    mem: np.ndarray
    aux: np.ndarray  # band-pass integrator [n_bp * padded]
    bout: np.ndarray  # band-pass output before rectification
    g: np.ndarray  # presynaptic outputs of one tile [N, width]
    es: np.ndarray  # excitatory sums (one copy: of every unit; a tile: of one unit at a time)
    si: np.ndarray  # inhibitory sums
    acc: np.ndarray  # one copy: row sums in jagged-diagonal order [N]


class Io(NamedTuple):
    """Inputs written each tick, outputs and recordings (``[tick or step, item, copy]``)."""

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
    """``x if c else y``: a call, so generated straight-line code has no branches to compile."""
    return x if c else y


@nb.njit(inline="always", **_JIT)
def _flush(x):
    """``x``, or a zero of its sign when ``x`` is subnormal."""
    return x * 0.0 if abs(x) < TINY else x


@nb.njit(inline="always", **_JIT)
def _lane(op, mem, d, a, b, c, mask, w, x):
    """One lane of one instruction over ``w`` copies; ``d, a, b, c`` are slot addresses (unsigned,
    so the loops index without wrap-around and vectorize), ``x`` the value of step or time."""
    if op < 30:
        if op == ADD:
            for e in range(w):
                mem[d + e] = mem[a + e] + mem[b + e]
        elif op == SUB:
            for e in range(w):
                mem[d + e] = mem[a + e] - mem[b + e]
        elif op == MUL:
            for e in range(w):
                mem[d + e] = mem[a + e] * mem[b + e]
        elif op == DIV:
            for e in range(w):
                mem[d + e] = mem[a + e] / mem[b + e]
        elif op == MIN:
            for e in range(w):
                mem[d + e] = mem[b + e] if mem[b + e] < mem[a + e] else mem[a + e]
        elif op == MAX:
            for e in range(w):
                mem[d + e] = mem[b + e] if mem[b + e] > mem[a + e] else mem[a + e]
        elif op == LT:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] < mem[b + e] else 0.0
        elif op == LE:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] <= mem[b + e] else 0.0
        elif op == GT:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] > mem[b + e] else 0.0
        elif op == GE:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] >= mem[b + e] else 0.0
        elif op == EQ:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] == mem[b + e] else 0.0
        elif op == NE:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] != mem[b + e] else 0.0
        elif op == AND:
            for e in range(w):
                mem[d + e] = 1.0 if (mem[a + e] != 0.0 and mem[b + e] != 0.0) else 0.0
        elif op == OR:
            for e in range(w):
                mem[d + e] = 1.0 if (mem[a + e] != 0.0 or mem[b + e] != 0.0) else 0.0
        else:  # LOAD_STEP, LOAD_TIME
            for e in range(w):
                mem[d + e] = x
    elif op < 40:
        if op == NEG:
            for e in range(w):
                mem[d + e] = -mem[a + e]
        elif op == ABS:
            for e in range(w):
                mem[d + e] = abs(mem[a + e])
        elif op == NOT:
            for e in range(w):
                mem[d + e] = 1.0 if mem[a + e] == 0.0 else 0.0
        elif op == SIN:
            for e in range(w):
                mem[d + e] = np.sin(mem[a + e])
        elif op == COS:
            for e in range(w):
                mem[d + e] = np.cos(mem[a + e])
        else:
            for e in range(w):
                mem[d + e] = mem[a + e]
    elif op == WHERE:
        for e in range(w):
            mem[d + e] = mem[b + e] if mem[a + e] != 0.0 else mem[c + e]
    elif op == CLIP:
        for e in range(w):
            y = mem[a + e]
            lo = mem[b + e]
            hi = mem[c + e]
            y = lo if lo > y else y
            mem[d + e] = hi if hi < y else y
    elif mask < 0:  # stores: a = value, mask = condition slot (absent: -1), c = scale of a weight
        if op == STORE_V:
            for e in range(w):
                mem[d + e] = mem[a + e]
        elif op == SCALE_W:
            for e in range(w):
                mem[d + e] = mem[d + e] * mem[a + e]
        elif op == STORE_W:
            for e in range(w):
                mem[d + e] = mem[a + e] * mem[c + e]
        else:
            for e in range(w):
                mem[d + e] = mem[d + e] + mem[a + e]
    else:
        m = np.uint64(mask)
        for e in range(w):
            if mem[m + e] == 0.0:
                continue
            if op == STORE_V:
                mem[d + e] = mem[a + e]
            elif op == SCALE_W:
                mem[d + e] = mem[d + e] * mem[a + e]
            elif op == STORE_W:
                mem[d + e] = mem[a + e] * mem[c + e]
            else:
                mem[d + e] = mem[d + e] + mem[a + e]


@nb.njit(**_JIT)
def execute(p, mem, start, stop, off, w, step, dt):
    """Run instructions ``start:stop`` for every lane and the ``w`` copies of a tile from ``off``.

    A store's operands are registers (the lowering copies unit values into one first), so
    no lane of a store reads what another lane of it writes. One copy (``w == 1``) gets its
    own instance of the lane code, without loops over copies.
    """
    ops, lanes, tab, addr = p.ops, p.lanes, p.tab, p.addr
    uoff = np.uint64(off)
    uw = np.uint64(w)
    one = np.uint64(1)
    for k in range(start, stop):
        op = ops[k]
        n = lanes[k]
        t = tab[k]
        x = float(step) if op == LOAD_STEP else step * dt
        for lane in range(n):
            d = np.uint64(addr[t + lane]) + uoff
            a = np.uint64(addr[t + n + lane]) + uoff
            b = np.uint64(addr[t + 2 * n + lane]) + uoff
            c = np.uint64(addr[t + 3 * n + lane]) + uoff
            mask = addr[t + 2 * n + lane]
            if mask >= 0:
                mask += off
            if w == 1:
                _lane(op, mem, d, a, b, c, mask, one, x)
            else:
                _lane(op, mem, d, a, b, c, mask, uw, x)


#: Program ranges run between the fixed stages: (first, end) phase of PROGRAM_PHASES.
PHASE_GROUPS = ((0, 1), (1, 2), (2, 5), (5, 6))


@nb.njit(**_JIT)
def _phase(group, p, mem, off, w, step, dt):
    """Run phase group ``group`` (see :data:`PHASE_GROUPS`) by interpretation.

    :mod:`simulate.codegen` compiles the tile loop again against straight-line versions of
    this function; the loop itself is written once, here.
    """
    if group == 0:
        execute(p, mem, p.bounds[0], p.bounds[1], off, w, step, dt)
    elif group == 1:
        execute(p, mem, p.bounds[1], p.bounds[2], off, w, step, dt)
    elif group == 2:
        execute(p, mem, p.bounds[2], p.bounds[5], off, w, step, dt)
    else:
        execute(p, mem, p.bounds[5], p.bounds[6], off, w, step, dt)


@nb.njit(inline="always", **_JIT)
def _jagged_sums(rows, ptr, idx, val, g, acc, out):
    """Row sums of a jagged-diagonal matrix into ``out`` (rows without synapses: 0).

    Pass ``k`` adds the ``k``-th synapse of every row that has one; rows are sorted by
    length, so a pass covers a prefix of ``acc`` and each row still sums in column order.
    """
    n_rows = rows.shape[0]
    for r in range(n_rows):
        acc[r] = 0.0
    for k in range(ptr.shape[0] - 1):
        start = ptr[k]
        for r in range(ptr[k + 1] - start):
            acc[r] += val[start + r] * g[idx[start + r]]
    for i in range(out.shape[0]):
        out[i] = 0.0
    for r in range(n_rows):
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
    _jagged_sums(s.je_rows, s.je_ptr, s.je_idx, s.je_val, g, acc, es)
    _jagged_sums(s.ji_rows, s.ji_ptr, s.ji_idx, s.ji_val, g, acc, si)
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
def _membrane_tile(u, s, mem, lay, off, w, g, es, si):
    """The membrane update of one tile of ``w`` copies (as :func:`_membrane_single`).

    Copies are the inner loop; it runs over array views so that it vectorizes. The outputs
    ``g`` are taken for all units first (the update is synchronous); then each unit's sums
    (in the first row of ``es`` and ``si``, which stays in the cache) and its update follow.
    """
    n = lay.n_units
    pb = lay.padded
    v0, i0, wd0 = lay.v0 + off, lay.i0 + off, lay.wd0 + off
    olo, ohi, cap = u.out_lo, u.out_hi, u.cap
    for i in range(n):
        vr = mem[v0 + i * pb:v0 + i * pb + w]
        gr = g[i]
        for e in range(w):
            x = vr[e]
            x = olo if olo > x else x
            gr[e] = ohi if ohi < x else x
    dynamic = u.dynamic
    er = es[0]
    ir = si[0]
    for i in range(n):
        if not dynamic[i]:
            continue
        for e in range(w):
            er[e] = 0.0
            ir[e] = 0.0
        for k in range(s.we_ptr[i], s.we_ptr[i + 1]):
            gj = g[s.we_idx[k]]
            wk = s.we_val[k]
            for e in range(w):
                er[e] += wk * gj[e]
        for k in range(s.de_ptr[i], s.de_ptr[i + 1]):
            gj = g[s.de_pre[k]]
            wr = mem[wd0 + s.de_k[k] * pb:wd0 + s.de_k[k] * pb + w]
            for e in range(w):
                er[e] += wr[e] * gj[e]
        for k in range(s.wi_ptr[i], s.wi_ptr[i + 1]):
            gj = g[s.wi_idx[k]]
            wk = s.wi_val[k]
            for e in range(w):
                ir[e] += wk * gj[e]
        for k in range(s.di_ptr[i], s.di_ptr[i + 1]):
            gj = g[s.di_pre[k]]
            wr = mem[wd0 + s.di_k[k] * pb:wd0 + s.di_k[k] * pb + w]
            for e in range(w):
                ir[e] += wr[e] * gj[e]
        c = u.cm[i]
        lo = u.floor[i]
        hi = u.vmax[i]
        vr = mem[v0 + i * pb:v0 + i * pb + w]
        cr = mem[i0 + i * pb:i0 + i * pb + w]
        for e in range(w):
            e_sum = er[e]
            e_sum = cap if cap < e_sum else e_sum
            i_sum = ir[e]
            i_sum = cap if cap < i_sum else i_sum
            x = vr[e]
            y = _flush(x + (((-x) + (e_sum + (-i_sum))) + cr[e]) / c)
            y = lo if lo > y else y
            vr[e] = hi if hi < y else y


@nb.njit(**_JIT)
def _clip(mem, units, lo_u, hi_u, base, pb, w):
    """Clip the listed units to their range."""
    for m in range(units.shape[0]):
        i = units[m]
        lo = lo_u[i]
        hi = hi_u[i]
        vr = mem[base + i * pb:base + i * pb + w]
        for e in range(w):
            x = vr[e]
            x = lo if lo > x else x
            vr[e] = hi if hi < x else x


@nb.njit(**_JIT)
def _bandpass(st, stages, mem, base, pb, off, w):
    """Band-pass stage of step 4 on the tile's copies."""
    for m in range(stages.bp_idx.shape[0]):
        j = base + stages.bp_idx[m] * pb
        vr = mem[j:j + w]
        ar = st.aux[m * pb + off:m * pb + off + w]
        br = st.bout[m * pb + off:m * pb + off + w]
        rise = stages.bp_rise[m]
        fall = stages.bp_fall[m]
        for e in range(w):
            a_prev = ar[e]
            a_new = _flush(a_prev + br[e])
            k_leak = rise if a_new > a_prev else fall
            y = _flush(vr[e] - k_leak * a_new)
            ar[e] = a_new
            br[e] = y
            vr[e] = y if y > 0.0 else 0.0


@nb.njit(**_JIT)
def _injections(stages, mem, base, pb, w):
    """Resets, then the injections in their exact order (steps 10-11)."""
    for m in range(stages.reset_idx.shape[0]):
        j = base + stages.reset_idx[m] * pb
        vr = mem[j:j + w]
        for e in range(w):
            vr[e] = 0.0
    for m in range(stages.inj_src.shape[0]):
        j = base + stages.inj_src[m] * pb
        src = mem[j:j + w]
        j = base + stages.inj_tgt[m] * pb
        tgt = mem[j:j + w]
        gain = stages.inj_gain[m]
        for e in range(w):
            tgt[e] = tgt[e] + gain * src[e]


@nb.njit(**_JIT)
def _run_tile(n_ticks, step, off, w, u, s, stages, prog, lay, st, io):
    """All ticks of one tile (copies ``off .. off + w - 1``); returns the step count."""
    mem = st.mem
    pb = lay.padded
    v0 = lay.v0
    bounds = prog.bounds
    live = min(w, lay.batch - off)  # copies of the tile that are real (not padding)
    single = lay.padded == 1
    n = lay.n_units
    v_single = mem[v0:v0 + n]
    i_single = mem[lay.i0:lay.i0 + n]
    wd_single = mem[lay.wd0:lay.wd0 + lay.n_w]
    g_single, es_single, si_single = st.g.reshape(st.g.size), st.es.reshape(st.g.size), st.si.reshape(st.g.size)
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
            for k in range(lay.n_w):
                j = lay.ws0 + k * pb + off
                for e in range(w):
                    mem[j + e] = 1.0
            if bounds[1] > bounds[0]:
                _phase(0, prog, mem, off, w, step, lay.dt)
            # 3-4: synaptic sums, membrane update, floor and unit bound, band-pass stage
            if single:
                _membrane_single(u, s, v_single, i_single, wd_single, g_single, es_single, si_single, st.acc)
            else:
                _membrane_tile(u, s, mem, lay, off, w, st.g, st.es, st.si)
            _bandpass(st, stages, mem, v0 + off, pb, off, w)
            # 5-7: before_clip, range clip, after_clip
            _clip(mem, u.early_bp, u.lo, u.hi, v0 + off, pb, w)
            if bounds[2] > bounds[1]:
                _phase(1, prog, mem, off, w, step, lay.dt)
            _clip(mem, u.late_clip, u.lo, u.hi, v0 + off, pb, w)
            # after_clip, outputs, post
            if bounds[5] > bounds[2]:
                _phase(2, prog, mem, off, w, step, lay.dt)
            # 10-11: injections in their exact order, then after_injections
            _injections(stages, mem, v0 + off, pb, w)
            if bounds[6] > bounds[5]:
                _phase(3, prog, mem, off, w, step, lay.dt)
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
            for e in range(w):
                mem[j + e] = 0.0
        if io.rec_tick.shape[0] > 0:
            for m in range(io.rec_tick_idx.shape[0]):
                j = v0 + io.rec_tick_idx[m] * pb + off
                for e in range(live):
                    io.rec_tick[tick, m, off + e] = mem[j + e]
    return step


@nb.njit(**_JIT)
def run_ticks(n_ticks, step, u, s, stages, prog, lay, st, io):
    """Advance every copy by ``n_ticks`` control ticks; return the new step count.

    The range clip of step 6 is folded into the membrane update (``u.vmax`` already holds the
    smaller of the unit bound and the range) for every unit that neither passes the band-pass
    stage nor is written or read by a before_clip condition; the other band-pass units
    (``early_bp``) are clipped right after their stage, and the ``late_clip`` units after the
    before_clip conditions. The result is the same as clipping every unit after the
    before_clip phase.
    """
    end = step
    for off in range(0, lay.padded, lay.width):
        end = _run_tile(n_ticks, step, off, lay.width, u, s, stages, prog, lay, st, io)
    return end


__all__ = ["Io", "Layout", "Program", "Stages", "State", "Synapses", "TILE", "TINY", "Units", "execute",
           "run_ticks"]
