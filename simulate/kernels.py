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

LOAD_CONST, LOAD_V, LOAD_IAPP, LOAD_STEP, LOAD_TIME = bc.LOAD_CONST, bc.LOAD_V, bc.LOAD_IAPP, bc.LOAD_STEP, bc.LOAD_TIME
ADD, SUB, MUL, DIV, MIN, MAX = bc.ADD, bc.SUB, bc.MUL, bc.DIV, bc.MIN, bc.MAX
LT, LE, GT, GE, EQ, NE, AND, OR = bc.LT, bc.LE, bc.GT, bc.GE, bc.EQ, bc.NE, bc.AND, bc.OR
NEG, ABS, NOT, SIN, COS, WHERE, CLIP = bc.NEG, bc.ABS, bc.NOT, bc.SIN, bc.COS, bc.WHERE, bc.CLIP
STORE_V, STORE_IAPP, SCALE_W, STORE_W, ACC = bc.STORE_V, bc.STORE_IAPP, bc.SCALE_W, bc.STORE_W, bc.ACC


@nb.njit(**_JIT)
def execute(code, start, stop, idx, consts, v, iapp, wdyn, wscale, acc, regs, step, dt):
    """Run instructions ``start:stop`` of ``code`` for every lane and batch copy."""
    nb_ = v.shape[1]
    for k in range(start, stop):
        op = code[k, 0]
        d = code[k, 1]
        a = code[k, 2]
        b2 = code[k, 3]
        c = code[k, 4]
        lanes = code[k, 5]
        off = code[k, 6]
        if op == LOAD_V:
            for lane in range(lanes):
                j = idx[off + lane]
                for b in range(nb_):
                    regs[d, lane, b] = v[j, b]
        elif op == LOAD_CONST:
            for lane in range(lanes):
                x = consts[off + lane]
                for b in range(nb_):
                    regs[d, lane, b] = x
        elif op == LOAD_IAPP:
            for lane in range(lanes):
                j = idx[off + lane]
                for b in range(nb_):
                    regs[d, lane, b] = iapp[j, b]
        elif op == LOAD_STEP or op == LOAD_TIME:
            x = float(step) if op == LOAD_STEP else step * dt
            for lane in range(lanes):
                for b in range(nb_):
                    regs[d, lane, b] = x
        elif op < 30:
            for lane in range(lanes):
                for b in range(nb_):
                    x = regs[a, lane, b]
                    y = regs[b2, lane, b]
                    if op == ADD:
                        r = x + y
                    elif op == SUB:
                        r = x - y
                    elif op == MUL:
                        r = x * y
                    elif op == DIV:
                        r = x / y
                    elif op == MIN:
                        r = y if y < x else x
                    elif op == MAX:
                        r = y if y > x else x
                    elif op == LT:
                        r = 1.0 if x < y else 0.0
                    elif op == LE:
                        r = 1.0 if x <= y else 0.0
                    elif op == GT:
                        r = 1.0 if x > y else 0.0
                    elif op == GE:
                        r = 1.0 if x >= y else 0.0
                    elif op == EQ:
                        r = 1.0 if x == y else 0.0
                    elif op == NE:
                        r = 1.0 if x != y else 0.0
                    elif op == AND:
                        r = 1.0 if (x != 0.0 and y != 0.0) else 0.0
                    elif op == OR:
                        r = 1.0 if (x != 0.0 or y != 0.0) else 0.0
                    else:
                        r = np.nan
                    regs[d, lane, b] = r
        elif op < 40:
            for lane in range(lanes):
                for b in range(nb_):
                    x = regs[a, lane, b]
                    if op == NEG:
                        r = -x
                    elif op == ABS:
                        r = abs(x)
                    elif op == NOT:
                        r = 1.0 if x == 0.0 else 0.0
                    elif op == SIN:
                        r = np.sin(x)
                    else:
                        r = np.cos(x)
                    regs[d, lane, b] = r
        elif op == WHERE:
            for lane in range(lanes):
                for b in range(nb_):
                    regs[d, lane, b] = regs[b2, lane, b] if regs[a, lane, b] != 0.0 else regs[c, lane, b]
        elif op == CLIP:
            for lane in range(lanes):
                for b in range(nb_):
                    x = regs[a, lane, b]
                    lo = regs[b2, lane, b]
                    hi = regs[c, lane, b]
                    x = lo if lo > x else x
                    regs[d, lane, b] = hi if hi < x else x
        else:
            # stores: d = value register, a = mask register (-1: unconditional)
            for lane in range(lanes):
                j = idx[off + lane]
                for b in range(nb_):
                    if a >= 0 and regs[a, lane, b] == 0.0:
                        continue
                    x = regs[d, lane, b]
                    if op == STORE_V:
                        v[j, b] = x
                    elif op == STORE_IAPP:
                        iapp[j, b] = x
                    elif op == SCALE_W:
                        wscale[j, b] = wscale[j, b] * x
                    elif op == STORE_W:
                        wdyn[j, b] = x * wscale[j, b]
                    else:
                        acc[j, b] = acc[j, b] + x


