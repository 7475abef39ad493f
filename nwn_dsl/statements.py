"""The resolved statements of a flattened circuit (what :mod:`nwn_dsl.graph` builds and the compiler reads).

They live apart from the graph builder so that reading a compiled circuit (a cache hit, the
engine, the naive reference) needs neither the pydantic schema nor the validation checks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import expr as ex
from .errors import Location

__all__ = ["Action", "Statement"]


@dataclass
class Action:
    """One action of a statement: set a unit, add an applied current, scale a synapse, ...

    Attributes
    ----------
    kind : str
        ``"set"``, ``"iapp"``, ...
    target : str
        The flat unit (or synapse) name it acts on.
    value : Node
        The expression computed.
    """
    kind: str  # "set" | "iapp" | "scale" | "weight" | "acc"
    target: str  # flat unit name, synapse edge id or output name
    value: ex.Node


@dataclass
class Statement:
    """A resolved, per-instance piece of the step program (a condition, an ``iapp`` expression, an output).

    Attributes
    ----------
    phase : str
        The phase of the step it runs in (``"pre"``, ``"post"``, ...).
    group : tuple
        What it comes from (module, kind, name), shared by its instances.
    instance : str
    when : Node or None
        Its condition; None runs every step.
    actions : list of Action
    loc : Location
        Where it was declared.
    label : str
    extra : dict
    seq : tuple
        Sort key: declaration order within its phase.
    """

    phase: str  # one of nwn_dsl.kinds.STATEMENT_PHASES
    group: tuple  # statements of one declaration share a group; the compiler vectorizes over it
    instance: str
    when: ex.Node | None
    actions: list[Action]
    loc: Location
    label: str = ""
    extra: dict = field(default_factory=dict)
    seq: tuple = ()  # (module position, declaration position): the execution order within a phase
