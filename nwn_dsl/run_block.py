"""The ``run:`` block: how a circuit or an experiment overlay asks to be run.

A circuit document and every overlay may carry a ``run:`` block with the settings of a run:
the body, its start posture, the default velocity, the input it drives, the duration and the
analysis window.
The base circuit gives defaults, each overlay overrides the keys it names, in order; the
application (``nwn run``) lets command-line flags override the result and records in the
manifest where every setting came from. These settings do not change the network, so they are
not part of the circuit's content hash.

Example::

    run:
      body: frozen          # a body description name (the application checks it exists)
      posture: default
      velocity: 30          # a value, or steps "T:V,T:V,..."
      velocity_input: velocity   # the global input that the velocity setting drives
      duration: 60
      analysis: {t_start: 10}
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, field_validator

from .errors import ProblemList
from .ranges import FINITE, Range
from .raw import Item, RawCircuit, Source, Value
from .specs import validate_spec

__all__ = ["RUN_KEYS", "AnalysisBlock", "RunBlock", "merge_run_block"]

_Number = StrictInt | StrictFloat
#: Longest run a ``run:`` block may ask for (s): a day of simulated walking.
_MAX_DURATION = 86_400.0
#: a time of the run in s, from its start
_TIME = Range(lo=0, hi=_MAX_DURATION)
#: a duration or an end time in s
_SPAN = Range(lo=0, hi=_MAX_DURATION, lo_open=True)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class AnalysisBlock(_Strict):
    """The analysis window of a run: ``run: {analysis: {t_start: S, t_end: S}}``.

    Attributes
    ----------
    t_start, t_end : float, optional
        Absolute times (s); None: the analysis default (skip min(25 %, 10 s); to the end).
    """

    t_start: Annotated[_Number, _TIME] | None = None
    t_end: Annotated[_Number, _SPAN] | None = None


class RunBlock(_Strict):
    """One document's ``run:`` block: how a circuit or an overlay asks to be run. Every key is optional.

    Attributes
    ----------
    body : str, optional
        A body name of the registry (``"hector"``, ``"frozen"``).
    posture : str, optional
        The start posture (``"default"``, ``"start"``, ``"random"``).
    velocity : float or str, optional
        mV, or a step schedule ``"0:0,2:30"``.
    velocity_input : str, optional
        The input unit the velocity setting drives.
    duration : float, optional
        Simulated seconds.
    analysis : AnalysisBlock, optional
    """

    body: StrictStr | None = Field(default=None, min_length=1, max_length=200)
    posture: StrictStr | None = Field(default=None, min_length=1, max_length=200)
    velocity: Annotated[_Number | StrictStr, FINITE] | None = None
    velocity_input: StrictStr | None = Field(default=None, min_length=1, max_length=200)
    duration: Annotated[_Number, _SPAN] | None = None
    analysis: AnalysisBlock | None = None

    @field_validator("velocity")
    @classmethod
    def _velocity(cls, value: Any) -> Any:
        if isinstance(value, str) and (not value.strip() or len(value) > 10_000):
            raise ValueError("a value in mV, or steps 'T:V,T:V,...'")
        return value


#: The keys a ``run:`` block may hold.
RUN_KEYS = tuple(RunBlock.model_fields)


def merge_run_block(circuit: RawCircuit, data: Any, src: Source, problems: ProblemList) -> None:
    """Validate one document's ``run:`` block and let its keys override the ones merged so far.

    Parameters
    ----------
    circuit : RawCircuit
        The circuit being assembled; its run settings are updated, each with its location.
    data : object
        The block as read.
    src : Source
        Where it is (for locations).
    problems : ProblemList
        Bad keys and values are added here, located.
    """
    if data is None:
        return
    if not isinstance(data, dict):
        problems.add(src.locate(), "'run' is a mapping of run settings (" + ", ".join(RUN_KEYS) + ")")
        return
    if validate_spec(RunBlock, Item(dict(data), src), "run", problems) is None:
        return
    for key, value in data.items():
        if key == "analysis" and isinstance(value, dict):
            for sub, sub_value in value.items():
                circuit.run[f"analysis.{sub}"] = Value(sub_value, src.child(key, sub))
        else:
            circuit.run[key] = Value(value, src.child(key))

