"""Allowed ranges of every number a circuit document can hold.

Every numeric field of the schema carries a :class:`Range` (``Annotated[int, Range(...)]``),
and the places outside the schema (parameters, synapse weights, template ranges, folded
constants) check against the named ranges below. A number outside its range is a located
validation error that states the range, so that nothing a YAML file can spell (an integer
beyond 64 bits, a float beyond the double range, ``.nan``, ``.inf``) reaches an array.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from pydantic import GetCoreSchemaHandler
from pydantic_core import core_schema

__all__ = [
    "BANDPASS_RATE",
    "CM",
    "DT",
    "FINITE",
    "INPUT_CAP",
    "NONNEGATIVE",
    "POPULATION_SIZE",
    "REF",
    "STEPS_PER_TICK",
    "TEMPLATE_INDEX",
    "Range",
]


def _fmt(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e16 else f"{x:g}"


@dataclass(frozen=True)
class Range:
    """A closed or open interval of finite numbers, optionally of integers only.

    Used as pydantic metadata it validates numbers and lets expressions (strings) through: those
    are checked once they are parsed or folded.

    Attributes
    ----------
    lo, hi : float, optional
        Bounds; None is unbounded (within the finite doubles).
    lo_open, hi_open : bool
        Whether a bound is excluded.
    integer : bool
        Whether only integers are allowed.

    Examples
    --------
    >>> r = Range(0, 1, lo_open=True)
    >>> r.describe(), r.problem(0), r.problem(0.5) is None
    ('finite numbers in (0, 1]', 'out of range; allowed: finite numbers in (0, 1]', True)
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    def describe(self) -> str:
        """The range in words, e.g. ``integers in [0, 2147483647]`` or ``finite numbers > 0``."""
        what = "integers" if self.integer else "finite numbers"
        if self.lo is None and self.hi is None:
            return what
        if self.hi is None:
            return f"{what} {'>' if self.lo_open else '≥'} {_fmt(self.lo)}"
        if self.lo is None:
            return f"{what} {'<' if self.hi_open else '≤'} {_fmt(self.hi)}"
        return (f"{what} in {'(' if self.lo_open else '['}{_fmt(self.lo)}, "
                f"{_fmt(self.hi)}{')' if self.hi_open else ']'}")

    def problem(self, value: Any) -> str | None:
        """Why ``value`` is outside the range, without the value (``None`` when it is inside)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            reason = "expected a number"
        elif self.integer and not isinstance(value, int):
            reason = "not an integer"
        elif isinstance(value, float) and not math.isfinite(value):
            reason = "not a finite number"
        elif isinstance(value, int) and not self.integer and abs(value) > _MAX_FLOAT_INT:
            reason = "beyond the double range"
        elif (self.lo is not None and (value <= self.lo if self.lo_open else value < self.lo)
              or self.hi is not None and (value >= self.hi if self.hi_open else value > self.hi)):
            reason = "out of range"
        else:
            return None
        return f"{reason}; allowed: {self.describe()}"

    def check(self, value: Any) -> Any:
        """Return ``value`` when it is inside, else raise :class:`ValueError` saying the range."""
        message = self.problem(value)
        if message is not None:
            raise ValueError(message)
        return value

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> core_schema.CoreSchema:
        return core_schema.no_info_after_validator_function(self._validate, handler(source))

    def _validate(self, value: Any) -> Any:
        if isinstance(value, str):  # an expression: checked when parsed and folded
            return value
        return self.check(value)


_MAX_FLOAT_INT = int(1.7976931348623157e308)


FINITE = Range()
NONNEGATIVE = Range(lo=0)
#: a unit's reference number (the authors' unit numbering; the compiled array holds -1 for none)
REF = Range(lo=0, hi=2**31 - 1, integer=True)
POPULATION_SIZE = Range(lo=1, hi=100_000, integer=True)
#: the neural time step in seconds
DT = Range(lo=0, hi=1, lo_open=True)
STEPS_PER_TICK = Range(lo=1, hi=100_000, integer=True)
#: membrane constants divide the input: positive
CM = Range(lo=0, lo_open=True)
INPUT_CAP = Range(lo=0, lo_open=True)
#: band-pass leak rates per step: a fraction of the adaptation state
BANDPASS_RATE = Range(lo=0, hi=1)
#: the indices of a 'for' template range
TEMPLATE_INDEX = Range(lo=-(10**9), hi=10**9, integer=True)
