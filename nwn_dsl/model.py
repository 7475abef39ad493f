"""The validated circuit model.

:func:`validate` turns a :class:`~nwn_dsl.raw.RawCircuit` into typed, cross-checked
objects: every field has passed its pydantic model, every expression has been parsed,
every name resolves, Dale's law holds, parameters have values for every instance. All
problems found are reported together, each with file, line and column.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError

from . import expr as ex
from .errors import Location, ProblemList, suggest
from .raw import Item, RawCircuit, RawModule, Value
from .schema import (
    ConditionSpec,
    CouplingSpec,
    DynamicsSpec,
    InjectionSpec,
    InstancesSpec,
    OutputSpec,
    RelationSpec,
    UnitSpec,
    _check_name,
)

BUILTINS = ("step", "t")
GLOBAL = ""  # the name of the circuit's own scope


@dataclass
class Expression:
    """A parsed expression with its source text and location."""

    node: ex.Node
    text: str
    loc: Location


@dataclass
class Unit:
    name: str
    kind: str
    sign: str | None
    init: Expression
    loc: Location
    cm: Expression | None = None
    max: Expression | None = None
    iapp: Expression | None = None
    clamp: Expression | None = None
    rise: Expression | None = None
    fall: Expression | None = None
    driver: Expression | None = None
    pop_index: int | None = None
    sensor: str | None = None
    twin_of: str | None = None
    ref: int | None = None
    group: str | None = None
    label: str | None = None
    colour: str | None = None
    doc: str | None = None


@dataclass
class Synapse:
    pre: str
    post: str
    sign: str
    weight: Expression
    loc: Location

    @property
    def key(self) -> str:
        return f"{self.pre} {'->' if self.sign == 'excitatory' else '-|'} {self.post}"


@dataclass
class Action:
    kind: str  # "set" | "iapp" | "scale"
    target: str  # unit name, or synapse key for scale
    value: Expression
    loc: Location


@dataclass
class Condition:
    name: str
    phase: str
    when: Expression
    actions: list[Action]
    loc: Location
    doc: str | None = None


@dataclass
class Injection:
    name: str
    source: str
    target: str
    gain: Expression
    reset: bool
    loc: Location


@dataclass
class Output:
    name: str
    expr: Expression
    when: Expression
    command: str | None
    loc: Location


@dataclass
class Module:
    name: str
    params: dict[str, Expression] = field(default_factory=dict)
    ports: dict[str, Location] = field(default_factory=dict)
    units: dict[str, Unit] = field(default_factory=dict)
    synapses: list[Synapse] = field(default_factory=list)
    aliases: dict[str, Expression] = field(default_factory=dict)
    conditions: list[Condition] = field(default_factory=list)
    injections: list[Injection] = field(default_factory=list)
    outputs: list[Output] = field(default_factory=list)
    description: str = ""


@dataclass
class Instance:
    name: str
    module: str
    params: dict[str, float]
    loc: Location


@dataclass
class Relation:
    name: str
    roles: tuple[str, str]
    pairs: list[tuple[str, str]]
    loc: Location


@dataclass
class Coupling:
    name: str
    relation: str
    from_role: str | None
    to_role: str | None
    both: bool
    source: str
    target: str
    gains: dict[tuple[str, str], Expression]  # per pair (members in relation order)
    reset: bool
    loc: Location


@dataclass
class Recordings:
    module: str | None
    #: per signal: an expression, a list of units, or a mapping channel name -> unit
    signals: dict[str, Expression | list[str] | dict[str, str]]
    loc: Location


@dataclass
class Circuit:
    """A complete, validated circuit."""

    name: str
    description: str
    files: list[str]
    overlays: list[str]
    dynamics: DynamicsSpec
    params: dict[str, float]
    scope: Module
    modules: dict[str, Module]
    instances: list[Instance]
    relations: dict[str, Relation]
    couplings: list[Coupling]
    recordings: Recordings | None
    loc: Location
    #: The merged ``run:`` blocks: ``{key: {"value": v, "source": "file:line:col"}}`` (nwn_dsl.run_block).
    run: dict = field(default_factory=dict)

    def instance(self, name: str) -> Instance:
        for inst in self.instances:
            if inst.name == name:
                return inst
        raise KeyError(name)

    def instances_of(self, module: str) -> list[Instance]:
        return [i for i in self.instances if i.module == module]


# ----------------------------------------------------------------------------- helpers


def _validate_item(model, item: Item, kind: str, problems: ProblemList):
    try:
        return model.model_validate(item.data)
    except ValidationError as err:
        name = item.data.get("name") if isinstance(item.data, dict) else None
        what = f"{kind} '{name}'" if name else kind
        for e in err.errors():
            path = tuple(p for p in e["loc"] if not (isinstance(p, str) and p in ("str", "int", "float", "bool")
                                                     or str(p).startswith(("function-", "literal", "tuple", "list",
                                                                           "dict", "union"))))
            field_name = ".".join(str(p) for p in path)
            if e["type"] == "extra_forbidden":
                allowed = list(model.model_fields) + [f.alias for f in model.model_fields.values() if f.alias]
                loc = item.locate(*path, "<key>") if path else item.locate()
                problems.add(loc, f"{what}: unknown key '{path[-1]}'{suggest(str(path[-1]), allowed)}")
            elif e["type"] == "missing":
                problems.add(item.locate(), f"{what}: missing required field '{field_name}'")
            else:
                msg = e["msg"]
                if msg.startswith("Value error, "):
                    msg = msg[len("Value error, "):]
                got = e.get("input")
                shown = f" (got {got!r})" if not isinstance(got, (dict, list)) and got is not None else ""
                problems.add(item.locate(*path), f"{what}: field '{field_name}': {msg}{shown}")
        return None


def _parse(value: Any, loc: Location, what: str, problems: ProblemList) -> Expression | None:
    try:
        node = ex.parse(value)
    except ex.ExpressionError as exc:
        col = loc.column + exc.offset if isinstance(value, str) and loc.line else loc.column
        problems.add(Location(loc.file, loc.line, col), f"{what}: {exc} in '{value}'")
        return None
    return Expression(node, str(value), loc)


# ----------------------------------------------------------------------------- modules


def _build_module(raw: RawModule, problems: ProblemList) -> Module:
    module = Module(raw.name, description=raw.description)
    for name, val in raw.params.items():
        _check_param_name(name, val, problems)
        e = _parse(val.value, val.locate(), f"param '{name}'", problems)
        if e:
            module.params[name] = e
    for name, val in raw.aliases.items():
        _check_param_name(name, val, problems)
        e = _parse(val.value, val.locate(), f"alias '{name}'", problems)
        if e:
            module.aliases[name] = e
    for name, val in raw.ports.items():
        module.ports[name] = val.locate()
    for item in raw.units.values():
        spec = _validate_item(UnitSpec, item, "unit", problems)
        if spec is not None:
            for unit in _build_units(spec, item, problems):
                if unit.name in module.units:
                    problems.add(unit.loc, f"unit '{unit.name}' is declared twice "
                                           f"(first at {module.units[unit.name].loc})")
                else:
                    module.units[unit.name] = unit
    for syn in raw.synapses.values():
        e = _parse(syn.weight, syn.locate(), f"synapse '{syn.key}' weight", problems)
        if e:
            module.synapses.append(Synapse(syn.pre, syn.post, syn.sign, e, syn.locate()))
    for item in raw.conditions.values():
        spec = _validate_item(ConditionSpec, item, "condition", problems)
        if spec is not None:
            cond = _build_condition(spec, item, problems)
            if cond:
                module.conditions.append(cond)
    for item in raw.injections.values():
        spec = _validate_item(InjectionSpec, item, "injection", problems)
        if spec is not None:
            gain = _parse(spec.gain, item.locate("gain"), f"injection '{spec.name}' gain", problems)
            if gain:
                module.injections.append(Injection(spec.name, spec.source, spec.target, gain, spec.reset,
                                                   item.locate("name")))
    for item in raw.outputs.values():
        spec = _validate_item(OutputSpec, item, "output", problems)
        if spec is not None:
            e = _parse(spec.expr, item.locate("expr"), f"output '{spec.name}'", problems)
            w = _parse(spec.when, item.locate("when"), f"output '{spec.name}' when", problems)
            if e and w:
                module.outputs.append(Output(spec.name, e, w, spec.command, item.locate("name")))
    return module


def _check_param_name(name: Any, val: Value, problems: ProblemList) -> None:
    try:
        _check_name(str(name))
    except ValueError as exc:
        problems.add(val.locate(), str(exc))


def _build_units(spec: UnitSpec, item: Item, problems: ProblemList) -> list[Unit]:
    what = f"unit '{spec.name}'"

    def p(field_name: str, value: Any) -> Expression | None:
        if value is None:
            return None
        return _parse(value, item.locate(field_name), f"{what} {field_name}", problems)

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
    if (spec.kind == "bandpass") != (spec.bandpass is not None) and not (spec.twin_of and spec.bandpass is None):
        problems.add(item.locate("kind"), f"{what}: a bandpass unit declares bandpass: {{rise: ..., fall: ...}}, "
                                          "and only a bandpass unit does")
    if spec.kind in ("input", "constant"):
        for f in ("iapp", "clamp", "cm", "max"):
            if getattr(spec, f) is not None:
                problems.add(item.locate(f), f"{what}: an {spec.kind} unit has no dynamics, so no '{f}'")
    if spec.sensor is not None and spec.kind != "input":
        problems.add(item.locate("sensor"), f"{what}: only input units bind a sensor")
    if spec.kind == "population":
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
    for f in ("size", "driver"):
        if getattr(spec, f) is not None:
            problems.add(item.locate(f), f"{what}: '{f}' belongs to population units")
    return [Unit(name=spec.name, init=init, ref=spec.ref, **base)]


def _build_condition(spec: ConditionSpec, item: Item, problems: ProblemList) -> Condition | None:
    what = f"condition '{spec.name}'"
    when = _parse(spec.when, item.locate("when"), f"{what} when", problems)
    actions: list[Action] = []
    order = [k for k in item.data if k in ("set", "iapp", "scale")]
    if not order:
        problems.add(item.locate("name"), f"{what} has no action: give set, iapp or scale")
    for kind in order:
        for target, value in (getattr(spec, kind) or {}).items():
            loc = item.locate(kind, target)
            e = _parse(value, loc, f"{what} {kind} '{target}'", problems)
            if e:
                actions.append(Action(kind, target, e, loc))
    if spec.scale and spec.phase != "pre":
        problems.add(item.locate("scale"), f"{what}: 'scale' changes this step's weights, so it needs phase: pre")
    if when is None:
        return None
    return Condition(spec.name, spec.phase, when, actions, item.locate("name"), spec.doc)


# ----------------------------------------------------------------------------- parameters


def _evaluate_params(exprs: dict[str, Expression], outer: dict[str, float], what: str,
                     problems: ProblemList) -> dict[str, float]:
    """Fold parameter expressions that may refer to each other and to ``outer``."""
    values: dict[str, float] = {}
    state: dict[str, str] = {}

    def resolve(name: str, chain: list[str]) -> float | None:
        if name in values:
            return values[name]
        if state.get(name) == "visiting":
            problems.add(exprs[name].loc, f"{what} '{name}' depends on itself ({' -> '.join(chain + [name])})")
            return None
        state[name] = "visiting"
        e = exprs[name]

        def lookup(n: ex.Name) -> float | None:
            if n.id in exprs:
                return resolve(n.id, chain + [name])
            return outer.get(n.id)

        try:
            node = ex.fold(e.node, lookup)
        except ex.ExpressionError as exc:
            problems.add(e.loc, f"{what} '{name}': {exc}")
            return None
        state[name] = "done"
        if not isinstance(node, ex.Num):
            bad = [n.id for n in ex.names(node) if n.id not in exprs and n.id not in outer]
            if bad:
                problems.add(e.loc, f"{what} '{name}': unknown name '{bad[0]}'"
                                    f"{suggest(bad[0], list(exprs) + list(outer))} (params may use numbers "
                                    "and other params only)")
            return None
        values[name] = node.value
        return node.value

    for name in exprs:
        resolve(name, [])
    return values


def _instances(raw: RawCircuit, modules: dict[str, Module], global_params: dict[str, float],
               problems: ProblemList) -> list[Instance]:
    result: list[Instance] = []
    seen: dict[str, Location] = {}
    for block in raw.instances:
        spec = _validate_item(InstancesSpec, block, "instances block", problems)
        if spec is None:
            continue
        if spec.module not in modules:
            problems.add(block.locate("module"), f"instances: no module '{spec.module}'{suggest(spec.module, modules)}")
            continue
        module = modules[spec.module]
        n = len(spec.names)
        columns: dict[str, list[Expression]] = {}
        for pname, value in spec.params.items():
            src = block.field_sources.get(f"params.{pname}")
            loc = src.locate() if src else block.locate("params", pname)
            if pname not in module.params:
                problems.add(loc, f"instances: module '{spec.module}' has no param '{pname}'"
                                  f"{suggest(pname, module.params)}")
                continue
            values = value if isinstance(value, list) else [value] * n
            if len(values) != n:
                problems.add(loc, f"instances: param '{pname}' has {len(values)} values for {n} instances "
                                  f"({', '.join(spec.names)})")
                continue
            col = [_parse(v, loc, f"instance param '{pname}'", problems) for v in values]
            if all(col):
                columns[pname] = col  # type: ignore[assignment]
        for i, name in enumerate(spec.names):
            loc = block.locate("names", i)
            try:
                _check_name(name)
            except ValueError as exc:
                problems.add(loc, str(exc))
                continue
            if "." in name:
                problems.add(loc, f"instance name '{name}' cannot contain '.' (it prefixes unit names)")
                continue
            if name in seen:
                problems.add(loc, f"instance '{name}' is declared twice (first at {seen[name]})")
                continue
            seen[name] = loc
            exprs = dict(module.params)
            for pname, col in columns.items():
                exprs[pname] = col[i]
            values = _evaluate_params(exprs, global_params, f"param (instance {name})", problems)
            result.append(Instance(name, spec.module, values, loc))
    return result


# ----------------------------------------------------------------------------- validation


def validate(raw: RawCircuit) -> Circuit:
    """Validate a raw circuit; raise :class:`CircuitError` listing every problem found."""
    problems = ProblemList()
    if raw.dynamics is not None:
        dynamics = _validate_item(DynamicsSpec, raw.dynamics, "dynamics", problems) or DynamicsSpec()
    else:
        dynamics = DynamicsSpec()
    scope = _build_module(raw.scope, problems)
    scope.name = GLOBAL
    modules = {name: _build_module(m, problems) for name, m in raw.modules.items()}
    global_params = _evaluate_params(scope.params, {}, "global param", problems)
    instances = _instances(raw, modules, global_params, problems)
    for name in modules:
        if not any(i.module == name for i in instances):
            loc = raw.modules[name].source.locate() if raw.modules[name].source else raw.source.locate()
            problems.add(loc, f"module '{name}' is never instantiated (add an instances block)")
    relations = _relations(raw, instances, problems)
    couplings = _couplings(raw, relations, modules, instances, scope, global_params, problems)
    recordings = _recordings(raw, modules, problems)
    circuit = Circuit(
        name=raw.name, description=raw.description, files=list(raw.files), overlays=list(raw.overlays),
        dynamics=dynamics, params=global_params, scope=scope, modules=modules, instances=instances,
        relations=relations, couplings=couplings, recordings=recordings, loc=raw.source.locate(),
        run={key: {"value": v.value, "source": str(v.locate())} for key, v in raw.run.items()},
    )
    from .checks import check_circuit

    check_circuit(circuit, problems)
    problems.raise_if_any()
    return circuit


def _relations(raw: RawCircuit, instances: list[Instance], problems: ProblemList) -> dict[str, Relation]:
    names = {i.name for i in instances}
    result: dict[str, Relation] = {}
    for name, item in raw.relations.items():
        spec = _validate_item(RelationSpec, item, f"relation '{name}'", problems)
        if spec is None:
            continue
        if spec.roles[0] == spec.roles[1]:
            problems.add(item.locate("roles"), f"relation '{name}': the two roles need different names")
        for k, pair in enumerate(spec.pairs):
            for j, member in enumerate(pair):
                if member not in names:
                    problems.add(item.locate("pairs", k, j),
                                 f"relation '{name}': no instance '{member}'{suggest(member, names)}")
            if pair[0] == pair[1]:
                problems.add(item.locate("pairs", k), f"relation '{name}': a pair needs two different instances")
        if len(set(spec.pairs)) != len(spec.pairs):
            problems.add(item.locate("pairs"), f"relation '{name}' lists a pair twice")
        result[name] = Relation(name, spec.roles, [tuple(p) for p in spec.pairs], item.locate())
    return result


def _pair_key(pair: tuple[str, str]) -> str:
    return f"{pair[0]}-{pair[1]}"


def _couplings(raw: RawCircuit, relations: dict[str, Relation], modules: dict[str, Module],
               instances: list[Instance], scope: Module, global_params: dict[str, float],
               problems: ProblemList) -> list[Coupling]:
    result: list[Coupling] = []
    for item in raw.couplings.values():
        spec = _validate_item(CouplingSpec, item, "coupling", problems)
        if spec is None:
            continue
        what = f"coupling '{spec.name}'"
        if spec.relation not in relations:
            problems.add(item.locate("relation"), f"{what}: no relation '{spec.relation}'"
                                                  f"{suggest(spec.relation, relations)}")
            continue
        rel = relations[spec.relation]
        if spec.both:
            if spec.from_ is not None or spec.to is not None:
                problems.add(item.locate("both"), f"{what}: give either both: true or from/to roles, not both")
                continue
        else:
            bad = False
            for key, role in (("from", spec.from_), ("to", spec.to)):
                if role is None:
                    problems.add(item.locate("name"), f"{what}: needs '{key}' (a role of relation "
                                                      f"'{rel.name}': {rel.roles[0]} or {rel.roles[1]}), or both: true")
                    bad = True
                elif role not in rel.roles:
                    problems.add(item.locate(key), f"{what}: '{role}' is not a role of relation '{rel.name}'"
                                                   f"{suggest(role, rel.roles)} (roles: {', '.join(rel.roles)})")
                    bad = True
            if not bad and spec.from_ == spec.to:
                problems.add(item.locate("to"), f"{what}: from and to must be different roles")
                bad = True
            if bad:
                continue
        gains: dict[tuple[str, str], Expression] = {}
        pair_names = {_pair_key(p): p for p in rel.pairs}
        if isinstance(spec.gain, dict):
            for key, value in spec.gain.items():
                if key not in pair_names:
                    problems.add(item.locate("gain", key, "<key>"),
                                 f"{what}: '{key}' is not a pair of relation '{rel.name}'"
                                 f"{suggest(key, pair_names)} (pairs: {', '.join(pair_names)})")
                    continue
                e = _parse(value, item.locate("gain", key), f"{what} gain", problems)
                if e:
                    gains[pair_names[key]] = e
        else:
            e = _parse(spec.gain, item.locate("gain"), f"{what} gain", problems)
            if e:
                gains = {p: e for p in rel.pairs}
        result.append(Coupling(spec.name, spec.relation, spec.from_, spec.to, spec.both, spec.source, spec.target,
                               gains, spec.reset, item.locate("name")))
    return result


def _recordings(raw: RawCircuit, modules: dict[str, Module], problems: ProblemList) -> Recordings | None:
    item = raw.recordings
    if item is None:
        return None
    module = item.data.get("module")
    if module is not None and not isinstance(module, str):
        problems.add(item.locate("module"), "recordings: 'module' is a module name")
        module = None
    elif module is not None and module not in modules:
        problems.add(item.locate("module"), f"recordings: no module '{module}'{suggest(str(module), modules)}")
        module = None
    signals: dict[str, Expression | list[str] | dict[str, str]] = {}
    for key, value in item.data.items():
        if key == "module":
            continue
        if isinstance(value, list):
            if not all(isinstance(v, str) for v in value):
                problems.add(item.locate(key), f"recording '{key}': a list of unit names")
                continue
            signals[key] = list(value)
        elif isinstance(value, dict):
            if not all(isinstance(k, str) and isinstance(v, str) for k, v in value.items()) or not value:
                problems.add(item.locate(key), f"recording '{key}': a mapping of channel names to unit names")
                continue
            signals[key] = dict(value)
        else:
            e = _parse(value, item.locate(key), f"recording '{key}'", problems)
            if e:
                signals[key] = e
    return Recordings(module, signals, item.locate())
