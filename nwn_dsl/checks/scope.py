"""Name resolution inside one module, and the check that every name of an expression resolves."""

from __future__ import annotations

from .. import expr as ex
from ..errors import Location, ProblemList, suggest
from ..model import BUILTINS, Circuit, Expression, Module

__all__ = ["Scope", "check_expression", "where"]


class Scope:
    """Name resolution for expressions written inside one module (or the global scope).

    Parameters
    ----------
    module : Module
    circuit : Circuit
        For global units and parameters.

    Attributes
    ----------
    is_global : bool
    module : Module
    """

    def __init__(self, module: Module, circuit: Circuit):
        self.module = module
        self.circuit = circuit
        self.is_global = module is circuit.scope

    def kind_of(self, name: str) -> str | None:
        """``unit``, ``alias``, ``param``, their ``global_`` forms, ``builtin``, or ``None``."""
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


def where(scope: Scope) -> str:
    """How messages name a scope.

    Parameters
    ----------
    scope : Scope

    Returns
    -------
    str
        ``"the global scope"`` or ``"module 'leg'"``.
    """
    return "the global scope" if scope.is_global else f"module '{scope.module.name}'"


def check_expression(e: Expression | None, scope: Scope, what: str, problems: ProblemList,
                     allow_state: bool = True) -> None:
    """Every name of an expression resolves; ``iapp()`` names a unit; optionally no state.

    Parameters
    ----------
    e : Expression or None
        None is accepted (nothing to check).
    scope : Scope
        Name resolution inside the module.
    what : str
        For messages.
    allow_state : bool, optional
        False: only constants and parameters (e.g. a membrane constant).
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    if e is None:
        return
    for name, in_iapp in ex.names_in_context(e.node):
        kind = scope.kind_of(name.id)
        loc = _offset(e, name.pos)
        if kind is None:
            problems.add(loc, f"{what}: unknown name '{name.id}'{suggest(name.id, scope.candidates())} "
                              f"in {where(scope)}")
        elif in_iapp and kind not in ("unit", "global_unit"):
            problems.add(loc, f"{what}: iapp() takes a unit, and '{name.id}' is a {kind.replace('global_', '')}")
        elif not allow_state and kind in ("unit", "global_unit", "alias", "global_alias", "builtin"):
            problems.add(loc, f"{what}: '{name.id}' is a {kind.replace('global_', '')}, but only numbers "
                              "and params are allowed here")


def _offset(e: Expression, pos: int) -> Location:
    if e.loc.line and isinstance(e.text, str) and pos:
        return Location(e.loc.file, e.loc.line, e.loc.column + pos)
    return e.loc