@nb.njit(**_JIT)
def run_ticks(n_ticks, step, state, circuit, program, io):
    """Advance ``n_ticks`` control ticks; return the step count reached.

    state   = (v, iapp, bp_aux, bp_out, wdyn, wscale, acc, g, se, si, vn, regs)
    circuit = (dynamic, cm, vmax, limits, we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val,
               dyn_post, dyn_pre, dyn_exc, bp_idx, bp_rise, bp_fall, inj_src, inj_tgt, inj_gain,
               reset_idx, steps_per_tick, dt)
    program = (code, idx, consts, bounds)   bounds: start of each phase program, plus the end
    io      = (input_idx, inputs, set_inputs, outputs, rec_step_idx, rec_step, rec_tick_idx, rec_tick)
    """
    v, iapp, aux, bout, wdyn, wscale, acc, g, se, si, vn, regs = state
    (dynamic, cm, vmax, limits, we_ptr, we_idx, we_val, wi_ptr, wi_idx, wi_val, dyn_post, dyn_pre, dyn_exc,
     bp_idx, bp_rise, bp_fall, inj_src, inj_tgt, inj_gain, reset_idx, spt, dt) = circuit
    code, idx, consts, bounds = program
    input_idx, inputs, set_inputs, outputs, rec_step_idx, rec_step, rec_tick_idx, rec_tick = io
    rlo, rhi, olo, ohi, cap = limits[0], limits[1], limits[2], limits[3], limits[4]
    n_units, nb_ = v.shape
    n_dyn = dynamic.shape[0]
    n_w = dyn_post.shape[0]
    step_record = 0
    for tick in range(n_ticks):
        if set_inputs:
            for m in range(input_idx.shape[0]):
                j = input_idx[m]
                for b in range(nb_):
                    v[j, b] = inputs[tick, m, b]
        for _sub in range(spt):
            step += 1
            # 1-2: pre phase (currents, clamps, conditions, population codes, weights)
            for k in range(n_w):
                for b in range(nb_):
                    wscale[k, b] = 1.0
            execute(code, bounds[0], bounds[1], idx, consts, v, iapp, wdyn, wscale, acc, regs, step, dt)
            # 3: synaptic output and the separately capped sums
            for j in range(n_units):
                for b in range(nb_):
                    x = v[j, b]
                    x = olo if olo > x else x
                    g[j, b] = ohi if ohi < x else x
            for m in range(n_dyn):
                i = dynamic[m]
                for b in range(nb_):
                    se[i, b] = 0.0
                    si[i, b] = 0.0
                for k in range(we_ptr[i], we_ptr[i + 1]):
                    j = we_idx[k]
                    w = we_val[k]
                    for b in range(nb_):
                        se[i, b] += w * g[j, b]
                for k in range(wi_ptr[i], wi_ptr[i + 1]):
                    j = wi_idx[k]
                    w = wi_val[k]
                    for b in range(nb_):
                        si[i, b] += w * g[j, b]
            for k in range(n_w):
                i = dyn_post[k]
                j = dyn_pre[k]
                if dyn_exc[k]:
                    for b in range(nb_):
                        se[i, b] += wdyn[k, b] * g[j, b]
                else:
                    for b in range(nb_):
                        si[i, b] += wdyn[k, b] * g[j, b]
            # 4: membrane update, floor, unit bound
            for m in range(n_dyn):
                i = dynamic[m]
                c = cm[i]
                hi = vmax[i]
                for b in range(nb_):
                    e = se[i, b]
                    e = cap if cap < e else e
                    h = si[i, b]
                    h = cap if cap < h else h
                    total = e + (-h)
                    x = v[i, b]
                    x = x + (((-x) + total) + iapp[i, b]) / c
                    x = rlo if rlo > x else x
                    vn[i, b] = hi if hi < x else x
            for m in range(bp_idx.shape[0]):
                i = bp_idx[m]
                for b in range(nb_):
                    a_prev = aux[m, b]
                    a_new = a_prev + bout[m, b]
                    k_leak = bp_rise[m] if a_new > a_prev else bp_fall[m]
                    y = vn[i, b] - k_leak * a_new
                    aux[m, b] = a_new
                    bout[m, b] = y
                    vn[i, b] = y if y > 0.0 else 0.0
            for m in range(n_dyn):
                i = dynamic[m]
                for b in range(nb_):
                    v[i, b] = vn[i, b]
            # 5-7: before_clip, range clip, after_clip
            execute(code, bounds[1], bounds[2], idx, consts, v, iapp, wdyn, wscale, acc, regs, step, dt)
            for m in range(n_dyn):
                i = dynamic[m]
                for b in range(nb_):
                    x = v[i, b]
                    x = rlo if rlo > x else x
                    v[i, b] = rhi if rhi < x else x
            execute(code, bounds[2], bounds[3], idx, consts, v, iapp, wdyn, wscale, acc, regs, step, dt)
            # 8-9: outputs, post
            execute(code, bounds[3], bounds[5], idx, consts, v, iapp, wdyn, wscale, acc, regs, step, dt)
            # 10: injections in their exact order, then after_injections
            for m in range(reset_idx.shape[0]):
                for b in range(nb_):
                    v[reset_idx[m], b] = 0.0
            for m in range(inj_src.shape[0]):
                s = inj_src[m]
                t = inj_tgt[m]
                w = inj_gain[m]
                for b in range(nb_):
                    v[t, b] = v[t, b] + w * v[s, b]
            execute(code, bounds[5], bounds[6], idx, consts, v, iapp, wdyn, wscale, acc, regs, step, dt)
            if rec_step.shape[0] > 0:
                for m in range(rec_step_idx.shape[0]):
                    for b in range(nb_):
                        rec_step[step_record, m, b] = v[rec_step_idx[m], b]
                step_record += 1
        for o in range(acc.shape[0]):
            for b in range(nb_):
                outputs[tick, o, b] = acc[o, b]
                acc[o, b] = 0.0
        if rec_tick.shape[0] > 0:
            for m in range(rec_tick_idx.shape[0]):
                for b in range(nb_):
                    rec_tick[tick, m, b] = v[rec_tick_idx[m], b]
    return step
