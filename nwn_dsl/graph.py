"""The flattened circuit graph: one node per unit instance, one edge per synapse or injection.

This is the single description of a circuit that diagrams, analysis and the compiler
read. Node names are instance-qualified (``FL.alpha.pro.mn``; global units keep their bare
name). Every expression stored here is *resolved* for its instance: aliases substituted,
parameters folded, unit names replaced by flat node names.

Graph-level data (``G.graph``):

* ``dynamics`` — the circuit's dynamics settings (a dict);
* ``statements`` — the ordered list of :class:`Statement` (unit currents and clamps,
  conditions, population codes, modulated weights and outputs), per instance;
* ``instances`` — instance name → module; ``params`` — global parameter values;
* ``relations``, ``recordings``, ``files``, ``overlays``, ``name``.
"""

from __future__ import annotations

import math

import networkx as nx

from . import expr as ex
from . import ranges as rg
from .checks import Scope
from .errors import CircuitError, Location
from .kinds import STATEMENT_PHASES
from .model import GLOBAL, Circuit, Expression, Instance, Module, Unit
from .statements import Action, Statement

__all__ = ["build_graph", "flat_name"]


def flat_name(instance: str, unit: str) -> str:
    """The flat name of a unit of an instance (global units keep their own name).

    Parameters
    ----------
    instance : str
        An instance name, or the global scope.
    unit : str

    Returns
    -------
    str

    Examples
    --------
    >>> flat_name("FL", "state.swing")
    'FL.state.swing'
    """
    return unit if instance == GLOBAL else f"{instance}.{unit}"


class _Resolver:
    """Resolves expressions of one module for one instance."""

    def __init__(self, circuit: Circuit, module: Module, instance: Instance | None):
        self.circuit = circuit
        self.module = module
        self.scope = Scope(module, circuit)
        self.instance = instance.name if instance else GLOBAL
        self.params = dict(circuit.params)
        if instance is not None:
            self.params.update(instance.params)

    def resolve(self, e: Expression | ex.Node, what: str = "expression") -> ex.Node:
        node = e.node if isinstance(e, Expression) else e
        loc = e.loc if isinstance(e, Expression) else None
        node = self._expand_aliases(node, [])
        try:
            node = ex.fold(node, self._param_value)
        except ex.ExpressionError as exc:
            if loc is not None and loc.line:
                loc = Location(loc.file, loc.line, loc.column + exc.offset)
            raise CircuitError(f"{what} (instance {self.instance or 'global'}): {exc}", loc) from None
        bad = ex.non_finite(node)
        if bad is not None:
            raise CircuitError(f"{what} (instance {self.instance or 'global'}): a constant part evaluates to "
                               f"{bad.value} with these parameter values; allowed: finite numbers", loc)
        return ex.substitute(node, self._rename)

    def constant(self, e: Expression, what: str, allowed: rg.Range = rg.FINITE) -> float:
        """The folded value of a constant field, inside its allowed range."""
        node = self.resolve(e, what)
        if not isinstance(node, ex.Num):
            raise CircuitError(f"{what} must be a constant (numbers and params), got '{e.text}'", e.loc)
        problem = allowed.problem(node.value)
        if problem is not None:
            raise CircuitError(f"{what} (instance {self.instance or 'global'}) is {node.value!r}: {problem}", e.loc)
        return node.value

    def _param_value(self, name: ex.Name) -> float | None:
        kind = self.scope.kind_of(name.id)
        if kind in ("param", "global_param"):
            return self.params[name.id]
        return None

    def _expand_aliases(self, node: ex.Node, chain: list[str]) -> ex.Node:
        def replace(name: ex.Name, in_iapp: bool) -> ex.Node | None:
            if in_iapp:
                return None
            kind = self.scope.kind_of(name.id)
            if kind == "alias":
                return self._expand_aliases(self.module.aliases[name.id].node, chain + [name.id])
            if kind == "global_alias":
                glob = _Resolver(self.circuit, self.circuit.scope, None)
                return glob._expand_aliases(self.circuit.scope.aliases[name.id].node, chain + [name.id])
            return None

        return ex.substitute(node, replace)

    def _rename(self, name: ex.Name, in_iapp: bool) -> ex.Node | None:
        kind = self.scope.kind_of(name.id)
        if kind == "unit":
            return ex.Name(flat_name(self.instance, name.id), name.pos)
        if kind == "global_unit":
            return ex.Name(name.id, name.pos)
        return None


