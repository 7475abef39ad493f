"""Cross-checks of a circuit: names, Dale's law, twins, ports, expressions."""

from __future__ import annotations

from . import expr as ex
from .errors import Location, ProblemList, suggest
from .model import BUILTINS, Circuit, Expression, Module

DYNAMIC_KINDS = ("leaky", "bandpass", "population")


class Scope:
    """Name resolution for expressions written inside one module (or the global scope)."""

    def __init__(self, module: Module, circuit: Circuit):
        self.module = module
        self.circuit = circuit
        self.is_global = module is circuit.scope

    def kind_of(self, name: str) -> str | None:
        m, g = self.module, self.circuit.scope
        if name in m.units:
            return "unit"
        if name in m.aliases:
            return "alias"
        if name in m.params:
            return "param"
        if not self.is_global:
            if name in g.units:
                return "global_unit"
            if name in g.aliases:
                return "global_alias"
            if name in self.circuit.params or name in g.params:
                return "global_param"
        if name in BUILTINS:
            return "builtin"
        return None

    def candidates(self) -> list[str]:
        m, g = self.module, self.circuit.scope
        names = list(m.units) + list(m.aliases) + list(m.params) + list(BUILTINS)
        if not self.is_global:
            names += list(g.units) + list(g.aliases) + list(g.params)
        return names

    def unit_kind(self, name: str) -> str | None:
        unit = self.module.units.get(name) or (None if self.is_global else self.circuit.scope.units.get(name))
        return unit.kind if unit else None


def _where(scope: Scope) -> str:
    return "the global scope" if scope.is_global else f"module '{scope.module.name}'"


def check_expression(e: Expression | None, scope: Scope, what: str, problems: ProblemList,
                     allow_state: bool = True) -> None:
    """Every name resolves; ``iapp()`` names a unit; optionally no state at all."""
    if e is None:
        return
    for node in ex.names_in_context(e.node):
        name, in_iapp = node
        kind = scope.kind_of(name.id)
        loc = _offset(e, name.pos)
        if kind is None:
            problems.add(loc, f"{what}: unknown name '{name.id}'{suggest(name.id, scope.candidates())} "
                              f"in {_where(scope)}")
        elif in_iapp and kind not in ("unit", "global_unit"):
            problems.add(loc, f"{what}: iapp() takes a unit, and '{name.id}' is a {kind.replace('global_', '')}")
        elif not allow_state and kind in ("unit", "global_unit", "alias", "global_alias", "builtin"):
            problems.add(loc, f"{what}: '{name.id}' is a {kind.replace('global_', '')}, but only numbers "
                              "and params are allowed here")


def _offset(e: Expression, pos: int) -> Location:
    if e.loc.line and isinstance(e.text, str) and pos:
        return Location(e.loc.file, e.loc.line, e.loc.column + pos)
    return e.loc


def _check_alias_cycles(module: Module, problems: ProblemList) -> None:
    state: dict[str, str] = {}

    def visit(name: str, chain: list[str]) -> None:
        if state.get(name) == "done":
            return
        if state.get(name) == "visiting":
            problems.add(module.aliases[name].loc, f"alias '{name}' refers to itself ({' -> '.join(chain + [name])})")
            return
        state[name] = "visiting"
        for n in ex.names(module.aliases[name].node):
            if n.id in module.aliases:
                visit(n.id, chain + [name])
        state[name] = "done"

    for name in module.aliases:
        visit(name, [])


