"""Strict pydantic models of the items a circuit document declares.

Each model validates one item (a unit, a condition, ...) after includes, templates and
overlays have been resolved. Unknown keys are errors; numbers and expressions are kept
as written (expressions are parsed and checked later, with their location).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, field_validator

Expr = StrictInt | StrictFloat | StrictStr

UNIT_KINDS = ("leaky", "bandpass", "input", "population", "constant")
PHASES = ("pre", "before_clip", "after_clip", "post", "after_injections")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class Bandpass(_Strict):
    rise: Expr
    fall: Expr


class UnitSpec(_Strict):
    name: StrictStr
    kind: Literal["leaky", "bandpass", "input", "population", "constant"] = "leaky"
    sign: Literal["excitatory", "inhibitory"] | None = None
    init: Expr = 0
    cm: Expr | None = None
    max: Expr | None = None
    iapp: Expr | None = None
    clamp: Expr | None = None
    bandpass: Bandpass | None = None
    size: StrictInt | None = Field(default=None, ge=1, le=100_000)
    driver: Expr | None = None
    sensor: StrictStr | None = None
    twin_of: StrictStr | None = None
    ref: StrictInt | None = None
    group: StrictStr | None = None
    label: StrictStr | None = None
    colour: StrictStr | None = None
    doc: StrictStr | None = None

    @field_validator("name")
    @classmethod
    def _plain_name(cls, v: str) -> str:
        return _check_name(v)


class ConditionSpec(_Strict):
    name: StrictStr
    phase: Literal["pre", "before_clip", "after_clip", "post", "after_injections"]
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


class DynamicsSpec(_Strict):
    dt: StrictFloat | StrictInt = Field(default=0.001, gt=0)
    steps_per_tick: StrictInt = Field(default=1, ge=1)
    cm: StrictFloat | StrictInt = Field(default=1.0, gt=0)
    range: tuple[StrictFloat | StrictInt, StrictFloat | StrictInt] | None = None
    output_range: tuple[StrictFloat | StrictInt, StrictFloat | StrictInt] | None = None
    input_cap: StrictFloat | StrictInt | None = Field(default=None, gt=0)


class SynapseSpec(_Strict):
    pre: StrictStr
    post: StrictStr
    sign: Literal["excitatory", "inhibitory"]
    weight: Expr

    @property
    def key(self) -> str:
        return synapse_key(self.pre, self.post, self.sign)


def synapse_key(pre: str, post: str, sign: str) -> str:
    return f"{pre} {'->' if sign == 'excitatory' else '-|'} {post}"


_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.")


def _check_name(v: str) -> str:
    if not v or not set(v) <= _NAME_CHARS or v[0] in "0123456789." or v.endswith(".") or ".." in v:
        raise ValueError(
            f"'{v}' is not a valid name: use letters, digits, '_' and '.', starting with a letter"
        )
    if v in ("and", "or", "not", "step", "t") or v in ("min", "max", "abs", "clip", "sin", "cos", "where", "iapp"):
        raise ValueError(f"'{v}' is a reserved word and cannot name a unit")
    return v
