"""The dynamics of every unit kind against hand-computed values.

Every trajectory here comes from the fast engine and is checked bit for bit against the
naive reference engine (:func:`nwn_testing.simulate`); the expected values are computed in
plain Python floats with the formulas of docs/language.md ("One step, exactly").
"""

from __future__ import annotations

import numpy as np
import pytest
from nwn_testing import compile_module, simulate


def leaky_reference(v: float, steps: int, cm: float, e: float = 0.0, i: float = 0.0, iapp: float = 0.0,
                    lo: float = -np.inf, hi: float = np.inf, vmax: float = np.inf) -> list[float]:
    """v ← v + ((−v + (E + I)) + iapp) / cm; floor; min(v, max); clip — with constant E, I, iapp."""
    out = []
    for _ in range(steps):
        v = v + ((-v + (e + -i)) + iapp) / cm
        v = max(v, lo)
        v = min(v, vmax)
        v = min(max(v, lo), hi)
        out.append(v)
    return out


def test_leaky_step_response_follows_the_membrane_equation(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, init: 8, iapp: 2, cm: 4}
        """, dynamics="{range: [0, 50]}")
    traj = simulate(c, 6)
    assert traj["A.x"][0] == 6.5  # 8 + (-8 + 2) / 4
    assert traj["A.x"][1] == 5.375  # 6.5 + (-6.5 + 2) / 4
    assert traj["A.x"].tolist() == leaky_reference(8.0, 6, cm=4.0, iapp=2.0, lo=0.0, hi=50.0)


def test_leaky_unit_sums_excitation_and_inhibition_from_the_previous_state(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: e, kind: constant, init: 10}
          - {name: i, kind: constant, init: 4}
          - {name: x, init: 1, iapp: 0.25}
        synapses:
          e -> x: 0.5
          i -| x: 2
        """, dynamics="{cm: 2}")
    traj = simulate(c, 5)
    assert traj["A.x"][0] == 1 + ((-1 + (5 + -8)) + 0.25) / 2
    assert traj["A.x"].tolist() == leaky_reference(1.0, 5, cm=2.0, e=5.0, i=8.0, iapp=0.25)


def test_a_synapse_reads_the_presynaptic_value_of_the_previous_step(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a, iapp: 10}
          - {name: b}
        synapses:
          a -> b: 1
        """)
    traj = simulate(c, 3)
    # cm 1: a jumps to 10 in step 1; b sees a = 0 in step 1 and a = 10 in step 2.
    assert traj["A.a"].tolist() == [10.0, 10.0, 10.0]
    assert traj["A.b"].tolist() == [0.0, 10.0, 10.0]


def test_floor_of_the_range_is_applied_to_a_strongly_inhibited_unit(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: i, kind: constant, init: 100}
          - {name: x, init: 3}
        synapses:
          i -| x: 1
        """, dynamics="{range: [-5, 50], cm: 2}")
    traj = simulate(c, 2)
    assert traj["A.x"].tolist() == [-5.0, -5.0]  # 3 + (-3 - 100) / 2 = -48.5 -> floor -5


def test_range_clip_bounds_the_top_after_the_update(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, iapp: 200}
          - {name: y, iapp: 30}
        """, dynamics="{range: [0, 50]}")
    traj = simulate(c, 2)
    assert traj["A.x"].tolist() == [50.0, 50.0]
    assert traj["A.y"].tolist() == [30.0, 30.0]


def test_unit_max_bounds_the_value_before_the_clip(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, iapp: 100, max: 3}
        """, dynamics="{range: [0, 50], cm: 2}")
    traj = simulate(c, 3)
    assert traj["A.x"].tolist() == [3.0, 3.0, 3.0]


def bandpass_reference(inputs: list[float], rise: float, fall: float, cm: float, vmax: float = np.inf,
                       lo: float = -np.inf, hi: float = np.inf) -> list[float]:
    """A band-pass unit driven by a constant-weight current sequence (its own iapp)."""
    v = aux = out = 0.0
    result = []
    for iapp in inputs:
        x = v + ((-v + 0.0) + iapp) / cm
        x = max(x, lo)
        x = min(x, vmax)
        aux_prev = aux
        aux = aux + out
        k = rise if aux > aux_prev else fall
        out = x - k * aux
        v = out if out > 0.0 else 0.0
        v = min(max(v, lo), hi)
        result.append(v)
    return result


