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
    """The ``bandpass:`` of a unit: its rise and fall rates (per step, 0 … 1).

    Attributes
    ----------
    rise, fall : float
    """
    rise: Rate
    fall: Rate


class UnitSpec(_Strict):
    """A unit as written in YAML (docs/language.md, "Units"); validated strictly.

    Attributes
    ----------
    name : str
    kind : str
        ``leaky`` (default), ``bandpass``, ``population``, ``input``, ``constant``.
    sign : str, optional
    init, cm, max, iapp, clamp : number or expression, optional
    bandpass : Bandpass, optional
    size : int, optional
        Population size.
    driver : expression, optional
    sensor, twin_of, group, label, colour, doc : str, optional
    ref : int, optional
        Reference number (a population's first).

    Examples
    --------
    >>> UnitSpec(name="a", iapp="10 * drive").kind
    'leaky'
    """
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
    """A condition as written in YAML.

    Attributes
    ----------
    name : str
    phase : str
    when : expression
        Default 1 (always).
    set, iapp, scale : dict of str to expression, optional
    doc : str, optional
    """
    name: StrictStr
    phase: ConditionPhase
    when: Expr = 1
    set: dict[StrictStr, Expr] | None = None
    iapp: dict[StrictStr, Expr] | None = None
    scale: dict[StrictStr, Expr] | None = None
    doc: StrictStr | None = None


class InjectionSpec(_Strict):
    """An injection as written in YAML.

    Attributes
    ----------
    name, source, target : str
    gain : expression
    reset : bool
    doc : str, optional
    """
    name: StrictStr
    source: StrictStr
    target: StrictStr
    gain: Expr = 1
    reset: bool = False
    doc: StrictStr | None = None


class CouplingSpec(_Strict):
    """A coupling as written in YAML.

    Attributes
    ----------
    name, relation : str
    from_, to : str, optional
        The roles (``from`` in YAML).
    both : bool
    source, target : str
    gain : expression or dict of str to expression
        One gain, or per pair.
    reset : bool
    doc : str, optional
    """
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
    """An output as written in YAML.

    Attributes
    ----------
    name : str
    expr, when : expression
    command : str, optional
    doc : str, optional
    """
    name: StrictStr
    expr: Expr
    when: Expr = 1
    command: StrictStr | None = None
    doc: StrictStr | None = None


class RelationSpec(_Strict):
    """A relation as written in YAML.

    Attributes
    ----------
    roles : (str, str)
    pairs : list of (str, str)
    doc : str, optional
    """
    roles: tuple[StrictStr, StrictStr]
    pairs: list[tuple[StrictStr, StrictStr]]
    doc: StrictStr | None = None


class InstancesSpec(_Strict):
    """The ``instances:`` block: one module instantiated under several names.

    Attributes
    ----------
    module : str
    names : list of str
    params : dict of str to expression or list of expression
        One value for all, or one per instance in the order of ``names``.
    """
    module: StrictStr
    names: list[StrictStr]
    params: dict[StrictStr, Expr | list[Expr]] = {}


Bound = Annotated[Number, rg.FINITE]


def _ordered(pair: tuple[float, float] | None, what: str) -> tuple[float, float] | None:
    if pair is not None and not pair[0] < pair[1]:
        raise ValueError(f"{what} [{pair[0]}, {pair[1]}] needs its lower bound below its upper bound")
    return pair


class DynamicsSpec(_Strict):
    """The ``dynamics:`` block (docs/language.md, "Dynamics settings").

    Attributes
    ----------
    dt : float
        The neural step (s).
    steps_per_tick : int
        Neural steps per control tick.
    cm : float
        Default membrane constant.
    range, output_range : (float, float), optional
        Clip range of unit values and of outputs.
    input_cap : float, optional
        Clip of the summed synaptic input of each sign.

    Examples
    --------
    >>> DynamicsSpec(steps_per_tick=10).dt
    0.001
    """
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
    """``v`` if it is a valid unit, parameter or instance name.

    Parameters
    ----------
    v : str

    Returns
    -------
    str
        ``v``.

    Raises
    ------
    ValueError
        Not an identifier (dotted names allowed), or a reserved or built-in name.

    Examples
    --------
    >>> check_name("state.swing")
    'state.swing'
    """
    if not v or not set(v) <= _NAME_CHARS or v[0] in "0123456789." or v.endswith(".") or ".." in v:
        shown = v if len(v) <= 60 else v[:40] + f"... ({len(v)} characters)"
        raise ValueError(
            f"{shown!r} is not a valid name: use letters, digits, '_' and '.', starting with a letter"
        )
    if v in _RESERVED:
        raise ValueError(f"'{v}' is a reserved word and cannot name a unit")
    return v
