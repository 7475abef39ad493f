"""The small body protocol every simulated or replayed body implements.

A body is what the circuit's input units read from and its outputs drive. Like a
Gymnasium environment it exposes named channels and advances in control ticks;
unlike Gymnasium it knows nothing about rewards. The experiment runner calls
``reset`` once, then for every control tick ``step(commands)``.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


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
