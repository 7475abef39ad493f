"""Building the items of one module (or of the global scope) from their raw, located form.

Each item passes its schema record (:mod:`nwn_dsl.schema`), its expressions are parsed,
and the checks that need only the item itself (a band-pass unit declares its constants, an
input unit has no dynamics, ...) run here. Cross-item checks live in :mod:`nwn_dsl.checks`.
"""

from __future__ import annotations

from typing import Any

from .errors import ProblemList
from .kinds import STATELESS_KINDS
from .model import Action, Condition, Expression, Injection, Module, Output, Synapse, Unit
from .raw import Item, RawModule, Value
from .schema import ConditionSpec, InjectionSpec, OutputSpec, UnitSpec, check_name
from .specs import parse_expression, validate_spec

__all__ = ["build_module"]


def build_module(raw: RawModule, problems: ProblemList) -> Module:
    """The :class:`Module` of ``raw``; what cannot be built is left out and reported.

    Parameters
    ----------
    raw : RawModule
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.

    Returns
    -------
    Module
    """
    module = Module(raw.name, description=raw.description)
    module.params = _values(raw.params, "param", problems)
    module.aliases = _values(raw.aliases, "alias", problems)
    module.ports = {name: val.locate() for name, val in raw.ports.items()}
    for item in raw.units.values():
        spec = validate_spec(UnitSpec, item, "unit", problems)
        if spec is None:
            continue
        for unit in _build_units(spec, item, problems):
            if unit.name in module.units:
                problems.add(unit.loc, f"unit '{unit.name}' is declared twice "
                                       f"(first at {module.units[unit.name].loc})")
            else:
                module.units[unit.name] = unit
    for syn in raw.synapses.values():
        e = parse_expression(syn.weight, syn.locate(), f"synapse '{syn.key}' weight", problems)
        if e:
            module.synapses.append(Synapse(syn.pre, syn.post, syn.sign, e, syn.locate()))
    for item in raw.conditions.values():
        spec = validate_spec(ConditionSpec, item, "condition", problems)
        cond = _build_condition(spec, item, problems) if spec is not None else None
        if cond:
            module.conditions.append(cond)
    module.injections = [i for i in (_build_injection(item, problems) for item in raw.injections.values()) if i]
    module.outputs = [o for o in (_build_output(item, problems) for item in raw.outputs.values()) if o]
    return module


def _values(raw: dict[str, Value], kind: str, problems: ProblemList) -> dict[str, Expression]:
    """Parameters or aliases: a valid name and a parsed expression each."""
    result: dict[str, Expression] = {}
    for name, val in raw.items():
        try:
            check_name(str(name))
        except ValueError as exc:
            problems.add(val.locate(), str(exc))
        e = parse_expression(val.value, val.locate(), f"{kind} '{name}'", problems)
        if e:
            result[name] = e
    return result


def _build_injection(item: Item, problems: ProblemList) -> Injection | None:
    spec = validate_spec(InjectionSpec, item, "injection", problems)
    if spec is None:
        return None
    gain = parse_expression(spec.gain, item.locate("gain"), f"injection '{spec.name}' gain", problems)
    if gain is None:
        return None
    return Injection(spec.name, spec.source, spec.target, gain, spec.reset, item.locate("name"))


def _build_output(item: Item, problems: ProblemList) -> Output | None:
    spec = validate_spec(OutputSpec, item, "output", problems)
    if spec is None:
        return None
    e = parse_expression(spec.expr, item.locate("expr"), f"output '{spec.name}'", problems)
    w = parse_expression(spec.when, item.locate("when"), f"output '{spec.name}' when", problems)
    if e is None or w is None:
        return None
    return Output(spec.name, e, w, spec.command, item.locate("name"))


def _check_unit_fields(spec: UnitSpec, item: Item, problems: ProblemList) -> None:
    """The fields a unit of its kind may and must declare."""
    what = f"unit '{spec.name}'"
    if (spec.kind == "bandpass") != (spec.bandpass is not None) and not (spec.twin_of and spec.bandpass is None):
        problems.add(item.locate("kind"), f"{what}: a bandpass unit declares bandpass: {{rise: ..., fall: ...}}, "
                                          "and only a bandpass unit does")
    if spec.kind in STATELESS_KINDS:
        for f in ("iapp", "clamp", "cm", "max"):
            if getattr(spec, f) is not None:
                problems.add(item.locate(f), f"{what}: an {spec.kind} unit has no dynamics, so no '{f}'")
    if spec.sensor is not None and spec.kind != "input":
        problems.add(item.locate("sensor"), f"{what}: only input units bind a sensor")
    if spec.kind != "population":
        for f in ("size", "driver"):
            if getattr(spec, f) is not None:
                problems.add(item.locate(f), f"{what}: '{f}' belongs to population units")


def _build_units(spec: UnitSpec, item: Item, problems: ProblemList) -> list[Unit]:
    """One unit, or the elements ``NAME.0 ... NAME.{size-1}`` of a population."""
    what = f"unit '{spec.name}'"

    def p(field_name: str, value: Any) -> Expression | None:
        if value is None:
            return None
        return parse_expression(value, item.locate(field_name), f"{what} {field_name}", problems)

    base = dict(
        kind=spec.kind, sign=spec.sign, loc=item.locate("name"), cm=p("cm", spec.cm), max=p("max", spec.max),
        iapp=p("iapp", spec.iapp), clamp=p("clamp", spec.clamp), sensor=spec.sensor, twin_of=spec.twin_of,
        group=spec.group, label=spec.label, colour=spec.colour, doc=spec.doc,
    )
    init = p("init", spec.init)
    if init is None:
        return []
    if spec.bandpass is not None:
        base["rise"] = p("bandpass", spec.bandpass.rise)
        base["fall"] = p("bandpass", spec.bandpass.fall)
    _check_unit_fields(spec, item, problems)
    if spec.kind != "population":
        return [Unit(name=spec.name, init=init, ref=spec.ref, **base)]
    if spec.size is None or (spec.driver is None) == (spec.twin_of is None):
        problems.add(item.locate("kind"), f"{what}: a population unit needs 'size' and 'driver' "
                                          "(a twin population: 'size' and 'twin_of', no driver)")
        return []
    driver = p("driver", spec.driver)
    units = []
    for i in range(spec.size):
        element = dict(base)
        if spec.twin_of is not None:
            element["twin_of"] = f"{spec.twin_of}.{i}"
        ref = spec.ref + i if spec.ref is not None else None
        units.append(Unit(name=f"{spec.name}.{i}", init=init, driver=driver, pop_index=i, ref=ref, **element))
    return units


def _build_condition(spec: ConditionSpec, item: Item, problems: ProblemList) -> Condition | None:
    what = f"condition '{spec.name}'"
    when = parse_expression(spec.when, item.locate("when"), f"{what} when", problems)
    actions: list[Action] = []
    order = [k for k in item.data if k in ("set", "iapp", "scale")]
    if not order:
        problems.add(item.locate("name"), f"{what} has no action: give set, iapp or scale")
    for kind in order:
        for target, value in (getattr(spec, kind) or {}).items():
            loc = item.locate(kind, target)
            e = parse_expression(value, loc, f"{what} {kind} '{target}'", problems)
            if e:
                actions.append(Action(kind, target, e, loc))
    if spec.scale and spec.phase != "pre":
        problems.add(item.locate("scale"), f"{what}: 'scale' changes this step's weights, so it needs phase: pre")
    if when is None:
        return None
    return Condition(spec.name, spec.phase, when, actions, item.locate("name"), spec.doc)
