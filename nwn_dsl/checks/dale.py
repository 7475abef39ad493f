"""Dale's law: every unit has one sign, the sign of all its outgoing synapses."""

from __future__ import annotations

from ..errors import ProblemList
from ..model import Module, Synapse

__all__ = ["check_dale", "inferred_sign", "outgoing_by_sign"]


def outgoing_by_sign(module: Module) -> dict[str, dict[str, list[Synapse]]]:
    """Presynaptic unit → sign → its synapses of that sign, in declaration order.

    Parameters
    ----------
    module : Module

    Returns
    -------
    dict of str to dict of str to list of Synapse
    """
    outgoing: dict[str, dict[str, list[Synapse]]] = {}
    for syn in module.synapses:
        outgoing.setdefault(syn.pre, {}).setdefault(syn.sign, []).append(syn)
    return outgoing


def inferred_sign(signs: dict | None) -> str | None:
    """The one sign of a unit's outgoing synapses, or None (none, or both).

    Parameters
    ----------
    signs : dict or None
        Sign → synapses, one entry of :func:`outgoing_by_sign`.

    Returns
    -------
    str or None

    Examples
    --------
    >>> inferred_sign({"excitatory": ["a -> b"]}), inferred_sign({"excitatory": [1], "inhibitory": [2]})
    ('excitatory', None)
    """
    if signs and len(signs) == 1:
        return next(iter(signs))
    return None


def check_dale(module: Module, problems: ProblemList) -> None:
    """No unit both excites and inhibits (Dale's law); a declared sign matches its synapses.

    Parameters
    ----------
    module : Module
        The module (or the global scope) checked.
    problems : ProblemList
        Every problem found is added here, with its location; nothing is raised.
    """
    outgoing = outgoing_by_sign(module)
    for name, unit in module.units.items():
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
