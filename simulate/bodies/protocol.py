"""The small body protocol every simulated or replayed body implements.

A body is what the circuit's input units read from and its outputs drive. Like a
Gymnasium environment it exposes named channels and advances in control ticks;
unlike Gymnasium it knows nothing about rewards. The experiment runner calls
``reset`` once, then for every control tick ``step(commands)``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from types import TracebackType
from typing import Protocol, Self, runtime_checkable

import numpy as np

__all__ = ["Body", "BodyTimeSplit", "COMMAND_KIND", "ClosesOnExit", "SENSOR_KINDS", "joint_channel_names"]

#: Sensor channels of a jointed body, per joint: motor-side angle, joint-side angle, joint speed.
SENSOR_KINDS = ("motor_angle", "joint_angle", "speed")
#: Command channel per joint: the motor velocity.
COMMAND_KIND = "velocity"


def joint_channel_names(joints: Iterable[tuple[str, str]]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Sensor and command names ``"{leg}.{joint}.{kind}"`` for ``(leg, joint)`` pairs, in order.

    Parameters
    ----------
    joints : iterable of (str, str)

    Returns
    -------
    (tuple of str, tuple of str)
        Sensors (``motor_angle``, ``joint_angle``, ``speed`` per joint) and commands (``velocity``).

    Examples
    --------
    >>> joint_channel_names([("FL", "alpha")])
    (('FL.alpha.motor_angle', 'FL.alpha.joint_angle', 'FL.alpha.speed'), ('FL.alpha.velocity',))
    """
    joints = list(joints)
    sensors = tuple(f"{leg}.{joint}.{kind}" for leg, joint in joints for kind in SENSOR_KINDS)
    commands = tuple(f"{leg}.{joint}.{COMMAND_KIND}" for leg, joint in joints)
    return sensors, commands


@dataclass
class BodyTimeSplit:
    """Wall time (s) a physics body spent in its engine's step, reading sensors and writing commands.

    A body that has one exposes it as ``time_split``; the runner reports it inside the physics
    time, so that a benchmark can say where a tick's time goes.

    Attributes
    ----------
    step, sensors, commands : float
    """

    step: float = 0.0
    sensors: float = 0.0
    commands: float = 0.0


@runtime_checkable
class Body(Protocol):
    """A body: named sensor channels in, named command channels out.

    Attributes
    ----------
    sensor_names:
        Names of the sensor channels, in the order of the arrays returned by
        ``reset`` and ``step`` (for Hector: ``"FL.alpha.motor_angle"``, ...).
    command_names:
        Names of the command channels, in the order ``step`` expects them
        (for Hector: ``"FL.alpha.velocity"``, ...).
    control_dt:
        Length of one control tick in seconds.
    """

    sensor_names: tuple[str, ...]
    command_names: tuple[str, ...]
    control_dt: float

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Put the body in its initial state and return the first sensor reading."""
        ...

    def step(self, commands: np.ndarray) -> np.ndarray:
        """Hold ``commands`` for one control tick, advance, return the new sensor reading."""
        ...

    def observe(self) -> dict[str, np.ndarray]:
        """Extra observations for recording (pose, contacts, ...); may be empty."""
        ...

    def close(self) -> None:
        """Release resources (physics clients, files)."""
        ...


class ClosesOnExit:
    """Mixin: ``with body: ...`` calls ``body.close()`` at the end (the default ``close`` does nothing).

    Examples
    --------
    >>> class Probe(ClosesOnExit):
    ...     def close(self):
    ...         print("closed")
    >>> with Probe():
    ...     pass
    closed
    """

    def close(self) -> None:
        """Release resources; bodies that hold none inherit this."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