def test_bandpass_rises_with_rise_while_aux_grows_and_falls_with_fall_otherwise(tmp_path):
    # A pulse of 20 steps, then silence: out goes negative after the pulse, aux shrinks (fall).
    c = compile_module(tmp_path, """
        units:
          - {name: y, kind: bandpass, bandpass: {rise: 0.05, fall: 0.3}, iapp: 'where(step <= 20, 10, 0)', cm: 2}
        """)
    traj = simulate(c, 40)["A.y"]
    pulse = [10.0] * 20 + [0.0] * 20
    assert traj.tolist() == bandpass_reference(pulse, 0.05, 0.3, 2.0)
    # hand-computed first steps: step 1 aux 0 -> 0 (not rising: fall), out = x = 5
    assert traj[0] == 5.0
    # step 2: aux 0 -> 5 (rising: rise), x = 5 + (-5 + 10) / 2 = 7.5, out = 7.5 - 0.05 * 5
    assert traj[1] == 7.5 - 0.05 * 5.0
    # the response adapts (high-pass): it decays while the input is still on
    assert traj[19] < traj[2]
    # after the pulse the output is clamped at 0 from below
    assert traj[25] == 0.0
    # a fall coefficient different from rise matters: swap them and the trace changes
    assert bandpass_reference(pulse, 0.3, 0.05, 2.0) != traj.tolist()


def test_bandpass_uses_the_falling_coefficient_when_out_is_negative(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: y, kind: bandpass, bandpass: {rise: 0.5, fall: 0.001}, iapp: 'where(step <= 3, 40, 0)'}
        """)
    traj = simulate(c, 12)["A.y"]
    v = aux = out = 0.0
    used = []
    for step in range(1, 13):
        x = v + ((-v) + (40.0 if step <= 3 else 0.0))
        aux_prev, aux = aux, aux + out
        k = 0.5 if aux > aux_prev else 0.001
        used.append(k)
        out = x - k * aux
        v = max(out, 0.0)
        assert traj[step - 1] == v
    assert 0.001 in used[4:] and 0.5 in used[:3]


def test_unit_max_is_applied_before_the_bandpass_stage(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: y, kind: bandpass, bandpass: {rise: 0.1, fall: 0.1}, iapp: 100, max: 3}
        """, dynamics="{range: [0, 50]}")
    traj = simulate(c, 3)["A.y"]
    assert traj[0] == 3.0  # aux 0: out = min(100, 3)
    assert traj[1] == 3.0 - 0.1 * 3.0  # aux 3: x = min(3 + (-3 + 100), 3) = 3
    assert traj.tolist() == bandpass_reference([100.0] * 3, 0.1, 0.1, 1.0, vmax=3.0, lo=0.0, hi=50.0)


def test_excitatory_and_inhibitory_sums_are_capped_separately(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: e1, kind: constant, init: 60}
          - {name: e2, kind: constant, init: 60}
          - {name: i1, kind: constant, init: 100}
          - {name: x}
          - {name: y}
        synapses:
          e1 -> x: 1
          e2 -> x: 1
          i1 -| x: 0.5
          e1 -> y: 1
          i1 -| y: 1
        """, dynamics="{input_cap: 80}")
    traj = simulate(c, 1)
    assert traj["A.x"][0] == 30.0  # min(120, 80) - min(50, 80); a cap of E + I would give 70
    assert traj["A.y"][0] == -20.0  # min(60, 80) - min(100, 80)


def test_presynaptic_output_is_clipped_to_the_output_range(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: hi, kind: constant, init: 70}
          - {name: lo, kind: constant, init: -20}
          - {name: x}
          - {name: y}
        synapses:
          hi -> x: 1
          lo -> y: 1
        """, dynamics="{output_range: [0, 50]}")
    traj = simulate(c, 1)
    assert traj["A.x"][0] == 50.0
    assert traj["A.y"][0] == 0.0


