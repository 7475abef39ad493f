"""Every number a circuit can hold has an allowed range, checked at validation with its location.

The first tests walk the schema (``nwn_dsl.schema`` and the ``run:`` block): every integer or
float that a field can hold (inside unions, lists, tuples and mappings) must carry a
:class:`nwn_dsl.ranges.Range`, and a value outside it must fail with a message that states
the range. A numeric field added without a range fails here. The other tests cover the numbers
outside the schema (parameters, synapse weights, template ranges, folded constants, ``--set``)
and the crash that started it: an integer beyond 64 bits as a ``ref:`` of the real circuit.
"""

from __future__ import annotations

import re
import shutil
import types
import typing
from pathlib import Path

import pytest
from nwn_testing import assert_problem, errors_of, make_circuit
from pydantic import BaseModel, TypeAdapter, ValidationError

from nwn_dsl import CircuitError, load_circuit, run_block, schema
from nwn_dsl.ranges import Range

REPO = Path(__file__).resolve().parents[1]

MODELS = [obj for module in (schema, run_block) for obj in vars(module).values()
          if isinstance(obj, type) and issubclass(obj, BaseModel) and obj.__module__ == module.__name__
          and not obj.__name__.startswith("_")]


def _numeric_leaves(tp, ranges: tuple[Range, ...] = ()):
    """Yield the ranges that govern each int or float a value of type ``tp`` can hold."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *meta = typing.get_args(tp)
        yield from _numeric_leaves(base, ranges + tuple(m for m in meta if isinstance(m, Range)))
    elif origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(tp):
            yield from _numeric_leaves(arg, ranges)
    elif origin in (list, tuple):
        for arg in typing.get_args(tp):
            if arg is not Ellipsis:
                yield from _numeric_leaves(arg, ranges)
    elif origin is dict:
        yield from _numeric_leaves(typing.get_args(tp)[1], ranges)
    elif tp in (int, float):
        yield tp, ranges


def _fields():
    for model in MODELS:
        for name, info in model.model_fields.items():
            own = tuple(m for m in info.metadata if isinstance(m, Range))
            leaves = list(_numeric_leaves(info.annotation, own))
            if leaves:
                yield model, name, info, leaves


FIELDS = list(_fields())


def test_the_walk_sees_the_numeric_fields_of_the_schema():
    names = {f"{m.__name__}.{n}" for m, n, _, _ in FIELDS}
    assert {"UnitSpec.ref", "UnitSpec.size", "UnitSpec.init", "Bandpass.rise", "DynamicsSpec.dt",
            "DynamicsSpec.steps_per_tick", "DynamicsSpec.range", "InstancesSpec.params", "CouplingSpec.gain",
            "ConditionSpec.set", "RunBlock.duration", "AnalysisBlock.t_start"} <= names
    assert len(FIELDS) >= 25


@pytest.mark.parametrize("model, name, info, leaves", FIELDS, ids=[f"{m.__name__}.{n}" for m, n, _, _ in FIELDS])
def test_every_numeric_field_of_the_schema_has_a_range(model, name, info, leaves):
    for tp, ranges in leaves:
        assert ranges, f"{model.__name__}.{name}: a {tp.__name__} without a Range (add Annotated[..., Range(...)])"


def _bad(tp, ranges: tuple[Range, ...]):
    """Values outside every range that governs a leaf: beyond 64 bits, beyond the doubles, nan, inf."""
    if any(r.integer for r in ranges):
        return [10 ** 23, -(10 ** 23), 2 ** 64]
    return [float("nan"), float("inf"), float("-inf"), 10 ** 400]


def _wrap(tp, value):
    """A value of type ``tp`` that holds ``value`` at one numeric leaf (and valid numbers elsewhere)."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _wrap(typing.get_args(tp)[0], value)
    if origin in (typing.Union, types.UnionType):
        for arg in typing.get_args(tp):
            if arg is not type(None) and list(_numeric_leaves(arg)):
                return _wrap(arg, value)
    if origin is list:
        return [_wrap(typing.get_args(tp)[0], value)]
    if origin is tuple:
        return tuple(_wrap(a, value) if i == 0 else 1 for i, a in enumerate(typing.get_args(tp)))
    if origin is dict:
        return {"k": _wrap(typing.get_args(tp)[1], value)}
    return value


@pytest.mark.parametrize("model, name, info, leaves", FIELDS, ids=[f"{m.__name__}.{n}" for m, n, _, _ in FIELDS])
def test_a_number_outside_the_range_of_a_field_fails_and_says_the_range(model, name, info, leaves):
    tp = typing.Annotated[info.annotation, *info.metadata] if info.metadata else info.annotation
    adapter = TypeAdapter(tp)
    for tp, ranges in leaves:
        for value in _bad(tp, ranges):
            with pytest.raises(ValidationError) as err:
                adapter.validate_python(_wrap(info.annotation, value))
            text = str(err.value)
            assert "allowed: " in text and any(r.describe() in text for r in ranges), text


# ----------------------------------------------------------------------------- the real circuit


@pytest.fixture
def tree(tmp_path) -> Path:
    shutil.copytree(REPO / "circuits", tmp_path / "circuits")
    return tmp_path / "circuits" / "neurowalknet"