def _unit_attributes(unit: Unit, r: _Resolver, module: Module, circuit: Circuit) -> dict:
    what = f"unit '{unit.name}'"
    cm = r.constant(unit.cm, f"{what} cm", rg.CM) if unit.cm is not None else float(circuit.dynamics.cm)
    attrs = dict(
        kind=unit.kind,
        module=module.name,
        instance=r.instance,
        local=unit.name,
        init=r.constant(unit.init, f"{what} init"),
        cm=cm,
        max=r.constant(unit.max, f"{what} max") if unit.max is not None else None,
        ref=unit.ref,
        group=unit.group or "",
        label=unit.label or unit.name,
        colour=unit.colour or "",
        doc=unit.doc or "",
        loc=str(unit.loc),
        twin_of=flat_name(r.instance, unit.twin_of) if unit.twin_of else None,
        sensor=(unit.sensor if r.instance == GLOBAL else f"{r.instance}.{unit.sensor}") if unit.sensor else None,
        pop_index=unit.pop_index,
    )
    if unit.kind == "bandpass" and unit.rise is not None:
        attrs["rise"] = r.constant(unit.rise, f"{what} bandpass rise", rg.BANDPASS_RATE)
        attrs["fall"] = r.constant(unit.fall, f"{what} bandpass fall", rg.BANDPASS_RATE)
    return attrs


def _effective_signs(module: Module) -> dict[str, str | None]:
    signs: dict[str, str | None] = {name: u.sign for name, u in module.units.items()}
    for syn in module.synapses:
        if signs.get(syn.pre) is None:
            signs[syn.pre] = syn.sign
    return signs


def build_graph(circuit: Circuit) -> nx.MultiDiGraph:
    """Flatten a validated circuit into a graph: instances expanded, couplings resolved to injections.

    Parameters
    ----------
    circuit : Circuit
        From :func:`nwn_dsl.api.load_circuit`.

    Returns
    -------
    networkx.MultiDiGraph
        Nodes are flat unit names with their attributes (``kind``, ``cm``, ``init``, ``ref``,
        ``group``, ``loc``, ...); edges have ``kind`` ``"synapse"`` (with ``sign``, ``weight``,
        ``modulated``) or ``"injection"``; ``graph.graph`` holds the statements, instances,
        modules, parameters and recordings the compiler needs.

    Raises
    ------
    CircuitError
        Problems that only the expanded circuit shows (every one at once, located).
    """
    g = nx.MultiDiGraph()
    statements: list[Statement] = []
    scopes: list[tuple[Module, Instance | None]] = [(circuit.scope, None)]
    for module in circuit.modules.values():
        scopes += [(module, inst) for inst in circuit.instances_of(module.name)]

    resolvers = {}
    for module, inst in scopes:
        r = _Resolver(circuit, module, inst)
        resolvers[(module.name, r.instance)] = r
        signs = _effective_signs(module)
        for unit in module.units.values():
            attrs = _unit_attributes(unit, r, module, circuit)
            attrs["sign"] = signs.get(unit.name)
            g.add_node(flat_name(r.instance, unit.name), **attrs)

    module_position = {name: i for i, name in enumerate([GLOBAL] + list(circuit.modules))}
    for module, inst in scopes:
        r = resolvers[(module.name, inst.name if inst else GLOBAL)]
        _add_synapses(g, module, r)
        first = len(statements)
        _add_unit_statements(statements, module, r)
        _add_conditions(statements, module, r)
        _add_outputs(statements, module, r)
        for s in statements[first:]:
            s.seq = (module_position[module.name],) + s.seq
    _copy_twin_inputs(g)
    _add_injections(g, circuit, scopes, resolvers)
    order = {phase: i for i, phase in enumerate(STATEMENT_PHASES)}
    statements.sort(key=lambda s: (order[s.phase], s.seq))  # stable: instances stay in order
    g.graph.update(
        name=circuit.name,
        description=circuit.description,
        dynamics=circuit.dynamics.model_dump(),
        params=dict(circuit.params),
        instances={i.name: i.module for i in circuit.instances},
        instance_params={i.name: dict(i.params) for i in circuit.instances},
        relations={n: {"roles": list(r.roles), "pairs": [list(p) for p in r.pairs]}
                   for n, r in circuit.relations.items()},
        recordings=_resolve_recordings(circuit, resolvers),
        run=dict(circuit.run),
        statements=statements,
        files=list(circuit.files),
        overlays=list(circuit.overlays),
        modules={name: m.description for name, m in circuit.modules.items()},
        declared_conditions=len(circuit.scope.conditions) + sum(len(m.conditions) for m in circuit.modules.values()),
    )
    return g


