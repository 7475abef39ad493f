"""Strict pydantic models of the items a circuit document declares.

Each model validates one item (a unit, a condition, ...) after includes, templates and
overlays have been resolved. Unknown keys are errors; numbers and expressions are kept
as written (expressions are parsed and checked later, with their location). Every number
carries its allowed :class:`~nwn_dsl.ranges.Range` (``tests/test_language_ranges.py`` walks
the fields and fails on a numeric field without one).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, field_validator, model_validator

from . import ranges as rg
from .kinds import CONDITION_PHASES, UNIT_KINDS, ConditionPhase, Sign, UnitKind

__all__ = [
    "CONDITION_PHASES",
    "UNIT_KINDS",
    "Bandpass",
    "BurstsSpec",
    "ConditionSpec",
    "CouplingSpec",
    "DynamicsSpec",
    "InjectionSpec",
    "InstancesSpec",
    "OutputSpec",
    "RelationSpec",
    "UnitSpec",
    "check_name",
]

Number = StrictInt | StrictFloat
#: a number or an expression; a number must be finite
Expr = Annotated[StrictInt | StrictFloat | StrictStr, rg.FINITE]
#: a constant of band-pass dynamics (a number or a parameter expression)
Rate = Annotated[StrictInt | StrictFloat | StrictStr, rg.BANDPASS_RATE]
Positive = Annotated[StrictInt | StrictFloat | StrictStr, rg.CM]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class Bandpass(_Strict):
    rise: Rate
    fall: Rate


class UnitSpec(_Strict):
    name: StrictStr
    kind: UnitKind = "leaky"
    sign: Sign | None = None
    init: Expr = 0
    cm: Positive | None = None
    max: Expr | None = None
    iapp: Expr | None = None
    clamp: Expr | None = None
    bandpass: Bandpass | None = None
    size: Annotated[StrictInt, rg.POPULATION_SIZE] | None = None
    driver: Expr | None = None
    sensor: StrictStr | None = None
    twin_of: StrictStr | None = None
    ref: Annotated[StrictInt, rg.REF] | None = None
    group: StrictStr | None = None
    label: StrictStr | None = None
    colour: StrictStr | None = None
    doc: StrictStr | None = None

    @field_validator("name")
    @classmethod
    def _plain_name(cls, v: str) -> str:
        return check_name(v)

    @model_validator(mode="after")
    def _refs_of_a_population(self) -> UnitSpec:
        if self.ref is not None and self.size is not None and self.ref + self.size - 1 > rg.REF.hi:
            raise ValueError(f"a population of size {self.size} numbers its elements from ref {self.ref} to "
                             f"{self.ref + self.size - 1}; allowed: {rg.REF.describe()}")
        return self


class ConditionSpec(_Strict):
    name: StrictStr
    phase: ConditionPhase
    when: Expr = 1
    set: dict[StrictStr, Expr] | None = None
    iapp: dict[StrictStr, Expr] | None = None
    scale: dict[StrictStr, Expr] | None = None
    doc: StrictStr | None = None


class InjectionSpec(_Strict):
    name: StrictStr
    source: StrictStr
    target: StrictStr
    gain: Expr = 1
    reset: bool = False
    doc: StrictStr | None = None


class CouplingSpec(_Strict):
    name: StrictStr
    relation: StrictStr
    from_: StrictStr | None = Field(default=None, alias="from")
    to: StrictStr | None = None
    both: bool = False
    source: StrictStr
    target: StrictStr
    gain: Expr | dict[StrictStr, Expr] = 1
    reset: bool = False
    doc: StrictStr | None = None


class OutputSpec(_Strict):
    name: StrictStr
    expr: Expr
    when: Expr = 1
    command: StrictStr | None = None
    doc: StrictStr | None = None


class RelationSpec(_Strict):
    roles: tuple[StrictStr, StrictStr]
    pairs: list[tuple[StrictStr, StrictStr]]
    doc: StrictStr | None = None


class InstancesSpec(_Strict):
    module: StrictStr
    names: list[StrictStr]
    params: dict[StrictStr, Expr | list[Expr]] = {}


Bound = Annotated[Number, rg.FINITE]


def _ordered(pair: tuple[float, float] | None, what: str) -> tuple[float, float] | None:
    if pair is not None and not pair[0] < pair[1]:
        raise ValueError(f"{what} [{pair[0]}, {pair[1]}] needs its lower bound below its upper bound")
    return pair


class DynamicsSpec(_Strict):
    dt: Annotated[Number, rg.DT] = 0.001
    steps_per_tick: Annotated[StrictInt, rg.STEPS_PER_TICK] = 1
    cm: Annotated[Number, rg.CM] = 1.0
    range: tuple[Bound, Bound] | None = None
    output_range: tuple[Bound, Bound] | None = None
    input_cap: Annotated[Number, rg.INPUT_CAP] | None = None

    @field_validator("range", "output_range")
    @classmethod
    def _lower_below_upper(cls, v, info):
        return _ordered(v, info.field_name)


_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.")
_RESERVED = ("and", "or", "not", "step", "t", "min", "max", "abs", "clip", "sin", "cos", "where", "iapp")


def check_name(v: str) -> str:
    """Return ``v`` if it is a valid unit, parameter or instance name; else raise ValueError."""
    if not v or not set(v) <= _NAME_CHARS or v[0] in "0123456789." or v.endswith(".") or ".." in v:
        shown = v if len(v) <= 60 else v[:40] + f"... ({len(v)} characters)"
        raise ValueError(
            f"{shown!r} is not a valid name: use letters, digits, '_' and '.', starting with a letter"
        )
    if v in _RESERVED:
        raise ValueError(f"'{v}' is a reserved word and cannot name a unit")
    return v


class BurstsSpec(_Strict):
    """The ``bursts:`` entry of ``recordings``: how the motor-burst analysis reads a channel signal.

    ``signal`` is a recorded mapping of channels; ``phase`` the channel whose burst onsets time a
    leg; ``channels`` the channels with burst statistics; ``ratio`` the (numerator, denominator)
    pair whose duty ratio is reported.
    """

    signal: StrictStr = Field(min_length=1, max_length=200)
    phase: StrictStr = Field(min_length=1, max_length=200)
    channels: list[StrictStr] = Field(default_factory=list, max_length=1000)
    ratio: tuple[StrictStr, StrictStr] | None = None
