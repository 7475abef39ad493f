"""Overlays: add / remove / override of every section, their order, and conflicts."""

from __future__ import annotations

import textwrap

import pytest
from nwn_testing import assert_problem, errors_of, make_circuit, simulate, write

from nwn_dsl import compile_circuit

MODULE = """
params: {k: 1}
ports: [a, b]
aliases: {hot: a > 5}
units:
  - {name: a, init: k}
  - {name: b}
  - {name: c, kind: input}
synapses:
  a -> b: 1
conditions:
  - {name: kick, phase: post, when: hot, set: {c: 1}}
injections:
  - {name: copy, source: a, target: c, gain: 1}
outputs:
  - {name: o, expr: a}
"""

CIRCUIT = """
params: {g: 2}
units:
  - {name: speed, kind: input, init: 1}
relations:
  pair: {roles: [left, right], pairs: [[A, B]]}
couplings:
  - {name: k, relation: pair, from: left, to: right, source: a, target: b, gain: g}
"""


@pytest.fixture
def base(tmp_path):
    return make_circuit(tmp_path, MODULE, names=("A", "B"), instance_params="{k: [1, 2]}", circuit=CIRCUIT)


def overlay(directory, name: str, body: str):
    return write(directory, name, f"nwn: 1\noverlay: {name.split('.')[0]}\n" + textwrap.dedent(body).lstrip("\n"))


def test_override_remove_and_add_units(base):
    o = overlay(base.parent, "o.yaml", """
        modules:
          m:
            units:
              override: {a: {init: 7}}
              remove: [c]
              add: [{name: d, kind: constant, init: 3}]
            injections: {remove: [copy]}
            conditions: {remove: [kick]}
        """)
    c = compile_circuit(base, [o])
    assert c.names == ["speed", "A.a", "A.b", "A.d", "B.a", "B.b", "B.d"]
    assert c.init.tolist() == [1.0, 7.0, 0.0, 3.0, 7.0, 0.0, 3.0]


def test_override_with_null_removes_a_field(base):
    o = overlay(base.parent, "o.yaml", "modules: {m: {units: {override: {a: {init: null}}}}}\n")
    assert compile_circuit(base, [o]).init.tolist()[1] == 0.0


def test_override_remove_and_add_synapses(base):
    o = overlay(base.parent, "o.yaml", """
        modules:
          m:
            units: {add: [{name: e}]}
            synapses:
              override: {a -> b: 5}
              add: {b -| e: 0.5}
        """)
    c = compile_circuit(base, [o])
    i = c.index
    assert c.we[i("A.b"), i("A.a")] == 5.0
    assert c.wi[i("A.e"), i("A.b")] == 0.5
    o2 = overlay(base.parent, "o2.yaml", "modules: {m: {synapses: {remove: [a -> b]}}}\n")
    assert compile_circuit(base, [o2]).we.nnz == 0


def test_override_and_add_conditions_and_aliases(base):
    o = overlay(base.parent, "o.yaml", """
        modules:
          m:
            aliases: {override: {hot: a > -1}}
            conditions:
              override: {kick: {set: {c: 9}}}
              add: [{name: late, phase: after_injections, set: {b: 4}}]
        """)
    c = compile_circuit(base, [o])
    traj = simulate(c, 1)
    assert traj["A.b"][0] == 4.0
    assert traj["A.c"][0] == 9.0  # the overridden alias makes kick fire, with its overridden action (+ a = 0)
    labels = [(s.instance, s.label) for s in c.graph.graph["statements"] if s.group[1] == "condition"]
    assert labels == [("A", "kick"), ("B", "kick"), ("A", "late"), ("B", "late")]
    assert simulate(compile_circuit(base), 1)["A.c"][0] == 0.0  # without the overlay kick does not fire


