"""Series-elastic joint drives, vectorised over all joints (no physics engine needed).

Each drive has a motor side and a joint side coupled by a spring. The motor side follows the
commanded velocity exactly; the spring (quadratic, as in the authors' simulator) and a damper
on the velocity error produce the joint torque. Keeping this a plain numpy class lets the
law be tested against hand-computed values and reused by any physics backend.
"""

from __future__ import annotations

import numpy as np

from simulate.bodies.description import Actuator


class SeriesElasticDrives:
    """State and torque law of ``n`` series-elastic drives.

    Per physics step of length ``dt`` with held command ``u``:
    ``motor += u*dt``; ``t = motor - q``; ``torque = k*t*|t| + d*(u - dq)``, clipped at
    ``±max_torque``.
    """

    def __init__(
        self,
        n: int,
        spring_coefficient: float,
        damping: float,
        max_torque: float,
        command_limit: float,
    ) -> None:
        self.n = n
        self.spring_coefficient = float(spring_coefficient)
        self.damping = float(damping)
        self.max_torque = float(max_torque)
        self.command_limit = float(command_limit)
        self.motor = np.zeros(n)
        self.command = np.zeros(n)

    @classmethod
    def from_description(cls, n: int, actuator: Actuator) -> SeriesElasticDrives:
        """Drives with the parameters of a body description."""
        return cls(
            n,
            spring_coefficient=actuator.spring_coefficient,
            damping=actuator.damping,
            max_torque=actuator.max_torque,
            command_limit=actuator.command_limit,
        )

    def reset(self, joint_angles: np.ndarray) -> None:
        """Start with the motor side equal to the joint side (no torsion) and no command."""
        self.motor = np.array(joint_angles, dtype=float).reshape(self.n)
        self.command = np.zeros(self.n)

    def set_command(self, velocities: np.ndarray) -> None:
        """Hold new motor velocity commands (rad/s), clipped to the command range."""
        u = np.asarray(velocities, dtype=float).reshape(self.n)
        self.command = np.clip(u, -self.command_limit, self.command_limit)

    def torque(self, joint_angles: np.ndarray, joint_speeds: np.ndarray, dt: float) -> np.ndarray:
        """Advance the motor side by ``dt`` and return the joint torques for the next step."""
        u = self.command
        self.motor = self.motor + u * dt
        t = self.motor - joint_angles
        tau = self.spring_coefficient * t * np.abs(t) + self.damping * (u - joint_speeds)
        return np.clip(tau, -self.max_torque, self.max_torque)
