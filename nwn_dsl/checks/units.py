"""Units and synapses: synapse ends exist and can receive, unit expressions resolve, twins mirror."""

from __future__ import annotations

from .. import expr as ex
from ..errors import ProblemList, suggest
from ..kinds import DYNAMIC_KINDS
from ..model import Module, Unit
from .dale import inferred_sign, outgoing_by_sign
from .scope import Scope, check_expression

__all__ = ["check_synapses", "check_units"]


def check_synapses(module: Module, scope: Scope, problems: ProblemList) -> None:
    """Both ends exist, the target integrates input and is no twin, the weight resolves and is ≥ 0.

    Parameters
    ----------
    module : Module
        The module (or the global scope) checked.
    scope : Scope
        Name resolution inside the module.
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    units = module.units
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


def check_units(module: Module, scope: Scope, problems: ProblemList) -> None:
    """Constants use numbers and params only; run-time fields resolve; twins mirror an original.

    Parameters
    ----------
    module : Module
        The module (or the global scope) checked.
    scope : Scope
        Name resolution inside the module.
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    outgoing = outgoing_by_sign(module)
    for name, unit in module.units.items():
        what = f"unit '{name}'"
        for field_name in ("cm", "max", "init"):
            check_expression(getattr(unit, field_name), scope, f"{what} {field_name}", problems, allow_state=False)
        if unit.rise is not None:
            check_expression(unit.rise, scope, f"{what} bandpass rise", problems, allow_state=False)
            check_expression(unit.fall, scope, f"{what} bandpass fall", problems, allow_state=False)
        for field_name in ("iapp", "clamp", "driver"):
            check_expression(getattr(unit, field_name), scope, f"{what} {field_name}", problems)
        if unit.twin_of is not None:
            _check_twin(unit, module, inferred_sign(outgoing.get(unit.twin_of)), problems)


def _check_twin(unit: Unit, module: Module, original_outgoing_sign: str | None, problems: ProblemList) -> None:
    what = f"unit '{unit.name}'"
    original = module.units.get(unit.twin_of)
    if original is None:
        problems.add(unit.loc, f"{what}: twin_of '{unit.twin_of}' is not a unit of this module"
                               f"{suggest(unit.twin_of, module.units)}")
    elif original.twin_of is not None:
        problems.add(unit.loc, f"{what}: '{unit.twin_of}' is itself a twin; twin the original")
    elif unit.sign is None or unit.sign == (original.sign or original_outgoing_sign):
        problems.add(unit.loc, f"{what}: a twin declares the sign opposite to its original's")
    elif unit.kind != original.kind:
        problems.add(unit.loc, f"{what}: a twin has the kind of its original ({original.kind})")
    for field_name in ("iapp", "clamp", "cm", "max", "rise", "driver"):
        if getattr(unit, field_name) is not None:
            problems.add(unit.loc, f"{what}: a twin copies '{field_name}' from its original; remove it")
