"""Modules, parameter tables, templates, global scope and topology expansion."""

from __future__ import annotations

import numpy as np
from nwn_testing import assert_problem, compile_module, errors_of, make_circuit, simulate, write

from nwn_dsl import compile_circuit


def test_instances_get_their_own_parameter_values(tmp_path):
    c = compile_module(tmp_path, """
        params: {k: 1, triple: k * 3}
        units:
          - {name: x, init: triple, iapp: k}
        """, names=("A", "B", "C"), instance_params="{k: [1, 2, 0.5]}")
    assert c.names == ["A.x", "B.x", "C.x"]
    assert c.init.tolist() == [3.0, 6.0, 1.5]
    traj = simulate(c, 1)
    assert [traj[f"{i}.x"][0] for i in "ABC"] == [3.0 + (-3.0 + 1), 6.0 + (-6.0 + 2), 1.5 + (-1.5 + 0.5)]


def test_a_single_table_value_applies_to_every_instance(tmp_path):
    c = compile_module(tmp_path, "params: {k: 1}\nunits:\n  - {name: x, init: k}\n", names=("A", "B"),
                       instance_params="{k: 4}")
    assert c.init.tolist() == [4.0, 4.0]


def test_defaults_apply_when_the_table_omits_a_param(tmp_path):
    c = compile_module(tmp_path, "params: {k: 1, j: 7}\nunits:\n  - {name: x, init: k + j}\n", names=("A", "B"),
                       instance_params="{k: [1, 2]}")
    assert c.init.tolist() == [8.0, 9.0]


def test_instance_values_and_defaults_may_use_global_params(tmp_path):
    c = compile_module(tmp_path, "params: {k: gain + 1, j: 1}\nunits:\n  - {name: x, init: k * j}\n",
                       names=("A", "B"), instance_params="{j: [gain * 2, 1]}", circuit="params: {gain: 3}\n")
    assert c.init.tolist() == [(3 + 1) * (3 * 2), 4.0]


