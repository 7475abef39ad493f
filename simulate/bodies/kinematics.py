"""Foot positions in the body frame, recomputed from a run's recorded joint angles.

The trace holds joint angles, not foot points. Fig 6 needs the feet in the body frame, so the
body's own multibody (built from its description, as the simulation built it) is posed at each
recorded sample in a private PyBullet client without dynamics and the tip of each leg's distal
segment is read off. The tip is the end of the distal segment's shapes farthest from its joint.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FootKinematics"]


def _shape_ends(shape) -> list[np.ndarray]:
    """Both ends of a capsule or cylinder (with the caps) or the corners' centre of a box."""
    center = np.asarray(shape.position, dtype=float)
    rot = np.asarray(shape.rotation, dtype=float)
    half = getattr(shape, "length", None)
    if half is None:
        return [center]
    reach = 0.5 * float(half) + (float(shape.radius) if type(shape).__name__ == "Capsule" else 0.0)
    axis = rot @ np.array([0.0, 0.0, 1.0])
    return [center + reach * axis, center - reach * axis]


class FootKinematics:
    """Forward kinematics of a body description: joint angles → foot points in the body frame.

    Uses PyBullet in DIRECT mode on the description's URDF (no simulation).

    Parameters
    ----------
    posture : str
        The posture whose geometry is used.
    description_path : str or pathlib.Path, optional
        Default: Hector.

    Examples
    --------
    >>> import numpy as np
    >>> with FootKinematics("default") as kinematics:
    ...     bases = kinematics.leg_bases()
    ...     feet = kinematics.feet(np.zeros((1, 6, 3)))
    >>> sorted(bases)[:2], feet.shape
    (['FL', 'FR'], (1, 6, 3))
    """

    def __init__(self, posture: str, description_path=None) -> None:
        from simulate.bodies.description import RANDOM_POSTURE, load_body_description
        from simulate.bodies.pybullet_module import pybullet as p
        from simulate.bodies.urdf import build_multibody

        self._p = p
        self.description = load_body_description(description_path)
        if posture == RANDOM_POSTURE and self.description.random_posture is not None:
            # every sample is posed from its recorded angles: the posture the draws are around will do
            posture = self.description.random_posture.around
        self._client = p.connect(p.DIRECT)
        self._body = build_multibody(self.description, posture, self._client)
        self.legs = tuple(self.description.legs)
        self._tips = []
        for leg in self.description.legs.values():
            distal = list(leg.segments.values())[-1]
            ends = [e for shape in distal.shapes for e in _shape_ends(shape)]
            self._tips.append(max(ends, key=lambda e: float(np.linalg.norm(e))))
        main = self.description.main_body
        self._com = np.asarray(main.com, dtype=float)
        #: Length (m) of the main body along its x axis: its longest box.
        self.body_length = max((float(s.size[0]) for s in main.shapes if hasattr(s, "size")), default=float("nan"))

    def close(self) -> None:
        if self._client is not None and self._p.isConnected(self._client):
            self._p.disconnect(self._client)
        self._client = None

    def __enter__(self) -> FootKinematics:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def leg_bases(self) -> dict[str, np.ndarray]:
        """Each leg's first joint anchor (x, y) in the body frame."""
        p, client, body = self._p, self._client, self._body
        base_pos, base_orn = p.getBasePositionAndOrientation(body.body_id, physicsClientId=client)
        out = {}
        for li, leg in enumerate(self.legs):
            index = body.joint_indices[li * len(self.description.legs[leg].joints)]
            state = p.getLinkState(body.body_id, index, computeForwardKinematics=True, physicsClientId=client)
            out[leg] = self._to_body(np.asarray(state[4]), base_pos, base_orn)[:2]
        return out

    def feet(self, joint_pos: np.ndarray) -> np.ndarray:
        """Foot points [T, legs, 3] in the body frame for joint angles [T, legs, joints]."""
        p, client, body = self._p, self._client, self._body
        angles = np.asarray(joint_pos, dtype=float).reshape(joint_pos.shape[0], -1)
        q_all = angles - body.angle_offsets[None, :]
        out = np.zeros((angles.shape[0], len(self.legs), 3))
        base_pos, base_orn = p.getBasePositionAndOrientation(body.body_id, physicsClientId=client)
        for k, q in enumerate(q_all):
            for j, index in enumerate(body.joint_indices):
                p.resetJointState(body.body_id, index, float(q[j]), physicsClientId=client)
            for li, link in enumerate(body.distal_links):
                state = p.getLinkState(body.body_id, link, computeForwardKinematics=True, physicsClientId=client)
                rot = np.asarray(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
                world = np.asarray(state[4]) + rot @ self._tips[li]
                out[k, li] = self._to_body(world, base_pos, base_orn)
        return out

    def _to_body(self, world: np.ndarray, base_pos, base_orn) -> np.ndarray:
        """World point → main-body frame (the base's inertial frame is offset by the COM)."""
        rot = np.asarray(self._p.getMatrixFromQuaternion(base_orn)).reshape(3, 3)
        origin = np.asarray(base_pos) - rot @ self._com
        return rot.T @ (world - origin)
