"""Compiled kernels of the engine (numba, nopython).

One call advances a whole batch of circuit copies by any number of control ticks. The
step follows docs/language.md ("One step, exactly"); the bytecode interpreter executes
each instruction over all its lanes (instances) and all batch copies in one loop, so the
cost of dispatch is paid once per instruction, not once per unit.

Floating-point order is part of the semantics (bit-exact reproduction of reference
implementations): sums run in the compiled order, and no fast-math contraction is used.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from nwn_dsl import bytecode as bc

_JIT = dict(cache=True, error_model="numpy", boundscheck=False, nogil=True)

LOAD_STEP, LOAD_TIME = bc.LOAD_STEP, bc.LOAD_TIME
ADD, SUB, MUL, DIV, MIN, MAX = bc.ADD, bc.SUB, bc.MUL, bc.DIV, bc.MIN, bc.MAX
LT, LE, GT, GE, EQ, NE, AND, OR = bc.LT, bc.LE, bc.GT, bc.GE, bc.EQ, bc.NE, bc.AND, bc.OR
NEG, ABS, NOT, SIN, COS, WHERE, CLIP = bc.NEG, bc.ABS, bc.NOT, bc.SIN, bc.COS, bc.WHERE, bc.CLIP
STORE_V, STORE_IAPP, SCALE_W, STORE_W, ACC = bc.STORE_V, bc.STORE_IAPP, bc.SCALE_W, bc.STORE_W, bc.ACC
REG, VALUE, CONST = bc.REG, bc.VALUE, bc.CONST
#: From this many values per instruction on, arithmetic runs on array views (vectorized loops).
VIEW_MIN = 64
#: Smallest normal float64. Decaying states end up a few units of the last place above zero,
#: where ``x - x / cm`` rounds back to ``x`` forever; such subnormal numbers cost about a
#: hundred times a normal operation on x86, so state updates flush them to a zero of the
#: same sign (as the CPU's flush-to-zero mode would, but portable and explicit).
TINY = float(np.finfo(np.float64).tiny)


@nb.njit(inline="always", **_JIT)
def _flush(x):
    """``x``, or a zero of its sign when ``x`` is subnormal."""
    return x * 0.0 if -TINY < x < TINY else x


@nb.njit(inline="always", **_JIT)
def _binary(op, out, oo, x, xo, y, yo, n):
    """``out[oo:] = x[xo:] OP y[yo:]`` for ``n`` elements."""
    if op == ADD:
        for e in range(n):
            out[oo + e] = x[xo + e] + y[yo + e]
    elif op == SUB:
        for e in range(n):
            out[oo + e] = x[xo + e] - y[yo + e]
    elif op == MUL:
        for e in range(n):
            out[oo + e] = x[xo + e] * y[yo + e]
    elif op == DIV:
        for e in range(n):
            out[oo + e] = x[xo + e] / y[yo + e]
    elif op == MIN:
        for e in range(n):
            out[oo + e] = y[yo + e] if y[yo + e] < x[xo + e] else x[xo + e]
    elif op == MAX:
        for e in range(n):
            out[oo + e] = y[yo + e] if y[yo + e] > x[xo + e] else x[xo + e]
    elif op == LT:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] < y[yo + e] else 0.0
    elif op == LE:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] <= y[yo + e] else 0.0
    elif op == GT:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] > y[yo + e] else 0.0
    elif op == GE:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] >= y[yo + e] else 0.0
    elif op == EQ:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] == y[yo + e] else 0.0
    elif op == NE:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] != y[yo + e] else 0.0
    elif op == AND:
        for e in range(n):
            out[oo + e] = 1.0 if (x[xo + e] != 0.0 and y[yo + e] != 0.0) else 0.0
    else:
        for e in range(n):
            out[oo + e] = 1.0 if (x[xo + e] != 0.0 or y[yo + e] != 0.0) else 0.0


@nb.njit(inline="always", **_JIT)
def _unary(op, out, oo, x, xo, n):
    if op == NEG:
        for e in range(n):
            out[oo + e] = -x[xo + e]
    elif op == ABS:
        for e in range(n):
            out[oo + e] = abs(x[xo + e])
    elif op == NOT:
        for e in range(n):
            out[oo + e] = 1.0 if x[xo + e] == 0.0 else 0.0
    elif op == SIN:
        for e in range(n):
            out[oo + e] = np.sin(x[xo + e])
    else:
        for e in range(n):
            out[oo + e] = np.cos(x[xo + e])


@nb.njit(**_JIT)
def _arithmetic_on_views(op, regs, o, ao, bo, n):
    """Arithmetic on distinct array views, which the compiler vectorizes (worth a call for long rows)."""
    out = regs[o:o + n]
    if op < 30:
        _binary(op, out, 0, regs[ao:ao + n], 0, regs[bo:bo + n], 0, n)
    else:
        _unary(op, out, 0, regs[ao:ao + n], 0, n)


@nb.njit(**_JIT)
def execute(ctx, start, stop, v, step):
    """Run instructions ``start:stop`` for every lane and batch copy.

    State arrays are flat and unit-major (``unit * nb_ + copy``). The register file is flat
    too: within a statement (whose instructions all have the same lanes) register ``r`` holds
    ``lanes * nb_`` values from ``r * lanes * nb_`` on, lane-major, so every arithmetic
    instruction is one loop over a contiguous range and a statement's registers lie together.
    Operands that are unit values, applied currents or constants are first gathered into the
    rows ``scratch + slot``. (All of
    this is written out in one function: calls between compiled functions cost more than the
    arithmetic of a small instruction.)

    ctx = (code, idx, consts, iapp, wdyn, wscale, acc, regs, scratch, dt, nb_, offsets)
    """
    code, idx, consts, iapp, wdyn, wscale, acc, regs, scratch, dt, nb_, offs = ctx
    for k in range(start, stop):
        op = code[k, 0]
        lanes = code[k, 5]
        n = lanes * nb_
        rs = n
        o = code[k, 1] * rs
        if op == LOAD_STEP or op == LOAD_TIME:
            x = float(step) if op == LOAD_STEP else step * dt
            for e in range(n):
                regs[o + e] = x
            continue
        if op < 30:
            n_operands = 2
        elif op < 40 or op >= STORE_V:
            n_operands = 1
        else:
            n_operands = 3
        for slot in range(n_operands):
            mode = code[k, 7 + slot]
            ref = code[k, 2 + slot]
            if mode == REG:
                offs[slot] = ref * rs
                continue
            row = (scratch + slot) * rs
            offs[slot] = row
            if mode == CONST:
                for lane in range(lanes):
                    x = consts[ref + lane]
                    base = row + lane * nb_
                    for b in range(nb_):
                        regs[base + b] = x
            elif mode == VALUE:
                for lane in range(lanes):
                    j = idx[ref + lane] * nb_
                    base = row + lane * nb_
                    for b in range(nb_):
                        regs[base + b] = v[j + b]
            else:
                for lane in range(lanes):
                    j = idx[ref + lane] * nb_
                    base = row + lane * nb_
                    for b in range(nb_):
                        regs[base + b] = iapp[j + b]
        ao = offs[0]
        if op < 40 and n >= VIEW_MIN:
            _arithmetic_on_views(op, regs, o, ao, offs[1], n)
        elif op < 30:
            _binary(op, regs, o, regs, ao, regs, offs[1], n)
        elif op < 40:
            _unary(op, regs, o, regs, ao, n)
        elif op == WHERE:
            bo = offs[1]
            co = offs[2]
            for e in range(n):
                regs[o + e] = regs[bo + e] if regs[ao + e] != 0.0 else regs[co + e]
        elif op == CLIP:
            bo = offs[1]
            co = offs[2]
            for e in range(n):
                x = regs[ao + e]
                lo = regs[bo + e]
                hi = regs[co + e]
                x = lo if lo > x else x
                regs[o + e] = hi if hi < x else x
        else:
            # stores: operand 0 = value, code[k, 3] = mask register (-1: unconditional)
            masked = code[k, 3] >= 0
            mo = code[k, 3] * rs
            off = code[k, 6]
            for lane in range(lanes):
                j = idx[off + lane] * nb_
                base = lane * nb_
                for b in range(nb_):
                    if masked and regs[mo + base + b] == 0.0:
                        continue
                    x = regs[ao + base + b]
                    if op == STORE_V:
                        v[j + b] = x
                    elif op == STORE_IAPP:
                        iapp[j + b] = x
                    elif op == SCALE_W:
                        wscale[j + b] = wscale[j + b] * x
                    elif op == STORE_W:
                        wdyn[j + b] = x * wscale[j + b]
                    else:
                        acc[j + b] = acc[j + b] + x


@nb.njit(**_JIT)
def _membrane(v, vnext, iapp, seb, sib, we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val, dyn_ptr, dyn_order,
              dyn_pre, dyn_exc, wdyn, dynamic_u, cm_u, floor_u, vmax_u, olo, ohi, cap, n_units, nb_):
    """Synaptic sums and membrane update of every unit, from ``v`` into ``vnext``.

    Each row sums its static synapses in stored (column) order, then its modulated ones,
    over presynaptic outputs clipped to the output range; the two sums are capped
    separately. Units without dynamics (inputs, constants) are copied unchanged.
    """
    if nb_ == 1:
        for i in range(n_units):
            if not dynamic_u[i]:
                vnext[i] = v[i]
                continue
            e_sum = 0.0
            for k in range(we_ptr[i], we_ptr[i + 1]):
                x = v[we_idx[k]]
                x = olo if olo > x else x
                e_sum += we_val[k] * (ohi if ohi < x else x)
            i_sum = 0.0
            for k in range(wi_ptr[i], wi_ptr[i + 1]):
                x = v[wi_idx[k]]
                x = olo if olo > x else x
                i_sum += wi_val[k] * (ohi if ohi < x else x)
            for kk in range(dyn_ptr[i], dyn_ptr[i + 1]):
                k = dyn_order[kk]
                x = v[dyn_pre[k]]
                x = olo if olo > x else x
                x = ohi if ohi < x else x
                if dyn_exc[k]:
                    e_sum += wdyn[k] * x
                else:
                    i_sum += wdyn[k] * x
            e_sum = cap if cap < e_sum else e_sum
            i_sum = cap if cap < i_sum else i_sum
            x = v[i]
            x = _flush(x + (((-x) + (e_sum + (-i_sum))) + iapp[i]) / cm_u[i])
            x = floor_u[i] if floor_u[i] > x else x
            vnext[i] = vmax_u[i] if vmax_u[i] < x else x
        return
    for i in range(n_units):
        if not dynamic_u[i]:
            for b in range(i * nb_, (i + 1) * nb_):
                vnext[b] = v[b]
            continue
        for b in range(nb_):
            seb[b] = 0.0
            sib[b] = 0.0
        for k in range(we_ptr[i], we_ptr[i + 1]):
            j = we_idx[k] * nb_
            w = we_val[k]
            for b in range(nb_):
                x = v[j + b]
                x = olo if olo > x else x
                seb[b] += w * (ohi if ohi < x else x)
        for k in range(wi_ptr[i], wi_ptr[i + 1]):
            j = wi_idx[k] * nb_
            w = wi_val[k]
            for b in range(nb_):
                x = v[j + b]
                x = olo if olo > x else x
                sib[b] += w * (ohi if ohi < x else x)
        for kk in range(dyn_ptr[i], dyn_ptr[i + 1]):
            k = dyn_order[kk]
            j = dyn_pre[k] * nb_
            wk = k * nb_
            for b in range(nb_):
                x = v[j + b]
                x = olo if olo > x else x
                x = ohi if ohi < x else x
                if dyn_exc[k]:
                    seb[b] += wdyn[wk + b] * x
                else:
                    sib[b] += wdyn[wk + b] * x
        c = cm_u[i]
        lo = floor_u[i]
        hi = vmax_u[i]
        base = i * nb_
        for b in range(nb_):
            e_sum = seb[b]
            e_sum = cap if cap < e_sum else e_sum
            i_sum = sib[b]
            i_sum = cap if cap < i_sum else i_sum
            x = v[base + b]
            x = _flush(x + (((-x) + (e_sum + (-i_sum))) + iapp[base + b]) / c)
            x = lo if lo > x else x
            vnext[base + b] = hi if hi < x else x


@nb.njit(**_JIT)
def _clip(v, units, lo_u, hi_u, nb_):
    """Clip the listed units to their range."""
    for m in range(units.shape[0]):
        i = units[m]
        lo = lo_u[i]
        hi = hi_u[i]
        base = i * nb_
        for b in range(nb_):
            x = v[base + b]
            x = lo if lo > x else x
            v[base + b] = hi if hi < x else x


@nb.njit(**_JIT)
def run_ticks(n_ticks, step, cur, state, circuit, program, io):
    """Advance ``n_ticks`` control ticks; return ``(step count, current buffer)``.

    state   = (vbuf[2, units*B], iapp, bp_aux, bp_out, wdyn, wscale, acc, seb[B], sib[B], regs)
    circuit = (dynamic_u, cm_u, floor_u, vmax_u, lo_u, hi_u, late_clip, early_bp, limits,
               we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val, dyn_ptr, dyn_order, dyn_pre, dyn_exc,
               bp_idx, bp_rise, bp_fall, inj_src, inj_tgt, inj_gain, reset_idx, steps_per_tick, dt, batch)
    program = (code, idx, consts, bounds, scratch)   bounds: phase starts plus the end; scratch: the first
              of the three operand rows
    io      = (input_idx, inputs, set_inputs, outputs, rec_step_idx, rec_step, rec_tick_idx, rec_tick)

    Unit values are double-buffered: the membrane update reads ``vbuf[cur]`` (the previous
    state, for a synchronous update) and writes the other buffer, which then becomes current.

    The range clip of step 6 is folded into the membrane update (``vmax_u`` already holds the
    smaller of the unit bound and the range) for every unit that neither passes the band-pass
    stage nor is written or read by a before_clip condition; the other band-pass units
    (``early_bp``) are clipped right after their stage, and the ``late_clip`` units after the
    before_clip conditions. The result
    is the same as clipping every unit after the before_clip phase.
    """
    vbuf, iapp, aux, bout, wdyn, wscale, acc, seb, sib, regs = state
    (dynamic_u, cm_u, floor_u, vmax_u, lo_u, hi_u, late_clip, early_bp, limits,
     we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val, dyn_ptr, dyn_order, dyn_pre, dyn_exc,
     bp_idx, bp_rise, bp_fall, inj_src, inj_tgt, inj_gain, reset_idx, spt, dt, nb_) = circuit
    code, idx, consts, bounds, scratch = program
    input_idx, inputs, set_inputs, outputs, rec_step_idx, rec_step, rec_tick_idx, rec_tick = io
    olo, ohi, cap = limits[0], limits[1], limits[2]
    ctx = (code, idx, consts, iapp, wdyn, wscale, acc, regs, scratch, dt, nb_, np.zeros(3, dtype=np.int64))
    n_units = cm_u.shape[0]
    n_w = dyn_pre.shape[0]
    step_record = 0
    for tick in range(n_ticks):
        v = vbuf[cur]
        if set_inputs:
            for m in range(input_idx.shape[0]):
                j = input_idx[m] * nb_
                for b in range(nb_):
                    v[j + b] = inputs[tick, m, b]
        for _sub in range(spt):
            step += 1
            v = vbuf[cur]
            # 1-2: pre phase (currents, clamps, conditions, population codes, weights)
            for e in range(n_w * nb_):
                wscale[e] = 1.0
            execute(ctx, bounds[0], bounds[1], v, step)
            # 3-4: synaptic sums, membrane update, floor and unit bound, band-pass stage
            cur = 1 - cur
            vn = vbuf[cur]
            _membrane(v, vn, iapp, seb, sib, we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val, dyn_ptr, dyn_order,
                      dyn_pre, dyn_exc, wdyn, dynamic_u, cm_u, floor_u, vmax_u, olo, ohi, cap, n_units, nb_)
            v = vn
            for m in range(bp_idx.shape[0]):
                i = bp_idx[m] * nb_
                for b in range(nb_):
                    s_ = m * nb_ + b
                    a_prev = aux[s_]
                    a_new = _flush(a_prev + bout[s_])
                    k_leak = bp_rise[m] if a_new > a_prev else bp_fall[m]
                    y = _flush(v[i + b] - k_leak * a_new)
                    aux[s_] = a_new
                    bout[s_] = y
                    v[i + b] = y if y > 0.0 else 0.0
            # 5-7: before_clip, range clip, after_clip
            _clip(v, early_bp, lo_u, hi_u, nb_)
            execute(ctx, bounds[1], bounds[2], v, step)
            _clip(v, late_clip, lo_u, hi_u, nb_)
            execute(ctx, bounds[2], bounds[3], v, step)
            # 8-9: outputs, post
            execute(ctx, bounds[3], bounds[5], v, step)
            # 10-11: injections in their exact order, then after_injections
            for m in range(reset_idx.shape[0]):
                j = reset_idx[m] * nb_
                for b in range(nb_):
                    v[j + b] = 0.0
            for m in range(inj_src.shape[0]):
                s_ = inj_src[m] * nb_
                t_ = inj_tgt[m] * nb_
                w = inj_gain[m]
                for b in range(nb_):
                    v[t_ + b] = v[t_ + b] + w * v[s_ + b]
            execute(ctx, bounds[5], bounds[6], v, step)
            if rec_step.shape[0] > 0:
                for m in range(rec_step_idx.shape[0]):
                    j = rec_step_idx[m] * nb_
                    for b in range(nb_):
                        rec_step[step_record, m, b] = v[j + b]
                step_record += 1
        n_out = acc.shape[0] // nb_
        for o in range(n_out):
            for b in range(nb_):
                outputs[tick, o, b] = acc[o * nb_ + b]
                acc[o * nb_ + b] = 0.0
        if rec_tick.shape[0] > 0:
            v = vbuf[cur]
            for m in range(rec_tick_idx.shape[0]):
                j = rec_tick_idx[m] * nb_
                for b in range(nb_):
                    rec_tick[tick, m, b] = v[j + b]
    return step, cur