def _check_module(module: Module, circuit: Circuit, problems: ProblemList) -> None:
    scope = Scope(module, circuit)
    units = module.units
    # Names used twice across namespaces are ambiguous in expressions.
    for name in units:
        for other, space in ((module.params, "param"), (module.aliases, "alias")):
            if name in other:
                problems.add(other[name].loc, f"'{name}' is both a unit and a {space} in {_where(scope)}")
    if not scope.is_global:
        g = circuit.scope
        for space in (units, module.params, module.aliases):
            for name in space:
                if name in g.units or name in g.params or name in g.aliases:
                    loc = space[name].loc
                    problems.add(loc, f"'{name}' in module '{module.name}' is also a global name; rename one "
                                      "(expressions could not tell them apart)")
    for name, expr_ in module.aliases.items():
        check_expression(expr_, scope, f"alias '{name}'", problems)
    _check_alias_cycles(module, problems)
    for name, expr_ in module.params.items():
        check_expression(expr_, scope, f"param '{name}'", problems, allow_state=False)

    outgoing: dict[str, dict[str, list]] = {}
    for syn in module.synapses:
        what = f"synapse '{syn.key}'"
        for end in (syn.pre, syn.post):
            if end not in units:
                problems.add(syn.loc, f"{what}: no unit '{end}'{suggest(end, units)}")
        if syn.post in units and units[syn.post].kind not in DYNAMIC_KINDS:
            problems.add(syn.loc, f"{what}: '{syn.post}' is an {units[syn.post].kind} unit and takes no synapses")
        if syn.post in units and units[syn.post].twin_of:
            problems.add(syn.loc, f"{what}: '{syn.post}' is a twin of '{units[syn.post].twin_of}' and copies its "
                                  "inputs; write the synapse onto the original")
        check_expression(syn.weight, scope, f"{what} weight", problems)
        if isinstance(syn.weight.node, ex.Num) and syn.weight.node.value < 0:
            problems.add(syn.loc, f"{what}: weight {syn.weight.node.value} is negative; weights are ≥ 0 and the "
                                  "sign is the arrow ('->' excites, '-|' inhibits)")
        outgoing.setdefault(syn.pre, {}).setdefault(syn.sign, []).append(syn)

    for name, unit in units.items():
        what = f"unit '{name}'"
        for field_name in ("cm", "max", "init"):
            check_expression(getattr(unit, field_name), scope, f"{what} {field_name}", problems, allow_state=False)
        if unit.rise is not None:
            check_expression(unit.rise, scope, f"{what} bandpass rise", problems, allow_state=False)
            check_expression(unit.fall, scope, f"{what} bandpass fall", problems, allow_state=False)
        for field_name in ("iapp", "clamp", "driver"):
            check_expression(getattr(unit, field_name), scope, f"{what} {field_name}", problems)
        if unit.twin_of is not None:
            original = units.get(unit.twin_of)
            if original is None:
                problems.add(unit.loc, f"{what}: twin_of '{unit.twin_of}' is not a unit of this module"
                                       f"{suggest(unit.twin_of, units)}")
            elif original.twin_of is not None:
                problems.add(unit.loc, f"{what}: '{unit.twin_of}' is itself a twin; twin the original")
            elif unit.sign is None or unit.sign == (original.sign or _inferred_sign(outgoing.get(unit.twin_of))):
                problems.add(unit.loc, f"{what}: a twin declares the sign opposite to its original's")
            elif unit.kind != original.kind:
                problems.add(unit.loc, f"{what}: a twin has the kind of its original ({original.kind})")
            for field_name in ("iapp", "clamp", "cm", "max", "rise", "driver"):
                if getattr(unit, field_name) is not None:
                    problems.add(unit.loc, f"{what}: a twin copies '{field_name}' from its original; remove it")
        signs = outgoing.get(name, {})
        if len(signs) == 2:
            exc, inh = signs["excitatory"][0], signs["inhibitory"][0]
            problems.add(inh.loc, f"Dale's law: unit '{name}' excites ('{exc.key}' at line {exc.loc.line}) and "
                                  f"inhibits ('{inh.key}'); a unit has one sign. Declare a twin "
                                  f"'{{name: {name}.inh, twin_of: {name}, sign: inhibitory}}' and let the "
                                  "inhibitory synapses start from it (twins have identical trajectories)")
        elif len(signs) == 1 and unit.sign is not None:
            (sign, syns), = signs.items()
            if sign != unit.sign:
                problems.add(syns[0].loc, f"Dale's law: unit '{name}' is declared {unit.sign}, but synapse "
                                          f"'{syns[0].key}' is {sign}; use a twin of the other sign")

    for port, loc in module.ports.items():
        if port not in units:
            problems.add(loc, f"port '{port}': no unit '{port}'{suggest(port, units)}")

    for cond in module.conditions:
        what = f"condition '{cond.name}'"
        check_expression(cond.when, scope, f"{what} when", problems)
        keys = {s.key for s in module.synapses}
        for action in cond.actions:
            check_expression(action.value, scope, f"{what} {action.kind} '{action.target}'", problems)
            if action.kind == "scale":
                if action.target not in keys:
                    problems.add(action.loc, f"{what}: no synapse '{action.target}'{suggest(action.target, keys)}")
            elif action.target not in units:
                problems.add(action.loc, f"{what}: no unit '{action.target}'{suggest(action.target, units)}")
            elif units[action.target].twin_of:
                problems.add(action.loc, f"{what}: '{action.target}' is a twin and follows its original; "
                                         f"write to '{units[action.target].twin_of}'")
            elif action.kind == "iapp" and units[action.target].kind not in DYNAMIC_KINDS:
                problems.add(action.loc, f"{what}: '{action.target}' is an {units[action.target].kind} unit "
                                         "and has no applied current")
    for inj in module.injections:
        what = f"injection '{inj.name}'"
        for end in (inj.source, inj.target):
            if end not in units:
                problems.add(inj.loc, f"{what}: no unit '{end}'{suggest(end, units)}")
        check_expression(inj.gain, scope, f"{what} gain", problems, allow_state=False)
    for out in module.outputs:
        check_expression(out.expr, scope, f"output '{out.name}'", problems)
        check_expression(out.when, scope, f"output '{out.name}' when", problems)
    _unique([c.name for c in module.conditions], [c.loc for c in module.conditions], "condition", problems)
    _unique([o.name for o in module.outputs], [o.loc for o in module.outputs], "output", problems)


