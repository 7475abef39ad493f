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
    kind: str  # "set" | "iapp" | "scale" | "weight" | "acc"
    target: str  # flat unit name, synapse edge id or output name
    value: ex.Node


@dataclass
class Statement:
    """A resolved, per-instance piece of the step program."""

    phase: str  # one of nwn_dsl.kinds.STATEMENT_PHASES
    group: tuple  # statements of one declaration share a group; the compiler vectorizes over it
    instance: str
    when: ex.Node | None
    actions: list[Action]
    loc: Location
    label: str = ""
    extra: dict = field(default_factory=dict)
    seq: tuple = ()  # (module position, declaration position): the execution order within a phase
