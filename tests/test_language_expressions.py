"""The expression grammar: precedence, evaluation order, names, division, rejections."""

from __future__ import annotations

import math

import numpy as np
import pytest
from nwn_testing import assert_problem, compile_module, errors_of, make_circuit, simulate

from nwn_dsl import expr as ex

A, B, C = 0.1, 0.2, 0.3  # (A + B) + C != A + (B + C) in binary floating point

#: expression -> its value computed with Python floats (truth values as 1.0 / 0.0)
CASES = {
    "a + b + c": (A + B) + C,
    "a + (b + c)": A + (B + C),
    "c - b - a": (C - B) - A,
    "c - (b - a)": C - (B - A),
    "a / b / c": (A / B) / C,
    "a / (b / c)": A / (B / C),
    "a * b * c": (A * B) * C,
    "a * (b * c)": A * (B * C),
    "a + b * c": A + (B * C),
    "a * b + c * a": (A * B) + (C * A),
    "a - b / c * a": A - ((B / C) * A),
    "-a * b": (-A) * B,
    "a - -b": A - (-B),
    "--a": A,
    "+a": A,
    "a < b": 1.0,
    "a + b >= c": float(A + B >= C),
    "a + b == c": float(A + B == C),
    "a + b != c": float(A + B != C),
    "(a < b) == 1": 1.0,
    "not a < b": 0.0,
    "not a": 0.0,
    "not not a": 1.0,
    "not (a - b)": 0.0,  # a negative number is true
    "where(a - b, 1, 2)": 1.0,
    "a or b and 0": 1.0,
    "(a or b) and 0": 0.0,
    "0 and b or c": 1.0,
    "not 0 and 0": 0.0,
    "a > b or b > a and c": 1.0,
    "min(a, b)": min(A, B),
    "max(a, b, c)": max(A, B, C),
    "min(c, b, a) + max(a, b)": min(C, B, A) + max(A, B),
    "abs(a - b)": abs(A - B),
    "clip(a + b, b, c)": min(max(A + B, B), C),
    "clip(1, b, c)": C,
    "where(a > b, a, b)": B,
    "where(a - a, 1, 2)": 2.0,
    "sin(a) * cos(b)": math.sin(A) * math.cos(B),
    "1e3 * a": 1e3 * A,
    ".5 + a": 0.5 + A,
    "2. * a": 2.0 * A,
    "1.5e-2 / a": 1.5e-2 / A,
}


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    """Every case evaluated at run time by both engines (the names are input units)."""
    cases = list(CASES)
    probes = "\n".join(f"  - {{name: p{i}, kind: input}}" for i in range(len(cases)))
    sets = "\n".join(f"      p{i}: '{text}'" for i, text in enumerate(cases))
    tmp = tmp_path_factory.mktemp("expressions")
    body = f"""
units:
  - {{name: a, kind: input, init: {A}}}
  - {{name: b, kind: input, init: {B}}}
  - {{name: c, kind: input, init: {C}}}
{probes}
conditions:
  - name: evaluate
    phase: after_clip
    set:
{sets}
"""
    c = compile_module(tmp, body)
    run = simulate(c, 1)
    runtime = {text: run[f"A.p{i}"][0] for i, text in enumerate(cases)}
    return runtime


@pytest.mark.parametrize("text", list(CASES))
def test_run_time_evaluation_matches_python_floats(evaluated, text):
    assert evaluated[text] == CASES[text], text


@pytest.mark.parametrize("text", list(CASES))
def test_compile_time_folding_matches_python_floats(text):
    value = ex.constant_value(text, {"a": A, "b": B, "c": C})
    assert value == CASES[text], text


def test_folding_and_run_time_agree_on_the_order_that_matters():
    assert (A + B) + C != A + (B + C)  # the premise of the order tests
    assert ex.constant_value("a + b + c", {"a": A, "b": B, "c": C}) == (A + B) + C
    assert ex.to_text(ex.parse("a - b - c * d / e")) == "((a - b) - ((c * d) / e))"
    assert ex.to_text(ex.parse("min(a, b, c)")) == "min(min(a, b), c)"
    assert ex.to_text(ex.parse("not a and b or c")) == "(((not a) and b) or c)"