def _inferred_sign(signs: dict | None) -> str | None:
    if signs and len(signs) == 1:
        return next(iter(signs))
    return None


def _unique(names: list[str], locs: list[Location], what: str, problems: ProblemList) -> None:
    seen: dict[str, Location] = {}
    for name, loc in zip(names, locs):
        if name in seen:
            problems.add(loc, f"{what} '{name}' is declared twice (first at {seen[name]})")
        seen[name] = loc


def check_circuit(circuit: Circuit, problems: ProblemList) -> None:
    _check_module(circuit.scope, circuit, problems)
    for module in circuit.modules.values():
        _check_module(module, circuit, problems)
    by_name = {i.name: i for i in circuit.instances}
    for coupling in circuit.couplings:
        rel = circuit.relations.get(coupling.relation)
        if rel is None:
            continue
        what = f"coupling '{coupling.name}'"
        scope = Scope(circuit.scope, circuit)
        for gain in coupling.gains.values():
            check_expression(gain, scope, f"{what} gain", problems, allow_state=False)
        modules_seen = set()
        for pair in rel.pairs:
            for member in pair:
                if member in by_name:
                    modules_seen.add(by_name[member].module)
        for mod_name in modules_seen:
            module = circuit.modules[mod_name]
            for end, key in ((coupling.source, "source"), (coupling.target, "target")):
                if end not in module.ports:
                    hint = " (add it to the module's ports)" if end in module.units else suggest(end, module.ports)
                    problems.add(coupling.loc, f"{what}: {key} '{end}' is not a port of module '{mod_name}'{hint}")
    if circuit.recordings and circuit.recordings.module:
        module = circuit.modules[circuit.recordings.module]
        scope = Scope(module, circuit)
        for key, value in circuit.recordings.signals.items():
            if isinstance(value, (list, dict)):
                for unit in (value.values() if isinstance(value, dict) else value):
                    if unit not in module.units:
                        problems.add(circuit.recordings.loc, f"recording '{key}': no unit '{unit}' in module "
                                                             f"'{module.name}'{suggest(unit, module.units)}")
            else:
                check_expression(value, scope, f"recording '{key}'", problems)
