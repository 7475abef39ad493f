"""Conditions in each phase, synapse scaling, injections and couplings (fast engine = naive engine)."""

from __future__ import annotations

from nwn_testing import compile_module, simulate


def test_pre_condition_acts_in_the_same_step_and_post_in_the_next(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: p}
          - {name: q}
        conditions:
          - {name: kick_pre, phase: pre, when: step == 2, iapp: {p: 10}}
          - {name: kick_post, phase: post, when: step == 2, iapp: {q: 10}}
        """)
    traj = simulate(c, 3)
    assert traj["A.p"].tolist() == [0.0, 10.0, 10.0]
    assert traj["A.q"].tolist() == [0.0, 0.0, 10.0]


def test_pre_set_is_seen_by_the_synaptic_sum_of_the_same_step_and_post_set_by_the_next(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a1}
          - {name: b1}
          - {name: a2}
          - {name: b2}
        synapses:
          a1 -> b1: 1
          a2 -> b2: 1
        conditions:
          - {name: now, phase: pre, when: step == 1, set: {a1: 5}}
          - {name: later, phase: post, when: step == 1, set: {a2: 5}}
        """)
    traj = simulate(c, 2)
    assert traj["A.b1"].tolist() == [5.0, 0.0]
    assert traj["A.b2"].tolist() == [0.0, 5.0]
    assert traj["A.a2"][0] == 5.0  # a post set is the state after the step


def test_before_clip_sees_unclipped_values_and_after_clip_clipped_ones(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, iapp: 100}
          - {name: seen_before, kind: input}
          - {name: seen_after, kind: input}
        conditions:
          - {name: probe_before, phase: before_clip, set: {seen_before: x}}
          - {name: probe_after, phase: after_clip, set: {seen_after: x}}
        """, dynamics="{range: [0, 50]}")
    traj = simulate(c, 2)
    assert traj["A.seen_before"].tolist() == [100.0, 100.0]
    assert traj["A.seen_after"].tolist() == [50.0, 50.0]
    assert traj["A.x"].tolist() == [50.0, 50.0]


def test_before_clip_writes_are_clipped_and_after_clip_writes_are_not(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a}
          - {name: b}
        conditions:
          - {name: big_a, phase: before_clip, set: {a: 80}}
          - {name: big_b, phase: after_clip, set: {b: 80}}
        """, dynamics="{range: [0, 50]}")
    traj = simulate(c, 1)
    assert traj["A.a"][0] == 50.0
    assert traj["A.b"][0] == 80.0


def test_after_injections_sees_the_injected_values(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: s, kind: constant, init: 4}
          - {name: r}
          - {name: before, kind: input}
          - {name: after, kind: input}
        injections:
          - {name: feed, source: s, target: r, gain: 0.5}
        conditions:
          - {name: probe_before, phase: post, set: {before: r}}
          - {name: probe_after, phase: after_injections, set: {after: r}}
        """)
    traj = simulate(c, 2)
    assert traj["A.before"].tolist() == [0.0, 0.0]  # the membrane step leaks r back to 0 (cm 1)
    assert traj["A.after"].tolist() == [2.0, 2.0]
    assert traj["A.r"].tolist() == [2.0, 2.0]


def test_conditions_of_one_phase_run_in_declaration_order(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: x, kind: input}
        conditions:
          - {name: first, phase: after_clip, set: {x: 1}}
          - {name: second, phase: after_clip, set: {x: x + 10}}
          - {name: third, phase: after_clip, set: {x: x * 3}}
        """)
    assert simulate(c, 1)["A.x"][0] == 33.0


def test_actions_within_a_condition_are_sequential_in_the_order_written(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a, kind: input}
          - {name: b, kind: input}
          - {name: c}
          - {name: d}
        conditions:
          - name: forwards
            phase: post
            set: {a: 5, b: a + 1}
            iapp: {c: b * 2}
          - name: backwards
            phase: post
            iapp: {d: a}
            set: {a: 7}
        """)
    traj = simulate(c, 2)
    assert traj["A.b"][0] == 6.0  # b sees the a written just before
    assert traj["A.a"][0] == 7.0  # the later condition wrote 7 after reading a
    assert traj["A.c"][1] == 12.0  # iapp after set: 2 * 6, acting in the next step
    assert traj["A.d"][1] == 5.0  # iapp written before the set of 'backwards': it saw a = 5


def test_when_folding_to_false_removes_the_condition_for_that_instance(tmp_path):
    c = compile_module(tmp_path, """
        params: {gate: 1}
        units:
          - {name: x, kind: input}
        conditions:
          - {name: switch, phase: after_clip, when: gate and step >= 2, set: {x: 9}}
          - {name: always, phase: after_clip, when: gate, set: {x: x + 1}}
        """, names=("A", "B"), instance_params="{gate: [1, 0]}")
    summary = c.summary()
    assert summary["conditions"] == 2
    assert summary["condition_instances"] == 2  # both conditions for A, none for B
    statements = c.graph.graph["statements"]
    conditions = [(s.instance, s.label) for s in statements if s.group[1] == "condition"]
    assert conditions == [("A", "switch"), ("A", "always")]
    always = next(s for s in statements if s.label == "always")
    assert always.when is None  # folded to true: no test at run time
    traj = simulate(c, 2)
    assert traj["A.x"].tolist() == [1.0, 10.0]
    assert traj["B.x"].tolist() == [0.0, 0.0]


def test_scale_multiplies_a_synapse_weight_for_one_step_only(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a, kind: constant, init: 1}
          - {name: b}
        synapses:
          a -> b: 2
        conditions:
          - {name: boost, phase: pre, when: step == 2, scale: {a -> b: 3}}
        """)
    assert simulate(c, 4)["A.b"].tolist() == [2.0, 6.0, 2.0, 2.0]


