"""The ``run:`` block: how a circuit or an experiment overlay asks to be run.

A circuit document and every overlay may carry a ``run:`` block with the settings of a run:
the body, its start posture, the default velocity input and duration, and the analysis window.
The base circuit gives defaults, each overlay overrides the keys it names, in order; the
application (``nwn run``) lets command-line flags override the result and records in the
manifest where every setting came from. These settings do not change the network, so they are
not part of the circuit's content hash.

Example::

    run:
      body: frozen          # a body description name (the application checks it exists)
      posture: default
      velocity: 30          # a value, or steps "T:V,T:V,..."
      duration: 60
      analysis: {t_start: 10}
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, field_validator

from .errors import ProblemList
from .model import _validate_item
from .raw import Item, RawCircuit, Source, Value

__all__ = ["RUN_KEYS", "AnalysisBlock", "RunBlock", "merge_run_block"]

_Number = StrictInt | StrictFloat
#: Longest run a ``run:`` block may ask for (s): a day of simulated walking.
_MAX_DURATION = 86_400.0


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _finite(value: float | None) -> float | None:
    if value is not None and not math.isfinite(value):
        raise ValueError("must be a finite number")
    return value


class AnalysisBlock(_Strict):
    """The analysis window of the run (absolute times in s)."""

    t_start: _Number | None = Field(default=None, ge=0, le=_MAX_DURATION)
    t_end: _Number | None = Field(default=None, gt=0, le=_MAX_DURATION)

    _check = field_validator("t_start", "t_end")(_finite)


class RunBlock(_Strict):
    """One document's ``run:`` block; every key is optional."""

    body: StrictStr | None = Field(default=None, min_length=1, max_length=200)
    posture: StrictStr | None = Field(default=None, min_length=1, max_length=200)
    velocity: _Number | StrictStr | None = None
    duration: _Number | None = Field(default=None, gt=0, le=_MAX_DURATION)
    analysis: AnalysisBlock | None = None

    @field_validator("velocity")
    @classmethod
    def _velocity(cls, value: Any) -> Any:
        if isinstance(value, str):
            if not value.strip() or len(value) > 10_000:
                raise ValueError("a value in mV, or steps 'T:V,T:V,...'")
            return value
        return _finite(value)

    _check = field_validator("duration")(_finite)


#: The keys a ``run:`` block may hold.
RUN_KEYS = tuple(RunBlock.model_fields)


def merge_run_block(circuit: RawCircuit, data: Any, src: Source, problems: ProblemList) -> None:
    """Validate one document's ``run:`` block and let its keys override the ones merged so far."""
    if data is None:
        return
    if not isinstance(data, dict):
        problems.add(src.locate(), "'run' is a mapping of run settings (" + ", ".join(RUN_KEYS) + ")")
        return
    if _validate_item(RunBlock, Item(dict(data), src), "run", problems) is None:
        return
    for key, value in data.items():
        if key == "analysis" and isinstance(value, dict):
            for sub, sub_value in value.items():
                circuit.run[f"analysis.{sub}"] = Value(sub_value, src.child(key, sub))
        else:
            circuit.run[key] = Value(value, src.child(key))