def test_param_cycles_are_errors_with_the_chain(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {a: b + 1, b: a * 2}\nunits:\n  - {name: x, init: a}\n"))
    assert_problem(err, r"param \(instance A\) 'a' depends on itself \(a -> b -> a\)", "m.yaml", 3, 13)


def test_global_param_cycle(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units:\n  - {name: x}\n", circuit="params: {p: q, q: p}\n"))
    assert_problem(err, r"global param 'p' depends on itself \(p -> q -> p\)", "c.yaml", 8, 13)


def test_param_using_state_is_rejected(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {k: x + 1}\nunits:\n  - {name: x}\n"))
    assert_problem(err, r"param 'k': 'x' is a unit, but only numbers and params are allowed here", "m.yaml", 3, 13)


def test_global_units_and_params_are_visible_in_modules_and_keep_their_names(tmp_path):
    c = compile_module(tmp_path, "units:\n  - {name: x, iapp: velocity * gain}\n", names=("A", "B"), circuit="""
        params: {gain: 0.5}
        units:
          - {name: velocity, kind: input, init: 30}
        """)
    assert c.names == ["velocity", "A.x", "B.x"]
    assert c.input_names == ["velocity"]
    traj = simulate(c, 1)
    assert traj["A.x"][0] == traj["B.x"][0] == 15.0


def test_module_parts_are_merged_in_include_order(tmp_path):
    write(tmp_path, "part2.yaml", "nwn: 1\nmodule: m\nunits: [{name: second}]\nsynapses: {first -> second: 2}\n")
    c = compile_module(tmp_path, "include: [part2.yaml]\nunits: [{name: first}]\n")
    assert c.names == ["A.first", "A.second"]
    assert c.we.toarray().tolist() == [[0.0, 0.0], [2.0, 0.0]]


def test_two_modules_with_their_own_instances(tmp_path):
    write(tmp_path, "other.yaml", "nwn: 1\nmodule: other\nparams: {w: 1}\nunits: [{name: y, init: w}]\n")
    path = make_circuit(tmp_path, "include: [other.yaml]\nunits: [{name: x}]\n", names=("A",))
    text = path.read_text() + "  - {module: other, names: [P, Q], params: {w: [5, 6]}}\n"
    path.write_text(text.replace("instances:\n  module: m\n  names: [A]\n",
                                 "instances:\n  - {module: m, names: [A]}\n"))
    c = compile_circuit(path)
    assert c.names == ["A.x", "P.y", "Q.y"]
    assert c.init.tolist() == [0.0, 5.0, 6.0]
    assert c.summary()["modules"] == {"m": 1, "other": 2}


def test_templates_expand_units_and_synapses_with_index_expressions(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - for: {i: 0..3}
            name: ring.{i}
            ref: 221 + i
            init: i * 0.5
        synapses:
          - for: {i: 0..2}
            ring.{i} -> ring.{i+1}: 1 + i
          - for: {i: [1, 3]}
            ring.3 -| ring.{i-1}: 0.25 * i
        """)
    assert c.names == [f"A.ring.{i}" for i in range(4)]
    assert c.unit_ref.tolist() == [221, 222, 223, 224]
    assert c.init.tolist() == [0.0, 0.5, 1.0, 1.5]
    we = np.zeros((4, 4))
    wi = np.zeros((4, 4))
    for i in range(3):
        we[i + 1, i] = 1 + i  # row = post, column = pre
    for i in (1, 2, 3):  # [1, 3] is the inclusive range 1..3
        wi[i - 1, 3] = 0.25 * i
    assert c.we.toarray().tolist() == we.tolist()
    assert c.wi.toarray().tolist() == wi.tolist()


def test_template_over_two_indices(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - for: {i: 0..1, j: 0..2}
            name: grid.{i}.{j}
            init: 10 * i + j
        """)
    assert c.names == [f"A.grid.{i}.{j}" for i in range(2) for j in range(3)]
    assert c.init.tolist() == [0.0, 1.0, 2.0, 10.0, 11.0, 12.0]


def test_population_elements_get_consecutive_refs(tmp_path):
    c = compile_module(tmp_path, "units:\n  - {name: code, kind: population, size: 3, driver: 1, ref: 40}\n")
    assert c.names == ["A.code.0", "A.code.1", "A.code.2"]
    assert c.unit_ref.tolist() == [40, 41, 42]


def test_topology_expands_couplings_over_every_pair(tmp_path):
    names = ("FL", "FR", "ML", "MR", "HL", "HR")
    c = compile_module(tmp_path, "ports: [o, i]\nunits:\n  - {name: o}\n  - {name: i}\n", names=names, circuit="""
        params: {g: 1.5}
        relations:
          ipsi: {roles: [anterior, posterior], pairs: [[FL, ML], [ML, HL], [FR, MR], [MR, HR]]}
          contra: {roles: [left, right], pairs: [[FL, FR], [ML, MR], [HL, HR]]}
        couplings:
          - {name: r1, relation: ipsi, from: posterior, to: anterior, source: o, target: i, gain: g}
          - {name: r2, relation: contra, both: true, source: o, target: i, gain: {FL-FR: 2, HL-HR: 3}}
        """)
    assert c.inj_names == [
        "r1: ML.o -> FL.i", "r1: HL.o -> ML.i", "r1: MR.o -> FR.i", "r1: HR.o -> MR.i",
        "r2: FR.o -> FL.i", "r2: FL.o -> FR.i", "r2: HR.o -> HL.i", "r2: HL.o -> HR.i",
    ]
    assert c.inj_gain.tolist() == [1.5] * 4 + [2.0, 2.0, 3.0, 3.0]


def test_module_injections_are_expanded_per_instance(tmp_path):
    c = compile_module(tmp_path, """
        params: {g: 1}
        units: [{name: a}, {name: b}]
        injections:
          - {name: copy, source: a, target: b, gain: g * 2}
        """, names=("A", "B"), instance_params="{g: [1, 3]}")
    assert c.inj_names == ["copy: A.a -> A.b", "copy: B.a -> B.b"]
    assert c.inj_gain.tolist() == [2.0, 6.0]


def test_recordings_resolve_per_instance(tmp_path):
    c = compile_module(tmp_path, "units: [{name: a}, {name: b}]\n", names=("A", "B"), circuit="""
        recordings:
          module: m
          swing: a > b
          mn: [a, b]
        """)
    assert c.recordings["instances"] == ["A", "B"]


def test_recording_of_a_missing_unit_is_an_error(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units: [{name: a}]\n", circuit="recordings: {module: m, mn: [a, bb]}\n"))
    assert_problem(err, r"recording 'mn': no unit 'bb' in module 'm'", "c.yaml")