def test_two_scales_of_one_synapse_multiply_and_apply_to_a_modulated_weight(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a, kind: constant, init: 2}
          - {name: g, kind: input, init: 1.5}
          - {name: b}
        synapses:
          a -> b: g * 2
        conditions:
          - {name: boost, phase: pre, when: step >= 2, scale: {a -> b: 3}}
          - {name: more, phase: pre, when: step == 3, scale: {a -> b: 0.5}}
        """)
    # weight g * 2 = 3, times 3 from step 2, times 1.5 in step 3; b = w * a with cm 1
    assert simulate(c, 4)["A.b"].tolist() == [6.0, 18.0, 9.0, 18.0]


def test_modulated_weight_is_reevaluated_every_step(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: a, kind: constant, init: 1}
          - {name: b}
        synapses:
          a -> b: step * 0.5
        """)
    assert simulate(c, 3)["A.b"].tolist() == [0.5, 1.0, 1.5]


def test_injection_adds_gain_times_source_after_the_update(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: s, kind: constant, init: 6}
          - {name: r, iapp: 4, cm: 2}
        injections:
          - {name: feed, source: s, target: r, gain: 0.5}
        """)
    expected, v = [], 0.0
    for _ in range(4):
        v = v + ((-v) + 4.0) / 2.0
        v = v + 0.5 * 6.0
        expected.append(v)
    assert simulate(c, 4)["A.r"].tolist() == expected
    assert expected[:2] == [5.0, 7.5]


def test_injection_with_reset_sets_the_target_to_zero_first(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: s, kind: constant, init: 6}
          - {name: r, iapp: 4, cm: 2}
        injections:
          - {name: feed, source: s, target: r, gain: 0.5, reset: true}
        """)
    assert simulate(c, 3)["A.r"].tolist() == [3.0, 3.0, 3.0]


def test_injections_run_one_at_a_time_in_declaration_order(tmp_path):
    body = """
        units:
          - {name: a, kind: constant, init: 5}
          - {name: b}
          - {name: c}
        injections:
    """
    forward = body + """
          - {name: ab, source: a, target: b}
          - {name: bc, source: b, target: c}
    """
    backward = body + """
          - {name: bc, source: b, target: c}
          - {name: ab, source: a, target: b}
    """
    fwd = simulate(compile_module(tmp_path / "f", forward), 1)
    bwd = simulate(compile_module(tmp_path / "b", backward), 1)
    assert (fwd["A.b"][0], fwd["A.c"][0]) == (5.0, 5.0)  # c sees the b just injected
    assert (bwd["A.b"][0], bwd["A.c"][0]) == (5.0, 0.0)  # c sees the b of the membrane update


def test_the_order_of_injections_into_one_target_fixes_the_floating_point_sum(tmp_path):
    def run(order: list[str]):
        injections = "\n".join(f"  - {{name: from_{s}, source: {s}, target: tgt, reset: true}}" for s in order)
        c = compile_module(tmp_path / "_".join(order), f"""
units:
  - {{name: big, kind: constant, init: 1.0e16}}
  - {{name: one, kind: constant, init: 1}}
  - {{name: minus, kind: constant, init: -1.0e16}}
  - {{name: tgt}}
injections:
{injections}
""")
        return simulate(c, 1)["A.tgt"][0]

    assert run(["big", "one", "minus"]) == ((0.0 + 1e16) + 1.0) + -1e16 == 0.0
    assert run(["big", "minus", "one"]) == ((0.0 + 1e16) + -1e16) + 1.0 == 1.0


COUPLED_MODULE = """
    ports: [out, recv]
    units:
      - {name: out, kind: input}
      - {name: recv}
"""


