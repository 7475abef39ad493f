"""Names: one meaning per name in a scope, no alias cycles, ports and declarations that exist."""

from __future__ import annotations

from .. import expr as ex
from ..errors import Location, ProblemList, suggest
from ..model import Circuit, Module
from .scope import Scope, check_expression, where

__all__ = ["check_names"]


def check_names(module: Module, circuit: Circuit, problems: ProblemList) -> None:
    """Namespaces, aliases and params of one module, its ports, unique conditions and outputs.

    Parameters
    ----------
    module : Module
        The module (or the global scope) checked.
    circuit : Circuit
        The whole circuit (its relations, modules, global parameters).
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    scope = Scope(module, circuit)
    _check_namespaces(module, scope, problems)
    for name, expr_ in module.aliases.items():
        check_expression(expr_, scope, f"alias '{name}'", problems)
    _check_alias_cycles(module, problems)
    for name, expr_ in module.params.items():
        check_expression(expr_, scope, f"param '{name}'", problems, allow_state=False)
    for port, loc in module.ports.items():
        if port not in module.units:
            problems.add(loc, f"port '{port}': no unit '{port}'{suggest(port, module.units)}")
    _unique([c.name for c in module.conditions], [c.loc for c in module.conditions], "condition", problems)
    _unique([o.name for o in module.outputs], [o.loc for o in module.outputs], "output", problems)


def _check_namespaces(module: Module, scope: Scope, problems: ProblemList) -> None:
    """Names used twice across namespaces are ambiguous in expressions."""
    for name in module.units:
        for other, space in ((module.params, "param"), (module.aliases, "alias")):
            if name in other:
                problems.add(other[name].loc, f"'{name}' is both a unit and a {space} in {where(scope)}")
    if scope.is_global:
        return
    g = scope.circuit.scope
    for space in (module.units, module.params, module.aliases):
        for name in space:
            if name in g.units or name in g.params or name in g.aliases:
                problems.add(space[name].loc, f"'{name}' in module '{module.name}' is also a global name; rename "
                                              "one (expressions could not tell them apart)")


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


def _unique(names: list[str], locs: list[Location], what: str, problems: ProblemList) -> None:
    seen: dict[str, Location] = {}
    for name, loc in zip(names, locs):
        if name in seen:
            problems.add(loc, f"{what} '{name}' is declared twice (first at {seen[name]})")
        seen[name] = loc
