"""Each leg's kinematic chain as plain numbers, for run manifests.

The analysis works from run directories alone, so to place the feet it needs the chain of
revolute joints from the main body to each foot: every joint's anchor and axis in the main
body's frame at the posture the multibody was built in, the sign that says which side of it
turns, its angle in that posture, and the foot point. :func:`analysis.kinematics.foot_positions`
turns the recorded joint angles and body pose into foot positions with these numbers.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .description import BodyDescription
from .posture import joint_chain

__all__ = ["kinematic_chains"]


def kinematic_chains(description: BodyDescription, posture: str,
                     removed: Mapping[str, tuple[str, ...]] | None = None) -> dict[str, Any]:
    """The main body's centre of mass and each leg's joint chain and foot, in the main body's frame.

    Parameters
    ----------
    description:
        The body.
    posture:
        The named posture the multibody is built in (a random posture's ``around``).
    removed:
        Segments an amputation removed, per leg: a leg whose foot segment is gone has no chain.

    Returns
    -------
    dict
        ``{"com": [3], "legs": {leg: {"joints": [{"index", "anchor", "axis", "sign", "angle"}, ...],
        "foot": [3]}}}``; ``index`` is the joint's position within the leg (axis 2 of
        ``joint_pos``), joints are listed from the main body outwards.
    """
    removed = removed or {}
    foot = description.foot_point
    frame = description.main_body.frame
    origin, rotation = np.asarray(frame.position), np.asarray(frame.rotation)

    def local(point) -> list[float]:
        return (rotation.T @ (np.asarray(point, dtype=float) - origin)).tolist()

    legs: dict[str, Any] = {}
    for leg_id, leg in description.legs.items():
        if foot is None or foot.segment in removed.get(leg_id, ()):
            continue
        names = list(leg.joints)
        joints = []
        for name in joint_chain(leg, foot.segment):
            joint = leg.joints[name]
            joints.append({"index": names.index(name), "anchor": local(joint.anchor[posture]),
                           "axis": (rotation.T @ np.asarray(joint.axis[posture], dtype=float)).tolist(),
                           "sign": 1.0 if joint.output == "child" else -1.0, "angle": joint.angle[posture]})
        segment = leg.segments[foot.segment].frame[posture]
        point = np.asarray(segment.position) + np.asarray(segment.rotation) @ np.asarray(foot.point)
        legs[leg_id] = {"joints": joints, "foot": local(point)}
    return {"com": list(map(float, description.main_body.com)), "legs": legs}