def _replace_first(path: Path, pattern: str, replacement: str) -> int:
    """Replace the first match in ``path``; return its 1-based line."""
    text = path.read_text(encoding="utf-8")
    m = re.search(pattern, text)
    assert m, pattern
    path.write_text(text[:m.start()] + replacement + text[m.end():], encoding="utf-8")
    return text[:m.start()].count("\n") + 1


def test_a_ref_beyond_64_bits_in_the_real_circuit_is_a_located_error(tree):
    line = _replace_first(tree / "height_net.yaml", r"ref: \d+", "ref: 99999999999999999999999")
    err = errors_of(tree / "hexapod.yaml")
    assert_problem(err, r"field 'ref': out of range; allowed: integers in \[0, 2147483647\] "
                        r"\(got 99999999999999999999999\)", "height_net.yaml", line)


@pytest.mark.parametrize("spelling", [".nan", ".NaN", ".inf", "-.inf", ".Inf", "1e999", "1" + "0" * 400])
def test_non_finite_global_params_of_the_real_circuit_are_located(tree, spelling):
    line = _replace_first(tree / "hexapod.yaml", r"(?m)^  R2cm: 1", f"  R2cm: {spelling}")
    err = errors_of(tree / "hexapod.yaml")
    assert_problem(err, r"param 'R2cm': .*(finite|double range)", "hexapod.yaml", line)


# ----------------------------------------------------------------------------- outside the schema


@pytest.mark.parametrize("module, pattern", [
    ("units: [{name: a}, {name: b}]\nsynapses: {a -> b: .inf}\n", r"weight.*not allowed: give a finite"),
    ("units: [{name: a}, {name: b}]\nsynapses: {a -> b: w}\nparams: {w: 1e200 * 1e200}\n",
     r"param \(instance A\) 'w' evaluates to inf; allowed: finite numbers"),
    ("units: [{name: a, cm: c}]\nparams: {c: 1e-320 - 1e-320}\n", r"cm \(instance A\) is 0.0: out of range; "
                                                                         r"allowed: finite numbers > 0"),
    ("units: [{name: a, kind: bandpass, bandpass: {rise: r, fall: 0.1}}]\nparams: {r: 2}\n",
     r"bandpass rise \(instance A\) is 2.0: out of range; allowed: finite numbers in \[0, 1\]"),
    ("units: [{name: a, iapp: big * 10 + a}]\nparams: {big: 1e308}\n",
     r"iapp \(instance A\): a constant part evaluates to inf"),
    ("units: [{for: {i: 0..99999999999999999999}, name: 'u{i}'}]\n", r"'for' range .* out of range; allowed: "
                                                                       r"integers in \[-1000000000, 1000000000\]"),
    ("units: [{for: {i: [0, 2]}, name: 'u{i}', ref: '2147483647 + i'}]\n",
     r"field 'ref': out of range; allowed: integers in \[0, 2147483647\]"),
    ("units: [{name: p, kind: population, size: 10, driver: 1, ref: 2147483640}]\n",
     r"numbers its elements from ref 2147483640 to 2147483649; allowed: integers in \[0, 2147483647\]"),
])
def test_numbers_outside_the_schema_are_checked(tmp_path, module, pattern):
    assert_problem(errors_of(make_circuit(tmp_path, module)), pattern, "m.yaml")


@pytest.mark.parametrize("instance_params, pattern", [
    ("{k: [1, .nan]}", r"field 'params.k.1': not a finite number; allowed: finite numbers"),
    ("{k: 1" + "0" * 400 + "}", r"field 'params.k': beyond the double range"),
    ("{k: '1e999'}", r"the number 1e999 is beyond the double range"),
])
def test_instance_param_columns_are_range_checked(tmp_path, instance_params, pattern):
    path = make_circuit(tmp_path, "params: {k: 0}\nunits: [{name: a, iapp: k}]\n", names=("A", "B"),
                        instance_params=instance_params)
    assert_problem(errors_of(path), pattern, "c.yaml")


@pytest.mark.parametrize("dynamics, pattern", [
    ("{dt: 0}", r"field 'dt': out of range; allowed: finite numbers in \(0, 1\]"),
    ("{dt: .nan}", r"field 'dt': not a finite number"),
    ("{steps_per_tick: 99999999999999999999999}", r"field 'steps_per_tick': out of range; allowed: integers in "
                                                   r"\[1, 100000\]"),
    ("{cm: -.inf}", r"field 'cm': not a finite number; allowed: finite numbers > 0"),
    ("{range: [50, 0]}", r"range \[50, 0\] needs its lower bound below its upper bound"),
    ("{output_range: [0, .inf]}", r"field 'output_range.1': not a finite number"),
    ("{input_cap: 0}", r"field 'input_cap': out of range; allowed: finite numbers > 0"),
])
def test_dynamics_are_range_checked(tmp_path, dynamics, pattern):
    assert_problem(errors_of(make_circuit(tmp_path, "units: [{name: a}]\n", dynamics=dynamics)), pattern, "c.yaml", 3)


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_set_of_a_non_finite_value_is_refused(tree, value):
    with pytest.raises(CircuitError, match=r"--set R2cm=.*: not a finite number") as err:
        load_circuit(tree / "hexapod.yaml", params={"R2cm": value})
    assert err.value.problems[0].location.file == "<command line>"


def test_extreme_finite_set_values_still_validate(tree):
    for value in (1e308, -1e308, 0.0, 5e-324):
        load_circuit(tree / "hexapod.yaml", params={"R2cm": value})
