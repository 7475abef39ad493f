"""A body whose joints never move: the setting of the deafferented (pilocarpine) experiments.

The circuit still reads sensors, but they are the posture's joint angles forever, so the
network runs open loop. Because nothing depends on the commands, the runner can step the whole
run in one compiled engine call.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simulate.bodies.description import DEFAULT_PATH, RANDOM_POSTURE, load_body_description
from simulate.bodies.posture import angles_by_leg, base_posture, posture_angles
from simulate.bodies.protocol import SENSOR_KINDS, ClosesOnExit, joint_channel_names

__all__ = ["FrozenBody"]


class FrozenBody(ClosesOnExit):
    """A body whose joints are fixed at a posture of a body description; commands are accepted and ignored.

    The deafferented preparations run on it. Sensors have the names and order of
    :class:`~simulate.bodies.hector.PyBulletHector` (motor and joint angle = posture angle, speed
    0); no physics is simulated and PyBullet is not imported.

    Parameters
    ----------
    description_path : str or pathlib.Path, optional
        Default: Hector.
    posture : str, optional
        A named posture, or ``"random"`` (drawn with ``seed``).
    seed : int, optional

    Examples
    --------
    >>> with FrozenBody(posture="default") as body:
    ...     sensors = body.reset()
    ...     body.sensor_names[:2], sensors.shape, body.control_dt
    (('FL.alpha.motor_angle', 'FL.alpha.joint_angle'), (54,), 0.01)
    """

    open_loop = True

    def __init__(self, description_path: str | Path | None = None, posture: str = "default",
                 seed: int | None = None) -> None:
        self.description = load_body_description(description_path)
        self.description_path = Path(description_path) if description_path is not None else DEFAULT_PATH
        base_posture(self.description, posture)
        self.posture = posture
        self.control_dt = self.description.physics.control_dt
        self.physics_dt = None
        legs = self.description.legs
        self.leg_names = tuple(legs)
        channels = [(name, joint) for name, leg in legs.items() for joint in leg.joints]
        self.sensor_names, self.command_names = joint_channel_names(channels)
        self._hold(seed)
        self.time = 0.0

    def _hold(self, seed: int | None) -> None:
        """Fix the joints at the posture (``random``: the angles drawn from ``seed``)."""
        self.seed = seed
        angles = posture_angles(self.description, self.posture, seed)
        #: The joint angles {leg: {joint: rad}} the body holds.
        self.posture_angles = angles_by_leg(self.description, angles)
        self._angles = angles.reshape(len(self.leg_names), -1)
        per_kind = {"motor_angle": angles, "joint_angle": angles, "speed": np.zeros_like(angles)}
        self._sensors = np.stack([per_kind[kind] for kind in SENSOR_KINDS], axis=1).reshape(-1)

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Back to t = 0; the reading is always the posture (``random``: redrawn from ``seed``)."""
        if self.posture == RANDOM_POSTURE:
            self._hold(seed)
        self.seed = seed
        self.time = 0.0
        return self._sensors.copy()

    def step(self, commands: np.ndarray) -> np.ndarray:
        """Ignore ``commands``; the joints stay where they are."""
        self.time += self.control_dt
        return self._sensors.copy()

    def sensors_block(self, start: int, n: int) -> np.ndarray:
        """The readings of ticks ``start .. start + n - 1`` (all the posture), for the fast path."""
        return np.broadcast_to(self._sensors, (n, len(self._sensors)))

    def receive_block(self, commands: np.ndarray) -> None:
        """Ignore the commands of ``len(commands)`` ticks (fast-path counterpart of ``step``)."""
        self.time += len(commands) * self.control_dt

    def observe_block(self, start: int, n: int) -> dict[str, np.ndarray]:
        """Observations after each of ``n`` ticks: constant, so one observation for all."""
        return self.observe()

    def observe(self) -> dict[str, np.ndarray]:
        """Constant joint and motor angles, no body motion, no ground contact."""
        n = len(self.leg_names)
        return {
            "joint_pos": self._angles.copy(),
            "motor_pos": self._angles.copy(),
            "body_pos": np.zeros(3),
            "body_rpy": np.zeros(3),
            "foot_force": np.zeros(n),
            "contact": np.zeros(n, dtype=bool),
        }