def test_population_code_sets_a_thermometer_then_leaks(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: d, kind: input, init: 1.5}
          - {name: code, kind: population, size: 3, driver: d, cm: 2}
        """)
    traj = simulate(c, 2)
    # pre: code.i = 1 if i < 1.5 (code.0 and code.1), then v = 1 + (-1) / 2
    assert [traj[f"A.code.{i}"][0] for i in range(3)] == [0.5, 0.5, 0.0]
    assert [traj[f"A.code.{i}"][1] for i in range(3)] == [0.5, 0.5, 0.0]


def test_population_driver_follows_its_input_every_step(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: d, kind: input}
          - {name: code, kind: population, size: 4, driver: d}
          - {name: sum}
        synapses:
          code.0 -> sum: 1
          code.1 -> sum: 1
          code.2 -> sum: 1
          code.3 -> sum: 1
        """, dynamics="{cm: 1}")
    inputs = np.array([[[0.0]], [[1.0]], [[3.0]], [[2.5]], [[9.0]]])
    traj = simulate(c, 5, inputs=inputs)
    # The code is set in the pre phase, before the synaptic sum, so `sum` counts the units with i < d
    # of the same step (with cm 1 the leak then brings every code unit back to 0).
    assert traj["A.sum"].tolist() == [0.0, 1.0, 3.0, 3.0, 4.0]


def test_input_and_constant_units_are_never_updated_or_clipped(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: inp, kind: input, init: 70}
          - {name: k, kind: constant, init: -3}
          - {name: x, iapp: 1}
        synapses:
          inp -> x: 1
          k -| x: 1
        """, dynamics="{range: [0, 50], cm: 3}")
    traj = simulate(c, 4)
    assert traj["A.inp"].tolist() == [70.0] * 4
    assert traj["A.k"].tolist() == [-3.0] * 4
    # no output range: the synapses see 70 and -3 as they are
    e, i = 70.0 * 1, -3.0 * 1  # E = 70; the inhibitory sum is -3, so E + I = 70 - (-3)
    assert traj["A.x"][0] == 0 + ((-0 + (e + -i)) + 1) / 3 == 74 / 3


def test_input_units_take_the_values_given_each_tick(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: inp, kind: input}
          - {name: x}
        synapses:
          inp -> x: 2
        """, dynamics="{steps_per_tick: 2}")
    inputs = np.array([[[1.0]], [[5.0]], [[-2.0]]])
    traj = simulate(c, 3, inputs=inputs)
    assert traj["A.inp"].tolist() == [1.0, 1.0, 5.0, 5.0, -2.0, -2.0]
    assert traj["A.x"].tolist() == [2.0, 2.0, 10.0, 10.0, -4.0, -4.0]


def test_clamp_overwrites_the_value_before_the_synaptic_sum(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a, clamp: 7}
          - {name: b}
        synapses:
          a -> b: 1
        """)
    traj = simulate(c, 2)
    assert traj["A.b"].tolist() == [7.0, 7.0]  # b reads the clamped 7 in the very first step
    assert traj["A.a"].tolist() == [0.0, 0.0]  # then a leaks with cm 1: 7 + (-7) = 0


def test_iapp_expression_reads_state_and_is_readable_by_iapp(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: s, kind: input, init: 4}
          - {name: a, iapp: 3 * s}
          - {name: b, iapp: iapp(a) + 1}
        """)
    traj = simulate(c, 1)
    assert traj["A.a"][0] == 12.0
    assert traj["A.b"][0] == 13.0


@pytest.mark.parametrize("steps_per_tick", [1, 3])
def test_step_and_t_builtins_count_from_one(tmp_path, steps_per_tick):
    c = compile_module(tmp_path, """
        units:
          - {name: s, iapp: step}
          - {name: tt, iapp: t * 1000}
        """, dynamics=f"{{cm: 1, dt: 0.002, steps_per_tick: {steps_per_tick}}}")
    traj = simulate(c, 2)
    n = 2 * steps_per_tick
    assert traj["A.s"].tolist() == [float(k) for k in range(1, n + 1)]
    assert traj["A.tt"].tolist() == [k * 0.002 * 1000 for k in range(1, n + 1)]


def test_input_and_constant_units_keep_infinite_values(tmp_path):
    # A document cannot write an infinity (validation refuses it); the values overflow at run time.
    c = compile_module(tmp_path, """
        units:
          - {name: k, kind: constant, init: 1e308}
          - {name: i, kind: input, init: -1e308}
        conditions:
          - {name: overflow, phase: pre, set: {k: k * 10, i: i * 10}}
        """)
    traj = simulate(c, 2)
    assert traj["A.k"].tolist() == [np.inf, np.inf]
    assert traj["A.i"].tolist() == [-np.inf, -np.inf]


