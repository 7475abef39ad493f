"""Circuit-level links: coupling gains and ports, and the recorded signals."""

from __future__ import annotations

from ..errors import ProblemList, suggest
from ..model import Circuit
from .scope import Scope, check_expression

__all__ = ["check_couplings", "check_recordings"]


def check_couplings(circuit: Circuit, problems: ProblemList) -> None:
    """Gains are constants; source and target are ports of every module the relation pairs.

    Parameters
    ----------
    circuit : Circuit
        The whole circuit (its relations, modules, global parameters).
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    by_name = {i.name: i for i in circuit.instances}
    scope = Scope(circuit.scope, circuit)
    for coupling in circuit.couplings:
        rel = circuit.relations.get(coupling.relation)
        if rel is None:
            continue
        what = f"coupling '{coupling.name}'"
        for gain in coupling.gains.values():
            check_expression(gain, scope, f"{what} gain", problems, allow_state=False)
        modules_seen = {by_name[member].module for pair in rel.pairs for member in pair if member in by_name}
        for mod_name in sorted(modules_seen):
            module = circuit.modules[mod_name]
            for end, key in ((coupling.source, "source"), (coupling.target, "target")):
                if end not in module.ports:
                    hint = " (add it to the module's ports)" if end in module.units else suggest(end, module.ports)
                    problems.add(coupling.loc, f"{what}: {key} '{end}' is not a port of module '{mod_name}'{hint}")


def check_recordings(circuit: Circuit, problems: ProblemList) -> None:
    """Recorded unit lists name units of the recorded module; recorded expressions resolve.

    Parameters
    ----------
    circuit : Circuit
        The whole circuit (its relations, modules, global parameters).
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    if not (circuit.recordings and circuit.recordings.module):
        return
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
