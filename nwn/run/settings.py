"""What a run is asked to do (:class:`RunSpec`), and where each of its settings came from.

A run's settings (body, posture, velocity, duration, analysis window) are resolved in one
order of precedence, lowest first:

1. the application's generic defaults (:data:`DEFAULTS`; velocity: the circuit's own initial
   value of the input its ``run:`` block names as ``velocity_input``);
2. the base circuit's ``run:`` block;
3. each overlay's ``run:`` block, in the order the overlays are applied (the experiment first);
4. the caller: command-line flags (``--body``, ``--posture``, ``--velocity``, ``--duration``,
   ``--t-start``) or the keyword arguments of :func:`nwn.run`.

The manifest records every resolved setting with its source (``default``, ``file:line:col`` or
``command line``), so a run directory says why it ran the way it did.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nwn.errors import NwnWarning, UsageError
from nwn_dsl.errors import CircuitError, Location

__all__ = ["DEFAULTS", "DEFAULT_CIRCUIT", "RunSettings", "RunSpec", "Setting", "check_input_file", "default_circuit",
           "make_spec", "parse_assignments", "resolve_settings"]

#: The circuit every command uses when none is given, relative to the packaged library.
DEFAULT_CIRCUIT = "neurowalknet/hexapod.yaml"
#: Generic defaults used when neither the circuit nor the command line says otherwise.
DEFAULTS: dict[str, Any] = {"duration": 30.0, "posture": "default"}
#: The ``run:`` block key naming the global input that the velocity setting drives.
VELOCITY_INPUT_KEY = "velocity_input"
SOURCE_DEFAULT = "default"
SOURCE_COMMAND_LINE = "command line"
_HERE = Location("nwn run")


def default_circuit() -> Path:
    """The packaged neuroWalknet hexapod (``nwn circuits`` lists every packaged circuit).

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> default_circuit().name
    'hexapod.yaml'
    """
    from nwn_dsl.library import library_path

    return library_path(DEFAULT_CIRCUIT)


@dataclass(frozen=True)
class Setting:
    """One resolved run setting and where it came from.

    Attributes
    ----------
    value : object
    source : str
        ``"default"``, ``"command line"`` or the ``file:line:col`` of the run block.

    Examples
    --------
    >>> Setting(30.0, "command line").to_json()
    {'value': 30.0, 'source': 'command line'}
    """

    value: Any
    source: str

    def to_json(self) -> dict[str, Any]:
        return {"value": self.value, "source": self.source}


@dataclass(frozen=True)
class RunSpec:
    """Everything that determines a run; None means "as the circuit's run blocks say".

    The command line (``nwn run``) and :func:`nwn.run` both build one of these
    (:func:`make_spec`); every setting left None is resolved by the precedence of this module.

    Attributes
    ----------
    circuit : pathlib.Path
    overlays : list of pathlib.Path
        Experiment first, then the user's overlays.
    params : dict of str to float
        ``--set`` values.
    velocity : object
        mV, a step schedule, or None.
    duration : float or None
    seed : int or None
    body, posture : str or None
    physics_dt : float or None
    record : list of str
        Extra units to record.
    experiment : str or None
    gui : bool
    t_start : float or None
        Analysis-window start.
    video : str or None
        An MP4 path to record.
    """

    circuit: Path
    overlays: list[Path] = field(default_factory=list)
    params: dict[str, float] = field(default_factory=dict)
    velocity: Any = None  # a Schedule, a number, or None
    duration: float | None = None
    seed: int | None = 0
    body: str | None = None
    posture: str | None = None
    physics_dt: float | None = None
    record: list[str] = field(default_factory=list)
    experiment: str | None = None
    gui: bool = False
    t_start: float | None = None
    video: str | None = None

    def overrides(self) -> dict[str, Any]:
        """The settings given on the command line (or by the caller), by run-block key."""
        given = {"body": self.body, "posture": self.posture, "velocity": self.velocity,
                 "duration": self.duration, "analysis.t_start": self.t_start}
        return {key: value for key, value in given.items() if value is not None}


def _positive(name: str, value: float | None) -> float | None:
    if value is None:
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise UsageError(f"{name} must be a number, got {value!r}", _HERE) from None
    if not 0 < number < float("inf"):
        raise UsageError(f"{name} must be a positive number of seconds, got {value}", _HERE)
    return number


def _schedule(velocity: Any):
    """A velocity as the caller gave it (a number, ``"T:V,..."`` text, ``[(t, v), ...]`` or a Schedule)."""
    from simulate.runner import Schedule

    if velocity is None or isinstance(velocity, Schedule):
        return velocity
    try:
        return Schedule.from_text(velocity) if isinstance(velocity, str) else Schedule.parse(velocity)
    except CircuitError as exc:  # the schedule's own message names no option
        message = "; ".join(p.message for p in exc.problems)
        raise UsageError(message if message.startswith("--velocity") else f"--velocity {velocity}: {message}",
                         _HERE) from None
    except (TypeError, ValueError) as exc:
        raise UsageError(f"--velocity {velocity}: {exc}", _HERE) from None


def check_input_file(path: Path, what: str) -> None:
    """A clear error unless ``path`` is a regular file nwn may read (a pipe or a device would block).

    Raises
    ------
    CircuitError
        Located at the file: missing, not a regular file, or larger than the input limit.
    """
    from nwn_dsl.inputs import input_file_problem

    problem = input_file_problem(path)
    if problem is not None:
        raise CircuitError(f"file not found ({what} does not exist here)" if problem.missing else str(problem),
                           Location(str(path)))


def make_spec(circuit: str | Path | None = None, *, overlays: Iterable[str | Path] = (), experiment: str | None = None,
              velocity: Any = None, duration: float | None = None, body: str | None = None,
              posture: str | None = None, seed: int | None = None, params: Mapping[str, float] | None = None,
              physics_dt: float | None = None, record: Iterable[str] = (), t_start: float | None = None,
              gui: bool = False, video: str | None = None) -> RunSpec:
    """A checked :class:`RunSpec` from plain values, as :func:`nwn.run` and ``nwn run`` take them.

    Parameters
    ----------
    circuit
        The circuit file (default: the packaged neuroWalknet hexapod).
    overlays
        Overlay files applied after the experiment's, in order.
    experiment
        The name of an experiment of the circuit (``<circuit dir>/experiments/NAME.yaml``).
    velocity
        A value in mV, steps as text (``"0:0,2:30"``) or ``[(t, v), ...]``; None: the run blocks.
    duration, body, posture, t_start
        Run settings; None: as the circuit's and overlays' ``run:`` blocks say.
    seed
        The run's seed (draws ``posture="random"``); None is 0.
    params
        Global parameters to set, ``{"R3i": 0.5}`` (``--set R3i=0.5``).
    physics_dt
        The physics step in s (default: the body description's).
    record
        Flat unit names whose values are recorded as well (``FL.state.swing``).
    gui, video
        Open the PyBullet window; the video file the run renders (recorded in the manifest).

    Returns
    -------
    RunSpec
        With every given value checked; settings left None are resolved by the run blocks.

    Raises
    ------
    UsageError
        A value that cannot be run (a missing file, an unknown experiment, a negative duration).

    Examples
    --------
    >>> spec = make_spec(experiment="backward", duration=5, params={"R3i": 0.5})
    >>> spec.overlays[0].name, spec.duration, spec.params
    ('backward.yaml', 5.0, {'R3i': 0.5})
    >>> make_spec(duration=-1)
    Traceback (most recent call last):
    ...
    nwn.errors.UsageError: nwn run: --duration must be a positive number of seconds, got -1
    """
    from nwn.run.experiments import experiment_path

    path = Path(circuit) if circuit is not None else default_circuit()
    check_input_file(path, "a circuit file")
    files = [experiment_path(path, experiment)] if experiment else []
    files += [Path(o) for o in overlays]
    for overlay in files:
        check_input_file(overlay, "an overlay file")
    given = {}
    for name, value in dict(params or {}).items():
        try:
            given[str(name)] = float(value)
        except (TypeError, ValueError):
            raise UsageError(f"--set {name}: {value!r} is not a number", _HERE) from None
    if t_start is not None and not 0 <= float(t_start) < float("inf"):
        raise UsageError(f"--t-start must be a time >= 0 in s, got {t_start}", _HERE)
    if gui and not os.environ.get("DISPLAY"):
        raise UsageError("--gui needs a display (DISPLAY is not set); without it use --video FILE.mp4", _HERE)
    return RunSpec(circuit=path, overlays=files, params=given, velocity=_schedule(velocity),
                   duration=_positive("--duration", duration), seed=0 if seed is None else int(seed), body=body,
                   posture=posture, physics_dt=_positive("--physics-dt", physics_dt), record=list(record),
                   experiment=experiment, gui=gui, t_start=None if t_start is None else float(t_start), video=video)


def parse_assignments(items: list[str], option: str = "--set") -> dict[str, float]:
    """Parse ``NAME=VALUE`` items into a mapping.

    Parameters
    ----------
    items : list of str
    option : str, optional
        For messages.

    Returns
    -------
    dict of str to float

    Raises
    ------
    CircuitError
        An item without ``=`` or with a value that is not a number.

    Examples
    --------
    >>> parse_assignments(["a=1", "b=2.5"])
    {'a': 1.0, 'b': 2.5}
    """
    result: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise CircuitError(f"{option} expects NAME=VALUE, got '{item}'")
        try:
            result[name.strip()] = float(value)
        except ValueError:
            raise CircuitError(f"{option} {name}: '{value}' is not a number") from None
    return result


def resolve_settings(declared: dict[str, dict[str, Any]], overrides: dict[str, Any]) -> dict[str, Setting]:
    """Run settings by precedence: the defaults, then the merged run blocks, then ``overrides``.

    Parameters
    ----------
    declared : dict of str to dict
        The circuit's merged run blocks (``compiled.run_settings``): key → value and source.
    overrides : dict of str to object
        The settings the caller gave (:meth:`RunSpec.overrides`: only those not None).

    Returns
    -------
    dict of str to Setting

    Examples
    --------
    >>> declared = {"duration": {"value": 60.0, "source": "exp.yaml:3:5"}}
    >>> resolve_settings(declared, {})["duration"], resolve_settings(declared, {"duration": 20.0})["duration"]
    (Setting(value=60.0, source='exp.yaml:3:5'), Setting(value=20.0, source='command line'))
    """
    settings = {key: Setting(value, SOURCE_DEFAULT) for key, value in DEFAULTS.items()}
    settings.update({key: Setting(entry["value"], entry["source"]) for key, entry in declared.items()})
    settings.update({key: Setting(value, SOURCE_COMMAND_LINE) for key, value in overrides.items()})
    return settings


def check_velocity(points: list[tuple[float, float]], value_range: tuple[float, float] | None) -> None:
    """Reject non-finite velocities; warn once when a value lies outside the circuit's range."""
    values = [v for _, v in points]
    if not all(math.isfinite(x) for point in points for x in point):
        raise UsageError(f"--velocity must be finite, got {values}", _HERE)
    if value_range is None:
        return
    low, high = value_range
    outside = [v for v in values if not low <= v <= high]
    if outside:
        warnings.warn(f"velocity {outside[0]:g} mV is outside the circuit's range [{low:g}, {high:g}]: the units "
                      f"that follow it clip it to {min(max(outside[0], low), high):g}", NwnWarning, stacklevel=2)


class RunSettings:
    """The resolved settings of one run, with their sources.

    Parameters
    ----------
    compiled : CompiledCircuit
        Its merged run blocks and its velocity input.
    config : RunSpec

    Attributes
    ----------
    all : dict of str to Setting
        Every setting with its source (written to the manifest).
    velocity_input : str
        The input unit the velocity drives (``run: velocity_input``).
    velocity : Schedule
    body, posture : str
    duration : float
    t_start : float or None

    Raises
    ------
    UsageError
        No body, no velocity input, a velocity input that is not a unit, a velocity outside the
        input's range, or an analysis start outside the run given on the command line.
    """

    def __init__(self, compiled, config: RunSpec) -> None:
        from simulate.runner import Schedule

        self.all: dict[str, Setting] = resolve_settings(compiled.run_settings, config.overrides())
        if "body" not in self.all:
            raise UsageError("no body to run on: the circuit's run: block names none; pass --body", _HERE)
        driven = self.all.get(VELOCITY_INPUT_KEY)
        if driven is None:
            raise UsageError(f"the circuit's run: block names no '{VELOCITY_INPUT_KEY}' (the input that the "
                             "velocity setting drives)", _HERE)
        #: the global input the velocity setting drives
        self.velocity_input: str = str(driven.value)
        if self.velocity_input not in compiled.names:
            raise UsageError(f"{VELOCITY_INPUT_KEY} '{self.velocity_input}' ({driven.source}) is not a unit of "
                             "the circuit", _HERE)
        velocity = self.all.get("velocity")
        if velocity is None:
            self.velocity = Schedule.parse(float(compiled.init[compiled.index(self.velocity_input)]))
            self.all["velocity"] = Setting(self.velocity.to_json(), f"initial value of input '{self.velocity_input}'")
        else:
            value = velocity.value
            self.velocity = Schedule.from_text(value) if isinstance(value, str) else Schedule.parse(value)
            self.all["velocity"] = Setting(self.velocity.to_json(), velocity.source)
        check_velocity(list(self.velocity.points), _value_range(compiled))
        self.body: str = str(self.all["body"].value)
        self.posture: str = str(self.all["posture"].value)
        self.duration: float = float(self.all["duration"].value)
        t_start = self.all.get("analysis.t_start")
        self.t_start: float | None = None if t_start is None else float(t_start.value)
        if self.t_start is not None and not 0 <= self.t_start < self.duration:
            where = f"analysis window start {self.t_start:g} s ({t_start.source}) is outside the run " \
                    f"(0 .. {self.duration:g} s)"
            if t_start.source == SOURCE_COMMAND_LINE:
                raise UsageError(where, _HERE)
            warnings.warn(f"{where}: the run is analysed with the default window", NwnWarning, stacklevel=2)
            self.t_start = None
            self.all["analysis.t_start"] = Setting(None, f"default (the run is shorter than {t_start.source})")

    @property
    def inputs(self) -> dict[str, Any]:
        """The input schedules the runner drives: ``{velocity_input: velocity}``."""
        return {self.velocity_input: self.velocity}

    def to_json(self) -> dict[str, dict[str, Any]]:
        return {key: s.to_json() for key, s in self.all.items()}


def _value_range(compiled) -> tuple[float, float] | None:
    bounds = (compiled.dynamics or {}).get("range")
    return (float(bounds[0]), float(bounds[1])) if bounds else None