def _add_synapses(g: nx.MultiDiGraph, module: Module, r: _Resolver) -> None:
    for syn in module.synapses:
        pre, post = flat_name(r.instance, syn.pre), flat_name(r.instance, syn.post)
        node = r.resolve(syn.weight, f"synapse '{syn.key}' weight")
        attrs = dict(kind="synapse", sign=syn.sign, module=module.name, synapse=syn.key, loc=str(syn.loc))
        if isinstance(node, ex.Num):
            if node.value < 0:
                raise CircuitError(f"synapse '{syn.key}' (instance {r.instance}): weight {node.value} is negative; "
                                   "weights are ≥ 0 and the arrow gives the sign", syn.loc)
            if not math.isfinite(node.value):
                raise CircuitError(f"synapse '{syn.key}' (instance {r.instance}): weight is {node.value}; "
                                   f"allowed: {rg.NONNEGATIVE.describe()}", syn.loc)
            attrs.update(weight=node.value, modulated=False)
        else:
            attrs.update(weight=None, weight_expr=node, weight_text=syn.weight.text, modulated=True)
        g.add_edge(pre, post, key=f"syn:{syn.key}", **attrs)


def _copy_twin_inputs(g: nx.MultiDiGraph) -> None:
    for name, attrs in list(g.nodes(data=True)):
        original = attrs.get("twin_of")
        if not original:
            continue
        for key in ("kind", "init", "cm", "max", "rise", "fall", "pop_index"):
            if key in g.nodes[original]:
                attrs[key] = g.nodes[original][key]
        for pre, _, key, data in list(g.in_edges(original, keys=True, data=True)):
            if data["kind"] == "synapse":
                g.add_edge(pre, name, key=key, **{**data, "twin_copy": True})


def _add_unit_statements(statements: list[Statement], module: Module, r: _Resolver) -> None:
    population_seq: dict[str, int] = {}
    for position, unit in enumerate(module.units.values()):
        target = flat_name(r.instance, unit.name)
        group = (module.name, "unit", unit.name)
        if unit.iapp is not None:
            statements.append(Statement("pre_units", group + ("iapp",), r.instance, None,
                                        [Action("iapp", target, r.resolve(unit.iapp, f"unit '{unit.name}' iapp"))],
                                        unit.loc, f"{unit.name}.iapp", seq=(position, 0)))
        if unit.clamp is not None:
            statements.append(Statement("pre_units", group + ("clamp",), r.instance, None,
                                        [Action("set", target, r.resolve(unit.clamp, f"unit '{unit.name}' clamp"))],
                                        unit.loc, f"{unit.name}.clamp", seq=(position, 1)))
        if unit.driver is not None:
            driver = r.resolve(unit.driver, f"unit '{unit.name}' driver")
            value = ex.Call("where", (ex.Binary("<", ex.Num(float(unit.pop_index)), driver), ex.Num(1.0), ex.Num(0.0)))
            base = unit.name.rsplit(".", 1)[0]
            seq = population_seq.setdefault(base, position)
            statements.append(Statement("population", (module.name, "population", base), r.instance, None,
                                        [Action("set", target, value)], unit.loc, f"{base} population",
                                        seq=(seq, 0)))


