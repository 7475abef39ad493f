"""Disturbances of the body as data: a push on the main body and a slip of one foot.

Both are dead unless asked for, like the swing prolongation of the circuit: a run's ``run:``
block (or ``--set push.at=20 ...``) gives their start, duration and size. A push is a force
(N, in the scene's frame) on the main body's centre of mass; a slip sets one foot's friction
coefficient (PyBullet multiplies it with the ground's) for a while, then restores it. Both act
on the physics steps that begin inside ``[at, at + duration)`` (times from the start of the run,
after a random posture's settling).

Example
-------
>>> Push(at=20, duration=0.5, force=(0, 60, 0)).impulse
30.0
>>> Disturbances(push=Push(at=20, duration=0.5, force=(0, 60, 0))).active(20.1, 0.002)
True
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr

from nwn_dsl.ranges import Range

__all__ = ["Disturbances", "Push", "Slip"]

_Number = StrictInt | StrictFloat
_TIME = Annotated[_Number, Range(lo=0, hi=86_400)]
_SPAN = Annotated[_Number, Range(lo=0, hi=86_400, lo_open=True)]
#: A force on the main body (N): a tonne's weight either way.
_FORCE = Annotated[_Number, Range(lo=-1e4, hi=1e4)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Push(_Strict):
    """A force ``force`` (N: x, y, z) on the main body from ``at`` for ``duration`` s.

    Attributes
    ----------
    at, duration : float
        s.
    force : (float, float, float)
        N.
    """

    at: _TIME
    duration: _SPAN
    force: tuple[_FORCE, _FORCE, _FORCE]

    @property
    def impulse(self) -> float:
        """Size of the push (N·s)."""
        return float(math.hypot(*self.force) * self.duration)


class Slip(_Strict):
    """Leg ``leg``'s foot has the friction coefficient ``friction`` from ``at`` for ``duration`` s.

    Attributes
    ----------
    leg : str
    at, duration : float
        s.
    friction : float
    """

    leg: StrictStr = Field(min_length=1, max_length=200)
    at: _TIME
    duration: _SPAN
    friction: Annotated[_Number, Range(lo=0, hi=100)]


class Disturbances(_Strict):
    """The disturbances of one run (``None``: none of that kind).

    Attributes
    ----------
    push : Push or None
    slip : Slip or None
    """

    push: Push | None = None
    slip: Slip | None = None

    def __bool__(self) -> bool:
        return self.push is not None or self.slip is not None

    def active(self, t: float, dt: float) -> bool:
        """Whether any disturbance acts on the physics step that begins at ``t`` (of length ``dt``)."""
        return any(_covers(d, t, dt) for d in (self.push, self.slip) if d is not None)

    def pushing(self, t: float, dt: float) -> bool:
        return self.push is not None and _covers(self.push, t, dt)

    def slipping(self, t: float, dt: float) -> bool:
        return self.slip is not None and _covers(self.slip, t, dt)

    def to_json(self) -> dict:
        return self.model_dump(exclude_none=True)


def _covers(d: Push | Slip, t: float, dt: float) -> bool:
    """``at <= t < at + duration``, with half a step of slack against the clock's round-off."""
    return d.at - dt / 2 <= t < d.at + d.duration - dt / 2