def test_param_expressions_are_folded_into_unit_fields(tmp_path):
    c = compile_module(tmp_path, """
        params: {base: 0.1, scale: 'base * 3 + 0.2', cmv: 'scale * 10'}
        units:
          - {name: x, init: 'base + scale + 0.3', cm: cmv}
        """, circuit="params: {glob: 2}\n")
    assert c.init.tolist() == [(0.1 + (0.1 * 3 + 0.2)) + 0.3]
    assert c.cm.tolist() == [(0.1 * 3 + 0.2) * 10]


def test_unknown_name_in_an_expression_is_located_at_the_name(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: x}
          - {name: yy}
          - {name: z, iapp: x + y * 2}
        """))
    # '  - {name: z, iapp: x + y * 2}': the expression starts in column 21, 'y' is 4 characters in
    assert_problem(err, r"unit 'z' iapp: unknown name 'y' \(did you mean 'yy'\?\) in module 'm'", "m.yaml", 6, 25)


def test_position_of_a_syntax_error_inside_a_quoted_expression(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        units:
          - {name: x, iapp: '1 + (2 * ) + 3'}
        """))
    assert_problem(err, r"unit 'x' iapp: unexpected '\)' in '1 \+ \(2 \* \) \+ 3'", "m.yaml", 4, 22 + 9)


def test_division_by_a_constant_zero_is_a_compile_time_error(tmp_path):
    err = errors_of(make_circuit(tmp_path, """
        params: {z: 0}
        units:
          - {name: x, iapp: x / (z * 2)}
        """))
    assert_problem(err, r"unit 'x' iapp \(instance A\): division by zero", "m.yaml", 5)
    with pytest.raises(ex.ExpressionError, match="division by zero"):
        ex.constant_value("1 / (2 - 2)", {})


