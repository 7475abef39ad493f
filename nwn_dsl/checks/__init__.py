"""Cross-checks of a built circuit, one module per concern.

:mod:`~nwn_dsl.checks.scope` resolves names, :mod:`~nwn_dsl.checks.names` keeps one meaning
per name, :mod:`~nwn_dsl.checks.units` checks synapses, units and twins,
:mod:`~nwn_dsl.checks.dale` Dale's law, :mod:`~nwn_dsl.checks.rules` conditions, injections
and outputs, :mod:`~nwn_dsl.checks.links` couplings and recordings.
"""

from __future__ import annotations

from ..errors import ProblemList
from ..model import Circuit, Module
from .dale import check_dale
from .links import check_couplings, check_recordings
from .names import check_names
from .rules import check_rules
from .scope import Scope, check_expression
from .units import check_synapses, check_units

__all__ = ["Scope", "check_circuit", "check_expression", "check_module"]


def check_module(module: Module, circuit: Circuit, problems: ProblemList) -> None:
    """Every check that concerns one module (or the global scope).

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
    check_names(module, circuit, problems)
    check_synapses(module, scope, problems)
    check_units(module, scope, problems)
    check_dale(module, problems)
    check_rules(module, scope, problems)


def check_circuit(circuit: Circuit, problems: ProblemList) -> None:
    """Every check of a circuit: each module, the global scope, couplings and recordings.

    Parameters
    ----------
    circuit : Circuit
        The whole circuit (its relations, modules, global parameters).
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    check_module(circuit.scope, circuit, problems)
    for module in circuit.modules.values():
        check_module(module, circuit, problems)
    check_couplings(circuit, problems)
    check_recordings(circuit, problems)