def test_global_module_and_instance_params(base):
    o = overlay(base.parent, "o.yaml", """
        params: {g: 4}
        add_params: {h: 1}
        instances: {params: {k: [10, 20]}}
        """)
    c = compile_circuit(base, [o])
    assert c.params["g"] == 4.0 and c.params["h"] == 1.0
    assert c.init.tolist() == [1.0, 10.0, 0.0, 0.0, 20.0, 0.0, 0.0]
    assert c.inj_gain.tolist()[-1] == 4.0  # the coupling gain g is folded after the overlay
    o2 = overlay(base.parent, "o2.yaml", "modules: {m: {params: {k: 5}}}\n")
    assert compile_circuit(base, [o2]).init.tolist()[1] == 1.0  # the instance table still wins over the default


def test_override_and_remove_couplings_and_relations(base):
    o = overlay(base.parent, "o.yaml", """
        couplings:
          override: {k: {gain: 0.5, from: right, to: left}}
        """)
    c = compile_circuit(base, [o])
    assert c.inj_names[-1] == "k: B.a -> A.b" and c.inj_gain[-1] == 0.5
    o2 = overlay(base.parent, "o2.yaml", """
        couplings: {remove: [k]}
        relations: {remove: [pair]}
        """)
    assert compile_circuit(base, [o2]).inj_names == ["copy: A.a -> A.c", "copy: B.a -> B.c"]
    o3 = overlay(base.parent, "o3.yaml", """
        relations:
          override: {pair: {pairs: [[B, A]]}}
          add: {other: {roles: [p, q], pairs: [[A, B]]}}
        couplings:
          add: [{name: k2, relation: other, both: true, source: a, target: a}]
        """)
    assert compile_circuit(base, [o3]).inj_names[2:] == ["k: B.a -> A.b", "k2: B.a -> A.a", "k2: A.a -> B.a"]


def test_overlays_apply_in_the_order_given(base):
    first = overlay(base.parent, "first.yaml", "modules: {m: {units: {add: [{name: d, init: 1}]}}}\n")
    second = overlay(base.parent, "second.yaml", "modules: {m: {units: {override: {d: {init: 2}}}}}\n")
    third = overlay(base.parent, "third.yaml", "modules: {m: {units: {override: {d: {init: 3}}}}}\n")
    c = compile_circuit(base, [first, second, third])
    assert c.init[c.index("A.d")] == 3.0
    c = compile_circuit(base, [first, third, second])
    assert c.init[c.index("A.d")] == 2.0
    assert c.overlays == [str(p.resolve()) for p in (first, third, second)]
    err = errors_of(base, [second, first])  # d does not exist yet when 'second' applies
    assert_problem(err, r"cannot patch unit 'd': it does not exist", "second.yaml", 3)