def test_division_by_zero_at_run_time_follows_ieee(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: zero, kind: input, init: 0}
          - {name: one, kind: input, init: 1}
          - {name: pinf, kind: input}
          - {name: ninf, kind: input}
          - {name: nan, kind: input}
        conditions:
          - {name: divide, phase: after_clip, set: {pinf: one / zero, ninf: -one / zero, nan: zero / zero}}
        """)
    traj = simulate(c, 1)
    assert traj["A.pinf"][0] == np.inf
    assert traj["A.ninf"][0] == -np.inf
    assert np.isnan(traj["A.nan"][0])


def test_sine_and_cosine_of_infinity_are_nan_when_folded_and_at_run_time(tmp_path):
    for func in ("sin", "cos"):
        assert np.isnan(ex.constant_value(f"{func}(big * 10)", {"big": 1e308}))
        assert np.isnan(ex.constant_value(f"{func}(-big * 10)", {"big": 1e308}))
    c = compile_module(tmp_path, """
        units:
          - {name: big, kind: input, init: 1e308}
          - {name: s, kind: input}
          - {name: k, kind: input}
        conditions:
          - {name: trig, phase: after_clip, set: {s: sin(big * 10), k: cos(big * 10)}}
        """)
    traj = simulate(c, 1)
    assert np.isnan(traj["A.s"][0]) and np.isnan(traj["A.k"][0])


def test_nan_from_run_time_division_propagates_through_the_membrane(tmp_path):
    c = compile_module(tmp_path, """
        units:
          - {name: zero, kind: input, init: 0}
          - {name: x, iapp: zero / zero}
          - {name: y}
        synapses:
          x -> y: 1
        """)
    traj = simulate(c, 2)
    assert np.isnan(traj["A.x"]).all()
    assert np.isnan(traj["A.y"][1])


@pytest.mark.parametrize("text, message, offset", [
    ("x.__class__(1)", "unknown function 'x.__class__'", 0),
    ("x[0]", "unexpected character '['", 1),
    ("'abc'", "unexpected character", 0),
    ('"abc"', "unexpected character", 0),
    ("x ** 2", "'**' is not supported", 2),
    ("lambda: 1", "unexpected character ':'", 6),
    ("lambda x: x", "unexpected character ':'", 8),
    ("exp(1)", "unknown function 'exp'", 0),
    ("__import__('os')", "unexpected character", 11),
    ("__import__(os)", "unknown function '__import__'", 0),
    ("1 < x < 2", "chained comparisons are not supported", 6),
    ("1 == 1 == 1", "chained comparisons are not supported", 7),
    ("1 if x else 2", "unexpected 'if'", 2),
    ("x; y", "unexpected character ';'", 1),
    ("x @ y", "unexpected character '@'", 2),
    ("1 +", "the expression ends too early", 3),
    ("(1 + 2", "expected ')' but found the end of the expression", 6),
    ("", "empty expression", 0),
    ("min(1)", "min() takes at least 2 argument(s), got 1", 0),
    ("abs(1, 2)", "abs() takes 1 argument(s), got 2", 0),
    ("clip(1, 2)", "clip() takes 3 argument(s), got 2", 0),
    ("iapp(1 + x)", "iapp() takes a unit name", 0),
    ("x y", "unexpected 'y'", 2),
    ("1 2", "unexpected '2'", 2),
    ("x = 1", "unexpected character '='", 2),
    ("a and", "the expression ends too early", 5),
    ("not", "the expression ends too early", 3),
])
def test_anything_outside_the_grammar_is_a_syntax_error_with_its_position(text, message, offset):
    with pytest.raises(ex.ExpressionError) as info:
        ex.parse(text)
    assert message in str(info.value)
    assert info.value.offset == offset


def test_attribute_access_is_just_an_unknown_dotted_name(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units:\n  - {name: x, iapp: x.__class__}\n"))
    assert_problem(err, r"unknown name 'x.__class__'", "m.yaml", 4, 21)


@pytest.mark.parametrize("value, message", [(True, "booleans are not expressions"),
                                             ([1, 2], "expected an expression, got list")])
def test_non_expression_values_are_rejected(value, message):
    with pytest.raises(ex.ExpressionError, match=message):
        ex.parse(value)


def test_a_number_too_large_for_a_float_is_rejected():
    with pytest.raises(ex.ExpressionError, match="beyond the double range"):
        ex.parse(10 ** 400)
    with pytest.raises(ex.ExpressionError, match="the number 1e999 is beyond the double range"):
        ex.parse("x + 1e999")


def test_iapp_of_a_parameter_is_rejected(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {k: 1}\nunits:\n  - {name: a, iapp: iapp(k)}\n"))
    assert_problem(err, r"iapp\(\) takes a unit, and 'k' is a param", "m.yaml", 5, 26)


def test_state_is_not_allowed_in_constant_fields(tmp_path):
    err = errors_of(make_circuit(tmp_path, "units:\n  - {name: a}\n  - {name: b, cm: a + 1, init: step}\n"))
    assert_problem(err, r"unit 'b' cm: 'a' is a unit, but only numbers and params are allowed here", "m.yaml", 5, 19)
    assert_problem(err, r"unit 'b' init: 'step' is a builtin", "m.yaml", 5, 32)


def test_aliases_are_substituted_at_the_point_of_use(tmp_path):
    c = compile_module(tmp_path, """
        aliases: {double: 2 * x, more: double + 1}
        units:
          - {name: x, kind: input, init: 3}
          - {name: y, kind: input}
        conditions:
          - {name: use, phase: after_clip, set: {x: more, y: more}}
        """)
    traj = simulate(c, 1)
    assert traj["A.x"][0] == 7.0
    assert traj["A.y"][0] == 15.0  # evaluated again with the new x


def test_division_by_a_per_instance_zero_names_the_instance(tmp_path):
    err = errors_of(make_circuit(tmp_path, "params: {k: 1}\nunits:\n  - {name: x, iapp: 1 / k}\n", names=("A", "B"),
                                 instance_params="{k: [2, 0]}"))
    assert len(err.problems) == 1
    assert_problem(err, r"unit 'x' iapp \(instance B\): division by zero", "m.yaml", 5)


@pytest.mark.parametrize("text", ["(" * 3000 + "1" + ")" * 3000, " + ".join(["x"] * 3000), "-" * 3000 + "1",
                                  "not " * 3000 + "x"])
def test_deeply_nested_expressions_are_syntax_errors_not_crashes(text):
    with pytest.raises(ex.ExpressionError, match="nested too deeply"):
        ex.parse(text)


def test_a_long_but_shallow_expression_is_fine(tmp_path):
    c = compile_module(tmp_path, "units:\n  - {name: x, kind: input, init: 1}\n  - {name: y, iapp: '"
                       + " + ".join(["x"] * 150) + "'}\n")
    assert simulate(c, 1)["A.y"][0] == 150.0