def test_an_input_set_to_negative_zero_keeps_its_sign(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: i, kind: input, init: 1}
        conditions:
          - {name: zero, phase: pre, set: {i: -(0)}}
        """)
    assert np.signbit(simulate(c, 1)["A.i"][0])


def test_an_infinite_unit_does_not_reach_units_it_has_no_synapse_to(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: big, kind: input, init: 1e308}
          - {name: a, kind: constant, init: 1}
          - {name: y}
        synapses:
          a -> y: 1
        conditions:
          - {name: overflow, phase: pre, set: {big: big * 10}}
        """)
    assert simulate(c, 2)["A.y"].tolist() == [1.0, 1.0]


def test_the_range_clip_treats_a_signed_zero_like_the_clip_function(tmp_path):
    # clip(x, lo, hi) in expressions keeps x when lo > x is false (so -0.0 stays -0.0); the range clip
    # of the engines must do the same, or the engines disagree in the sign of zero (visible as 1 / x).
    c = compile_module(tmp_path, """
        units:
          - {name: x}
          - {name: seen, kind: input}
          - {name: expected, kind: input}
          - {name: negz, kind: input}
        conditions:
          - {name: negative_zero, phase: before_clip, set: {x: -(0)}}
          - {name: look, phase: after_clip, set: {seen: 1 / x, negz: -(0), expected: '1 / clip(negz, 0, 50)'}}
        """, dynamics="{range: [0, 50]}")
    traj = simulate(c, 1)
    assert traj["A.seen"][0] == traj["A.expected"][0]


def test_a_population_driver_reading_its_own_code_is_evaluated_once(tmp_path):
    # "unit i is set to 1 if i < driver": one driver value for the whole code, taken before the code is set
    c = compile_module(tmp_path, """
        units:
          - {name: code, kind: population, size: 3, driver: code.0 + code.1, init: 5, cm: 2}
        """)
    traj = simulate(c, 1)
    # driver = 5 + 5 = 10 before the code is written: code = [1, 1, 1], then the leak halves it
    # (re-evaluating the driver per element after writing code.0 = 1 would give code.2 = (2 < 1 + 1) = 0)
    assert [traj[f"A.code.{i}"][0] for i in range(3)] == [0.5, 0.5, 0.5]


def test_population_codes_are_set_in_declaration_order(tmp_path):
    # Like conditions, a later population code sees the elements an earlier one has just set.
    c = compile_module(tmp_path, """
        units:
          - {name: first, kind: population, size: 1, driver: 1, cm: 2}
          - {name: second, kind: population, size: 1, driver: first.0, cm: 2}
        """)
    traj = simulate(c, 1)
    assert traj["A.first.0"][0] == 0.5
    assert traj["A.second.0"][0] == 0.5  # 0 < first.0 = 1 (just set), then the leak halves it


def test_a_decaying_unit_is_flushed_to_a_signed_zero_instead_of_stalling_subnormal(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: up, init: 1e-300, cm: 5}
          - {name: down, init: -1e-300, cm: 5}
        """)
    traj = simulate(c, 120)
    tiny = np.finfo(np.float64).tiny
    stalled = leaky_reference(1e-300, 300, cm=5.0)[-1]
    assert 0.0 < stalled < tiny  # without the flush, plain floats stall a few units above zero
    first_flushed = next(k for k, v in enumerate(leaky_reference(1e-300, 300, cm=5.0)) if abs(v) < tiny)
    up, down = traj["A.up"], traj["A.down"]
    assert up[first_flushed - 1] == leaky_reference(1e-300, first_flushed, cm=5.0)[-1] >= tiny
    assert up[first_flushed] == 0.0 and not np.signbit(up[first_flushed])
    assert down[first_flushed] == 0.0 and np.signbit(down[first_flushed])
    assert np.all(up[first_flushed:] == 0.0) and np.all(down[first_flushed:] == 0.0)


def test_bandpass_state_is_flushed_when_it_becomes_subnormal(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, kind: bandpass, init: 1e-300, cm: 5, bandpass: {rise: 0.5, fall: 0.5}}
        """)
    traj = simulate(c, 60)["A.x"]
    tiny = np.finfo(np.float64).tiny
    assert traj[0] > 0.0
    assert np.all((traj == 0.0) | (np.abs(traj) >= tiny))
    assert traj[-1] == 0.0