@pytest.mark.parametrize("body, message, line", [
    ("modules: {m: {units: {add: [{name: a}]}}}\n", r"cannot add unit 'a': it already exists \(at .*m\.yaml:7:12\); "
                                                    r"use override", 3),
    ("modules: {m: {units: {remove: [zz]}}}\n", r"cannot patch unit 'zz': it does not exist", 3),
    ("modules: {m: {units: {override: {aa: {init: 1}}}}}\n",
     r"cannot patch unit 'aa': it does not exist \(did you mean 'a'\?\)", 3),
    ("modules: {m: {units: {override: {a: {name: z}}}}}\n", r"an override cannot rename", 3),
    ("modules: {m: {synapses: {remove: [b -> a]}}}\n", r"cannot patch synapse 'b -> a': it does not exist", 3),
    ("modules: {m: {synapses: {override: {a -| b: 1}}}}\n", r"cannot patch synapse 'a -\| b': it does not exist", 3),
    ("modules: {m: {synapses: {add: {a -> b: 2}}}}\n", r"cannot add synapse 'a -> b': it already exists", 3),
    ("modules: {m: {conditions: {remove: [kik]}}}\n",
     r"cannot patch condition 'kik': it does not exist \(did you mean 'kick'\?\)", 3),
    ("modules: {m: {aliases: {override: {cold: 1}}}}\n", r"cannot patch alias 'cold': it does not exist", 3),
    ("modules: {m: {params: {kk: 1}}}\n", r"cannot set module 'm' param 'kk': it does not exist", 3),
    ("modules: {m: {add_params: {k: 1}}}\n", r"cannot add param 'k': it already exists", 3),
    ("modules: {mm: {}}\n", r"cannot patch module 'mm': it does not exist \(did you mean 'm'\?\)", 3),
    ("modules: {m: {unit: {}}}\n", r"unknown module patch section 'unit' \(did you mean 'units'\?\)", 3),
    ("modules: {m: {units: {ad: []}}}\n", r"unknown key 'ad' in overlay section 'units'", 3),
    ("params: {gg: 1}\n", r"cannot set global param 'gg': it does not exist \(did you mean 'g'\?\)", 3),
    ("instances: {params: {kk: [1, 2]}}\n", r"cannot set instance param 'kk': no instantiated module has it", 3),
    ("couplings: {override: {kk: {gain: 1}}}\n", r"cannot patch coupling 'kk': it does not exist", 3),
    ("couplings: {add: [{name: k, relation: pair, both: true, source: a, target: a}]}\n",
     r"cannot add coupling 'k': it already exists", 3),
    ("relations: {remove: [pairs]}\n", r"cannot patch relation 'pairs': it does not exist", 3),
    ("relations: {add: {pair: {roles: [a, b], pairs: []}}}\n", r"cannot add relation 'pair': it already exists", 3),
    ("units: {remove: [speed], add: [{name: speed}]}\n", None, None),
    ("modules: {m: {units: {remove: 5}}}\n", r"'remove' takes a list of unit names", 3),
    ("modules: {m: {units: {remove: [[a]]}}}\n", r"'remove' takes a list of unit names, got \['a'\]", 3),
    ("modules: {m: {units: {override: [a]}}}\n", r"'override' maps unit names to the fields to change", 3),
    ("instances: {params: 3}\n", r"'params' maps instance parameter names to values", 3),
    ("relations: {override: {pair: 3}}\n", r"a relation override is a mapping", 3),
    ("modules: [m]\n", r"'modules' maps module names to patches", 3),
])
def test_overlay_conflicts_and_mistakes_are_located(base, body, message, line):
    o = overlay(base.parent, "o.yaml", body)
    if message is None:  # removing then adding in one overlay is fine: remove runs first
        assert compile_circuit(base, [o]).kind[0] != 3
        return
    err = errors_of(base, [o])
    assert_problem(err, message, "o.yaml", line)


def test_an_overlay_file_that_is_not_an_overlay(base):
    err = errors_of(base, [base.parent / "m.yaml"])
    assert_problem(err, r"is a module document, not an overlay", "m.yaml", 2)


def test_overlay_dynamics_patch(base):
    o = overlay(base.parent, "o.yaml", "dynamics: {steps_per_tick: 4, cm: 2}\n")
    c = compile_circuit(base, [o])
    assert c.steps_per_tick == 4
    assert c.cm.tolist()[1] == 2.0


@pytest.mark.parametrize("bad_params", ["true", "[k]"])
def test_an_instance_overlay_on_a_base_with_malformed_instance_params_is_a_located_error(tmp_path, bad_params):
    """Found by fuzzing: the overlay step crashed (TypeError) instead of letting the base be reported."""
    base = make_circuit(tmp_path, MODULE, names=("A", "B"), instance_params=bad_params, circuit=CIRCUIT)
    o = overlay(tmp_path, "o.yaml", "instances: {params: {k: [3, 4]}}\n")
    err = errors_of(base, [o])
    assert_problem(err, r"cannot set instance param 'k': the base's instance 'params' at .*c\.yaml:8:\d+ "
                   r"is not a mapping", "o.yaml", 3)


def test_overlays_leave_the_cached_documents_of_the_base_unchanged():
    # Parsed files are cached by content (nwn_dsl.yamlio); an overlay must patch copies only.
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "circuits" / "neurowalknet"
    before = compile_circuit(root / "hexapod.yaml").content_hash()
    for overlay in ("experiments/borgmann.yaml", "experiments/backward.yaml", "hypotheses/knebel_symmetry_break.yaml"):
        assert compile_circuit(root / "hexapod.yaml", [root / overlay]).content_hash() != before
    assert compile_circuit(root / "hexapod.yaml").content_hash() == before