def _add_conditions(statements: list[Statement], module: Module, r: _Resolver) -> None:
    for position, cond in enumerate(module.conditions):
        when = r.resolve(cond.when, f"condition '{cond.name}' when")
        if isinstance(when, ex.Num):
            if when.value == 0.0:
                continue
            when = None
        actions = []
        for action in cond.actions:
            value = r.resolve(action.value, f"condition '{cond.name}' {action.kind}")
            target = action.target if action.kind == "scale" else flat_name(r.instance, action.target)
            if action.kind == "scale":
                target = f"{r.instance}|{action.target}"
            actions.append(Action(action.kind, target, value))
        statements.append(Statement(cond.phase, (module.name, "condition", cond.name), r.instance, when, actions,
                                    cond.loc, cond.name, seq=(position,)))


def _add_outputs(statements: list[Statement], module: Module, r: _Resolver) -> None:
    for position, out in enumerate(module.outputs):
        when = r.resolve(out.when, f"output '{out.name}' when")
        if isinstance(when, ex.Num):
            when = None if when.value != 0.0 else ex.Num(0.0)
        if isinstance(when, ex.Num):
            value = ex.Num(0.0)
            when = None
        else:
            value = r.resolve(out.expr, f"output '{out.name}'")
        command = None
        if out.command:
            command = out.command if r.instance == GLOBAL else f"{r.instance}.{out.command}"
        statements.append(Statement("outputs", (module.name, "output", out.name), r.instance, when,
                                    [Action("acc", flat_name(r.instance, out.name), value)], out.loc, out.name,
                                    extra={"command": command}, seq=(position,)))


def _add_injections(g: nx.MultiDiGraph, circuit: Circuit, scopes, resolvers) -> None:
    order = 0
    for module, inst in scopes:
        r = resolvers[(module.name, inst.name if inst else GLOBAL)]
        for inj in module.injections:
            gain = r.constant(inj.gain, f"injection '{inj.name}' gain")
            g.add_edge(flat_name(r.instance, inj.source), flat_name(r.instance, inj.target),
                       key=f"inj:{inj.name}", kind="injection", gain=gain, reset=inj.reset, rule=inj.name,
                       order=order, loc=str(inj.loc))
            order += 1
    glob = resolvers[(GLOBAL, GLOBAL)]
    for rel in circuit.relations.values():
        for pair in rel.pairs:
            for coupling in circuit.couplings:
                if coupling.relation != rel.name or pair not in coupling.gains:
                    continue
                gain = glob.constant(coupling.gains[pair], f"coupling '{coupling.name}' gain")
                if coupling.both:
                    directions = [(pair[1], pair[0]), (pair[0], pair[1])]
                else:
                    by_role = dict(zip(rel.roles, pair))
                    directions = [(by_role[coupling.from_role], by_role[coupling.to_role])]
                for sender, receiver in directions:
                    g.add_edge(f"{sender}.{coupling.source}", f"{receiver}.{coupling.target}",
                               key=f"inj:{coupling.name}:{sender}>{receiver}", kind="injection", gain=gain,
                               reset=coupling.reset, rule=coupling.name, relation=rel.name, order=order,
                               loc=str(coupling.loc))
                    order += 1


def _resolve_recordings(circuit: Circuit, resolvers) -> dict:
    rec = circuit.recordings
    if rec is None or rec.module is None:
        return {}
    result: dict = {"module": rec.module, "instances": [i.name for i in circuit.instances_of(rec.module)],
                    "signals": {}}
    for key, value in rec.signals.items():
        if isinstance(value, dict):
            result["signals"][key] = {"units": list(value.values()), "channels": list(value)}
        elif isinstance(value, list):
            result["signals"][key] = {"units": list(value)}
        else:
            per_instance = {inst: resolvers[(rec.module, inst)].resolve(value, f"recording '{key}'")
                            for inst in result["instances"]}
            result["signals"][key] = {"expr": per_instance, "text": value.text}
    return result
