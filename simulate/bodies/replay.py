"""A body that plays back recorded sensor values, for open-loop checks against recordings.

Feeding the authors' recorded angles tick by tick tests the network without any physics; the
commands the network sends are kept so they can be compared with the recorded ones.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from simulate.bodies.protocol import ClosesOnExit

__all__ = ["ReplayBody"]


class ReplayBody(ClosesOnExit):
    """A body that replays recorded sensor values: ``reset`` returns row 0, the k-th ``step`` row k.

    After the last row the last reading is held. The golden tests feed the authors' recorded
    joint angles through it.

    Parameters
    ----------
    sensor_names : sequence of str
    values : numpy.ndarray, shape (T, n_sensors)
    command_names : sequence of str, optional
    control_dt : float, optional
    observations : dict of str to numpy.ndarray, optional
        Rows returned by ``observe``.

    Attributes
    ----------
    commands : numpy.ndarray, shape (steps, n_commands)
        Every command vector received.

    Raises
    ------
    ValueError
        ``values`` is not ``[T >= 1, len(sensor_names)]``.

    Examples
    --------
    >>> import numpy as np
    >>> body = ReplayBody(["x"], np.array([[1.0], [2.0]]), ["u"])
    >>> body.reset(), body.step(np.array([0.5])), body.step(np.array([0.7]))
    (array([1.]), array([2.]), array([2.]))
    >>> body.commands.ravel()
    array([0.5, 0.7])
    """

    open_loop = True

    def __init__(self, sensor_names: Sequence[str], values: np.ndarray,
                 command_names: Sequence[str] = (), control_dt: float = 0.01,
                 observations: dict[str, np.ndarray] | None = None) -> None:
        values = np.asarray(values, dtype=np.float64)
        if values.ndim != 2 or values.shape[1] != len(sensor_names) or values.shape[0] < 1:
            raise ValueError(f"values must be [T >= 1, {len(sensor_names)}], got {values.shape}")
        self.sensor_names = tuple(sensor_names)
        self.command_names = tuple(command_names)
        self.control_dt = float(control_dt)
        self.physics_dt = None
        self.posture = None
        self.values = values
        self.observations = dict(observations or {})
        self._received: list[np.ndarray] = []
        self._row = 0
        self.time = 0.0

    @property
    def commands(self) -> np.ndarray:
        """Every command vector received so far, ``[steps, n_commands]``."""
        if not self._received:
            return np.zeros((0, len(self.command_names)))
        return np.stack(self._received)

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Rewind to the first row and forget the received commands."""
        self._row = 0
        self._received.clear()
        self.time = 0.0
        return self.values[0].copy()

    def step(self, commands: np.ndarray) -> np.ndarray:
        """Record ``commands`` and return the next row."""
        self._received.append(np.asarray(commands, dtype=np.float64).copy())
        self._row = min(self._row + 1, len(self.values) - 1)
        self.time += self.control_dt
        return self.values[self._row].copy()

    def sensors_block(self, start: int, n: int) -> np.ndarray:
        """Rows ``start .. start + n - 1`` (last row held), for the runner's fast path."""
        rows = np.minimum(np.arange(start, start + n), len(self.values) - 1)
        return self.values[rows]

    def receive_block(self, commands: np.ndarray) -> None:
        """Take the commands of ``len(commands)`` ticks at once (fast path counterpart of ``step``)."""
        self._received.extend(np.asarray(commands, dtype=np.float64))
        self._row = min(self._row + len(commands), len(self.values) - 1)
        self.time += len(commands) * self.control_dt

    def observe(self) -> dict[str, np.ndarray]:
        """The current row of each observation given at construction (``[T, ...]`` arrays)."""
        return {k: v[min(self._row, len(v) - 1)] for k, v in self.observations.items()}

    def observe_block(self, start: int, n: int) -> dict[str, np.ndarray]:
        """Observations after each of the ticks ``start .. start + n - 1`` (rows start+1 ...)."""
        return {k: v[np.minimum(np.arange(start + 1, start + n + 1), len(v) - 1)]
                for k, v in self.observations.items()}
