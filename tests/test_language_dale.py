"""Dale's law and twins."""

from __future__ import annotations

import numpy as np
from nwn_testing import assert_bitwise_equal, assert_problem, compile_module, errors_of, make_circuit, simulate

MIXED = """
units:
  - {name: drive, kind: input, init: 12}
  - {name: a, iapp: 2 + 0.1 * step, cm: 3}
  - {name: b}
  - {name: c, iapp: 20}
  - {name: src, kind: constant, init: 1.5}
synapses:
  drive -> a: 0.5
  a -> b: 1
  a -| c: 2
injections:
  - {name: push, source: src, target: a, gain: 0.5}
conditions:
  - {name: kick, phase: post, when: step == 3, set: {a: a + 4}}
  - {name: current, phase: pre, when: step > 5, iapp: {a: 7}}
"""


def test_a_unit_that_excites_and_inhibits_is_a_dale_error_naming_both_synapses(tmp_path):
    err = errors_of(make_circuit(tmp_path, MIXED))
    assert len(err.problems) == 1
    problem = err.problems[0]
    assert problem.location.file.endswith("m.yaml")
    assert problem.location.line == 12  # the inhibitory synapse 'a -| c'
    assert "Dale's law" in problem.message
    assert "'a -> b' at line 11" in problem.message
    assert "'a -| c'" in problem.message
    assert "twin" in problem.message and "twin_of: a" in problem.message and "sign: inhibitory" in problem.message


def test_a_declared_sign_contradicted_by_a_synapse_is_a_dale_error(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: a, sign: inhibitory}
          - {name: b}
        synapses:
          a -> b: 1
        """))
    assert_problem(err, r"Dale's law: unit 'a' is declared inhibitory, but synapse 'a -> b' is excitatory",
                   "m.yaml", 7)


def test_the_suggested_twin_fixes_the_error_and_follows_the_original_bit_for_bit(tmp_path):
    fixed = MIXED.replace("  a -| c: 2", "  a.inh -| c: 2").replace(
        "  - {name: b}", "  - {name: b}\n  - {name: a.inh, twin_of: a, sign: inhibitory}")
    c = compile_module(tmp_path, fixed)
    traj = simulate(c, 30)
    assert_bitwise_equal(traj["A.a"], traj["A.a.inh"], "twin vs original")
    assert len(set(traj["A.a"].tolist())) > 10  # the original really moves (inputs, injection, conditions)
    # c is inhibited by the twin exactly as it would be by the original: c' = c + ((-c + (0 - 2 a)) + 20)
    a_prev = np.concatenate([[0.0], traj["A.a"][:-1]])
    c_prev = np.concatenate([[0.0], traj["A.c"][:-1]])
    assert traj["A.c"].tolist() == (c_prev + ((-c_prev + (0.0 + -(2.0 * a_prev))) + 20.0)).tolist()
    # and the excitatory side is unchanged by adding the twin
    without = MIXED.replace("  a -| c: 2\n", "")
    plain = simulate(compile_module(tmp_path / "plain", without), 30)
    assert_bitwise_equal(plain["A.b"], traj["A.b"], "b with and without the twin")
    assert_bitwise_equal(plain["A.a"], traj["A.a"], "a with and without the twin")


def test_twin_of_a_bandpass_and_a_population_follow_their_originals(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: d, kind: input, init: 2.5}
          - {name: y, kind: bandpass, bandpass: {rise: 0.01, fall: 0.2}, iapp: 'where(step < 8, 30, 0)'}
          - {name: y.inh, twin_of: y, sign: inhibitory, kind: bandpass}
          - {name: code, kind: population, size: 4, driver: d + 0.01 * step, cm: 2}
          - {name: code.inh, kind: population, size: 4, twin_of: code, sign: inhibitory}
          - {name: e}
          - {name: i}
        synapses:
          y -> e: 1
          y.inh -| i: 1
          code.2 -> e: 1
          code.inh.2 -| i: 1
        """)
    traj = simulate(c, 40)
    assert_bitwise_equal(traj["A.y"], traj["A.y.inh"], "bandpass twin")
    for k in range(4):
        assert_bitwise_equal(traj[f"A.code.{k}"], traj[f"A.code.inh.{k}"], f"population twin {k}")
    assert traj["A.y"].max() > 0 and traj["A.code.2"].max() > 0


def test_twin_mistakes_are_reported(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: a}
          - {name: b}
          - {name: same, twin_of: a, sign: excitatory}
          - {name: own, twin_of: a, sign: inhibitory, iapp: 3}
          - {name: lost, twin_of: nosuch, sign: inhibitory}
        synapses:
          a -> b: 1
          b -> own: 1
        """))
    assert_problem(err, r"unit 'same': a twin declares the sign opposite to its original's", "m.yaml", 6)
    assert_problem(err, r"unit 'own': a twin copies 'iapp' from its original", "m.yaml", 7)
    assert_problem(err, r"unit 'lost': twin_of 'nosuch' is not a unit of this module", "m.yaml", 8)
    assert_problem(err, r"'own' is a twin of 'a' and copies its inputs; write the synapse onto the original",
                   "m.yaml", 11)


def test_conditions_cannot_write_a_twin(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: a}
          - {name: a.inh, twin_of: a, sign: inhibitory}
        conditions:
          - {name: poke, phase: post, set: {a.inh: 1}}
        """))
    assert_problem(err, r"'a.inh' is a twin and follows its original; write to 'a'", "m.yaml", 7)
