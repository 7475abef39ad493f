"""Building the circuit-level parts: parameter values, instances, relations, couplings, recordings.

Parameters fold to numbers here (globals first, then per instance), so every later stage sees
finite values only: a parameter that evaluates to ``inf`` or ``nan`` is a located problem.
"""

from __future__ import annotations

import math

from . import expr as ex
from .errors import Location, ProblemList, suggest
from .model import Coupling, Expression, Instance, Module, Recordings, Relation
from .raw import RawCircuit
from .schema import CouplingSpec, InstancesSpec, RelationSpec, check_name
from .specs import parse_expression, validate_spec

__all__ = ["build_couplings", "build_instances", "build_recordings", "build_relations", "evaluate_params"]


def evaluate_params(exprs: dict[str, Expression], outer: dict[str, float], what: str,
                     problems: ProblemList) -> dict[str, float]:
    """Fold parameter expressions that may refer to each other and to ``outer``.

    Parameters
    ----------
    exprs : dict of str to Expression
    outer : dict of str to float
        Values they may also read (the global parameters, for a module's).
    what : str
        For messages.
    problems : ProblemList
        Cycles and non-constant expressions are added here.

    Returns
    -------
    dict of str to float
    """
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
        if not math.isfinite(node.value):
            problems.add(e.loc, f"{what} '{name}' evaluates to {node.value}; allowed: finite numbers")
            return None
        values[name] = node.value
        return node.value

    for name in exprs:
        resolve(name, [])
    return values


def build_instances(raw: RawCircuit, modules: dict[str, Module], global_params: dict[str, float],
               problems: ProblemList) -> list[Instance]:
    """The instances of ``raw`` with their folded parameters.

    Parameters
    ----------
    raw : RawCircuit
    modules : dict of str to Module
    global_params : dict of str to float
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.

    Returns
    -------
    list of Instance
    """
    result: list[Instance] = []
    seen: dict[str, Location] = {}
    for block in raw.instances:
        spec = validate_spec(InstancesSpec, block, "instances block", problems)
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
            col = [parse_expression(v, loc, f"instance param '{pname}'", problems) for v in values]
            if all(col):
                columns[pname] = col  # type: ignore[assignment]
        for i, name in enumerate(spec.names):
            loc = block.locate("names", i)
            try:
                check_name(name)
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
            values = evaluate_params(exprs, global_params, f"param (instance {name})", problems)
            result.append(Instance(name, spec.module, values, loc))
    return result


def build_relations(raw: RawCircuit, instances: list[Instance], problems: ProblemList) -> dict[str, Relation]:
    """The relations of ``raw``; their pairs must name instances.

    Parameters
    ----------
    raw : RawCircuit
    instances : list of Instance
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.

    Returns
    -------
    dict of str to Relation
    """
    names = {i.name for i in instances}
    result: dict[str, Relation] = {}
    for name, item in raw.relations.items():
        spec = validate_spec(RelationSpec, item, f"relation '{name}'", problems)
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


def build_couplings(raw: RawCircuit, relations: dict[str, Relation], modules: dict[str, Module],
               instances: list[Instance], scope: Module, global_params: dict[str, float],
               problems: ProblemList) -> list[Coupling]:
    """The couplings of ``raw``, their gains folded per pair.

    Parameters
    ----------
    raw : RawCircuit
    relations : dict of str to Relation
    modules : dict of str to Module
    instances : list of Instance
    scope : Module
        The global scope.
    global_params : dict of str to float
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.

    Returns
    -------
    list of Coupling
    """
    result: list[Coupling] = []
    for item in raw.couplings.values():
        spec = validate_spec(CouplingSpec, item, "coupling", problems)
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
                e = parse_expression(value, item.locate("gain", key), f"{what} gain", problems)
                if e:
                    gains[pair_names[key]] = e
        else:
            e = parse_expression(spec.gain, item.locate("gain"), f"{what} gain", problems)
            if e:
                gains = {p: e for p in rel.pairs}
        result.append(Coupling(spec.name, spec.relation, spec.from_, spec.to, spec.both, spec.source, spec.target,
                               gains, spec.reset, item.locate("name")))
    return result


def build_recordings(raw: RawCircuit, modules: dict[str, Module], problems: ProblemList) -> Recordings | None:
    """The ``recordings:`` block of ``raw``, or None without one.

    Parameters
    ----------
    raw : RawCircuit
    modules : dict of str to Module
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.

    Returns
    -------
    Recordings or None
    """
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
            e = parse_expression(value, item.locate(key), f"recording '{key}'", problems)
            if e:
                signals[key] = e
    return Recordings(module, signals, item.locate())
