"""Foot positions from a run's recorded joint angles and body pose, with the manifest's chains.

The body records joint angles and the main body's pose, not its feet. The manifest carries each
leg's chain of revolute joints (``body.kinematics``, written from the body description): anchors,
axes, turning sides and posture angles in the main body's frame, and the foot point. Turning the
foot point about the joints (the distal one first) by the recorded angles' differences from the
posture, then placing the main body by its recorded pose, gives the foot in the world.

Example
-------
>>> import numpy as np
>>> from analysis.manifest import KinematicsRecord
>>> chains = KinematicsRecord.model_validate({"com": [0, 0, 0], "legs": {"L": {"foot": [1.0, 0, 0], "joints": [
...     {"index": 0, "anchor": [0, 0, 0], "axis": [0, 0, 1], "sign": 1.0, "angle": 0.0}]}}})
>>> feet = foot_positions(chains, ["L"], np.array([[[np.pi / 2]]]), np.zeros((1, 3)), np.zeros((1, 3)))
>>> np.round(feet[0, 0], 6).tolist()
[0.0, 1.0, 0.0]
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .manifest import KinematicsRecord

__all__ = ["foot_positions", "rotation_from_rpy"]


def _rotate(points: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues' rotation of ``points`` [T, 3] about the unit ``axis`` by ``angle`` [T] (rad)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    cross = np.cross(k[None, :], points)
    dot = points @ k
    return points * cos + cross * sin + np.outer(dot, k) * (1.0 - cos)


def rotation_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrices [T, 3, 3] of roll, pitch, yaw about the fixed x, y, z axes (PyBullet's Euler).

    Parameters
    ----------
    rpy : numpy.ndarray, shape (T, 3)

    Returns
    -------
    numpy.ndarray, shape (T, 3, 3)
    """
    r, p, y = (np.asarray(rpy, dtype=float)[:, k] for k in range(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    out = np.empty((len(r), 3, 3))
    out[:, 0] = np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], axis=1)
    out[:, 1] = np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], axis=1)
    out[:, 2] = np.stack([-sp, cp * sr, cp * cr], axis=1)
    return out


def foot_positions(chains: KinematicsRecord, legs: Sequence[str], joint_pos: np.ndarray, body_pos: np.ndarray,
                   body_rpy: np.ndarray) -> np.ndarray:
    """World foot positions [T, legs, 3] (m); NaN for a leg without a chain (an amputated foot).

    Parameters
    ----------
    chains:
        The manifest's ``body.kinematics`` (``com`` and per leg ``joints`` and ``foot``).
    legs:
        The trace's legs (axis 1 of ``joint_pos``).
    joint_pos:
        Joint angles [T, legs, joints] (rad, the body's convention).
    body_pos, body_rpy:
        The main body's centre of mass [T, 3] (m) and roll, pitch, yaw [T, 3] (rad).
    """
    joint_pos = np.asarray(joint_pos, dtype=float)
    n = joint_pos.shape[0]
    rotation = rotation_from_rpy(body_rpy)
    origin = np.asarray(body_pos, dtype=float) - rotation @ np.asarray(chains.com, dtype=float)
    out = np.full((n, len(legs), 3), np.nan)
    for li, leg in enumerate(legs):
        chain = chains.legs.get(leg)
        if chain is None:
            continue
        point = np.tile(np.asarray(chain.foot, dtype=float), (n, 1))
        for joint in reversed(chain.joints):
            anchor = np.asarray(joint.anchor, dtype=float)
            turn = joint.sign * (joint_pos[:, li, joint.index] - joint.angle)
            point = anchor + _rotate(point - anchor, joint.axis, turn)
        out[:, li] = origin + np.einsum("tij,tj->ti", rotation, point)
    return out