def _coupled(tmp_path, couplings: str, names=("A", "B", "C", "D")):
    return compile_module(tmp_path, COUPLED_MODULE, names=names, circuit=f"""
        params: {{g: 2, h: 0.25}}
        relations:
          pair: {{roles: [left, right], pairs: [[A, B], [C, D]]}}
        couplings:
        {couplings}
        """, instance_params="")


def test_coupling_expands_over_the_pairs_of_its_relation_from_role_to_role(tmp_path):
    c = _coupled(tmp_path, "  - {name: lr, relation: pair, from: left, to: right, source: out, target: recv, "
                           "gain: g}")
    assert c.inj_names == ["lr: A.out -> B.recv", "lr: C.out -> D.recv"]
    assert c.inj_gain.tolist() == [2.0, 2.0]
    c = _coupled(tmp_path / "rl", "  - {name: rl, relation: pair, from: right, to: left, source: out, "
                                  "target: recv, gain: h}")
    assert c.inj_names == ["rl: B.out -> A.recv", "rl: D.out -> C.recv"]
    assert c.inj_gain.tolist() == [0.25, 0.25]


def test_coupling_gain_mapping_gives_per_pair_gains_and_skips_unlisted_pairs(tmp_path):
    c = _coupled(tmp_path, "  - {name: some, relation: pair, from: left, to: right, source: out, target: recv, "
                           "gain: {C-D: g * 3}}")
    assert c.inj_names == ["some: C.out -> D.recv"]
    assert c.inj_gain.tolist() == [6.0]
    c = _coupled(tmp_path / "two", "  - {name: both_pairs, relation: pair, from: left, to: right, source: out, "
                                   "target: recv, gain: {A-B: 1, C-D: h}}")
    assert list(zip(c.inj_names, c.inj_gain.tolist())) == [("both_pairs: A.out -> B.recv", 1.0),
                                                            ("both_pairs: C.out -> D.recv", 0.25)]


def test_coupling_both_true_couples_each_pair_in_both_directions(tmp_path):
    c = _coupled(tmp_path, "  - {name: mutual, relation: pair, both: true, source: out, target: recv, gain: h}")
    assert c.inj_names == ["mutual: B.out -> A.recv", "mutual: A.out -> B.recv",
                           "mutual: D.out -> C.recv", "mutual: C.out -> D.recv"]
    inputs = [[[1.0, 2.0, 3.0, 4.0]]]  # out of A, B, C, D
    traj = simulate(c, 1, inputs=inputs)
    assert [traj[f"{i}.recv"][0] for i in "ABCD"] == [0.5, 0.25, 1.0, 0.75]


def test_couplings_expand_relations_then_pairs_then_couplings(tmp_path):
    c = _coupled(tmp_path, """
          - {name: first, relation: pair, from: left, to: right, source: out, target: recv, gain: 1}
          - {name: second, relation: pair, from: right, to: left, source: out, target: recv, gain: 1}""")
    assert c.inj_names == ["first: A.out -> B.recv", "second: B.out -> A.recv",
                           "first: C.out -> D.recv", "second: D.out -> C.recv"]


def test_coupling_reset_clears_the_receiving_port_before_the_injections(tmp_path):
    c = _coupled(tmp_path, "  - {name: lr, relation: pair, from: left, to: right, source: out, target: recv, "
                           "gain: 1, reset: true}")
    inputs = [[[1.0, 2.0, 3.0, 4.0]]] * 3
    traj = simulate(c, 3, inputs=inputs)
    assert traj["B.recv"].tolist() == [1.0, 1.0, 1.0]
    assert traj["D.recv"].tolist() == [3.0, 3.0, 3.0]
    assert sorted(c.names[i] for i in c.reset_units) == ["B.recv", "D.recv"]


def test_outputs_accumulate_over_the_steps_of_a_tick_and_respect_when(tmp_path):
    from nwn_testing import outputs_of

    c = compile_module(tmp_path, """
        units:
          - {name: x, kind: input, init: 2}
        outputs:
          - {name: o, expr: x * step, command: vel}
          - {name: gated, expr: 1, when: step > 1}
        """, dynamics="{steps_per_tick: 3}")
    out = outputs_of(c, 2)
    assert c.output_names == ["A.o", "A.gated"]
    assert c.output_commands == ["A.vel", None]
    assert out.tolist() == [[2.0 * (1 + 2 + 3), 2.0], [2.0 * (4 + 5 + 6), 3.0]]


def test_outputs_see_after_clip_writes_but_not_post_writes(tmp_path):
    from nwn_testing import outputs_of

    c = compile_module(tmp_path, """
        units:
          - {name: x, kind: input}
        conditions:
          - {name: early, phase: after_clip, set: {x: 5}}
          - {name: late, phase: post, set: {x: 100}}
        outputs:
          - {name: o, expr: x}
        """, dynamics="{steps_per_tick: 2}")
    assert outputs_of(c, 2).tolist() == [[10.0], [10.0]]
