"""What a run is asked to do, and where each of its settings came from.

A run's settings (body, posture, velocity, duration, analysis window) are resolved in one
order of precedence, lowest first:

1. the application's generic defaults (:data:`DEFAULTS`; velocity: the circuit's own initial
   value of its velocity input);
2. the base circuit's ``run:`` block;
3. each overlay's ``run:`` block, in the order the overlays are applied (the experiment first);
4. command-line flags (``--body``, ``--posture``, ``--velocity``, ``--duration``, ``--t-start``).

The manifest records every resolved setting with its source (``default``, ``file:line:col`` or
``command line``), so a run directory says why it ran the way it did.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nwn_dsl.errors import CircuitError, Location

__all__ = ["DEFAULTS", "DEFAULT_CIRCUIT", "ExperimentConfig", "MissingDependency", "NwnWarning", "Setting",
           "VELOCITY_INPUT", "default_circuit", "parse_assignments", "require", "resolve_settings"]

#: The circuit every command uses when none is given, relative to the packaged library.
DEFAULT_CIRCUIT = "neurowalknet/hexapod.yaml"
#: Global input driven by the velocity setting.
VELOCITY_INPUT = "velocity"
#: Generic defaults used when neither the circuit nor the command line says otherwise.
DEFAULTS: dict[str, Any] = {"duration": 30.0, "posture": "default"}
SOURCE_DEFAULT = "default"
SOURCE_COMMAND_LINE = "command line"
_HERE = Location("nwn run")


def default_circuit() -> Path:
    """The packaged neuroWalknet hexapod (``nwn circuits`` lists every packaged circuit)."""
    from nwn_dsl.library import library_path

    return library_path(DEFAULT_CIRCUIT)


class MissingDependency(ImportError):
    """An optional package a command needs is not installed; the message says how to install it."""


def require(module: str, extra: str, what: str):
    """Import ``module`` or raise :class:`MissingDependency` naming the extra that brings it."""
    from importlib import import_module

    try:
        return import_module(module)
    except ImportError:
        raise MissingDependency(f"{what} needs the Python package '{module.split('.')[0]}': "
                                f"pip install 'nwn-toolkit[{extra}]'") from None


class NwnWarning(UserWarning):
    """A setting that runs, but not as written (e.g. a clipped input)."""


@dataclass(frozen=True)
class Setting:
    """One resolved run setting and where it came from."""

    value: Any
    source: str

    def to_json(self) -> dict[str, Any]:
        return {"value": self.value, "source": self.source}


@dataclass
class ExperimentConfig:
    """Everything that determines a run; ``None`` means "as the circuit's run blocks say"."""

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

    def overrides(self) -> dict[str, Any]:
        """The settings given on the command line (or by the caller), by run-block key."""
        given = {"body": self.body, "posture": self.posture, "velocity": self.velocity,
                 "duration": self.duration, "analysis.t_start": self.t_start}
        return {key: value for key, value in given.items() if value is not None}


def parse_assignments(items: list[str], option: str = "--set") -> dict[str, float]:
    """``["a=1", "b=2.5"]`` → ``{"a": 1.0, "b": 2.5}``; CircuitError on bad input."""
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
    """Defaults, then the merged run blocks (``compiled.run_settings``), then ``overrides``."""
    settings = {key: Setting(value, SOURCE_DEFAULT) for key, value in DEFAULTS.items()}
    settings.update({key: Setting(entry["value"], entry["source"]) for key, entry in declared.items()})
    settings.update({key: Setting(value, SOURCE_COMMAND_LINE) for key, value in overrides.items()})
    return settings


def check_velocity(points: list[tuple[float, float]], value_range: tuple[float, float] | None) -> None:
    """Reject non-finite velocities; warn once when a value lies outside the circuit's range."""
    values = [v for _, v in points]
    if not all(math.isfinite(x) for point in points for x in point):
        raise CircuitError(f"--velocity must be finite, got {values}", _HERE)
    if value_range is None:
        return
    low, high = value_range
    outside = [v for v in values if not low <= v <= high]
    if outside:
        warnings.warn(f"velocity {outside[0]:g} mV is outside the circuit's range [{low:g}, {high:g}]: the units "
                      f"that follow it clip it to {min(max(outside[0], low), high):g}", NwnWarning, stacklevel=2)
