"""Conditions, injections and outputs: their expressions resolve and their targets exist."""

from __future__ import annotations

from ..errors import ProblemList, suggest
from ..kinds import DYNAMIC_KINDS
from ..model import Action, Module
from .scope import Scope, check_expression

__all__ = ["check_rules"]


def check_rules(module: Module, scope: Scope, problems: ProblemList) -> None:
    """Every condition, injection and output of one module: phases, targets, expressions.

    Parameters
    ----------
    module : Module
        The module (or the global scope) checked.
    scope : Scope
        Name resolution inside the module.
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    keys = {s.key for s in module.synapses}
    for cond in module.conditions:
        what = f"condition '{cond.name}'"
        check_expression(cond.when, scope, f"{what} when", problems)
        for action in cond.actions:
            check_expression(action.value, scope, f"{what} {action.kind} '{action.target}'", problems)
            _check_target(action, what, module, keys, problems)
    for inj in module.injections:
        what = f"injection '{inj.name}'"
        for end in (inj.source, inj.target):
            if end not in module.units:
                problems.add(inj.loc, f"{what}: no unit '{end}'{suggest(end, module.units)}")
        check_expression(inj.gain, scope, f"{what} gain", problems, allow_state=False)
    for out in module.outputs:
        check_expression(out.expr, scope, f"output '{out.name}'", problems)
        check_expression(out.when, scope, f"output '{out.name}' when", problems)


def _check_target(action: Action, what: str, module: Module, keys: set[str], problems: ProblemList) -> None:
    """A scale names a synapse; set and iapp name a unit that is no twin (iapp: one with a membrane)."""
    units = module.units
    target = action.target
    if action.kind == "scale":
        if target not in keys:
            problems.add(action.loc, f"{what}: no synapse '{target}'{suggest(target, keys)}")
    elif target not in units:
        problems.add(action.loc, f"{what}: no unit '{target}'{suggest(target, units)}")
    elif units[target].twin_of:
        problems.add(action.loc, f"{what}: '{target}' is a twin and follows its original; "
                                 f"write to '{units[target].twin_of}'")
    elif action.kind == "iapp" and units[target].kind not in DYNAMIC_KINDS:
        problems.add(action.loc, f"{what}: '{target}' is an {units[target].kind} unit and has no applied current")
