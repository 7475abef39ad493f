"""Build a PyBullet multibody (via a generated URDF) from a body description.

Every part's URDF link frame is the part frame of the description in the chosen posture, so
PyBullet's joint positions are zero in that posture and the authors' joint angle is simply
``posture angle + q``. The joint axis is expressed in the child frame; when the authors'
"output" part is the parent (Hector's gamma joints: output = femur, child = tibia), the axis is
negated so that ``q`` still increases with the authors' angle.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import warnings
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import quoteattr

import numpy as np

from nwn_dsl.cache import cache_dir, enabled
from simulate.bodies.description import (
    MAIN_BODY,
    BodyDescription,
    Box,
    Capsule,
    Cylinder,
    Pose,
)
from simulate.bodies.pybullet_module import pybullet as p

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation

__all__ = [
    "BuiltBody", "build_ground", "build_multibody", "joint_name", "link_name", "urdf_and_orientation", "urdf_string",
]


@dataclass(frozen=True)
class BuiltBody:
    """Handles of a loaded multibody, in channel order (legs, then joints within a leg).

    Attributes
    ----------
    body_id : int
    joint_indices : tuple of int
        PyBullet joint indices.
    joint_names : tuple of str
    angle_offsets : numpy.ndarray
        Posture angle of every joint (URDF zero = the posture).
    distal_links : tuple of int
        Each leg's last link (its foot segment).
    """

    body_id: int
    joint_indices: tuple[int, ...]
    joint_names: tuple[str, ...]
    angle_offsets: np.ndarray
    distal_links: tuple[int, ...]


def link_name(leg_id: str, part: str) -> str:
    """URDF link name of a leg segment (the main body keeps its own name).

    Parameters
    ----------
    leg_id, part : str

    Returns
    -------
    str

    Examples
    --------
    >>> link_name("FL", "coxa")
    'FL_coxa'
    """
    return MAIN_BODY if part == MAIN_BODY else f"{leg_id}_{part}"


def joint_name(leg_id: str, joint: str) -> str:
    """URDF joint name of a leg joint.

    Parameters
    ----------
    leg_id, joint : str

    Returns
    -------
    str

    Examples
    --------
    >>> joint_name("FL", "alpha")
    'FL_alpha'
    """
    return f"{leg_id}_{joint}"


def _rotation(matrix) -> Rotation:
    """Rotation from a rounded 3x3 matrix (scipy projects it onto the nearest rotation)."""
    from scipy.spatial.transform import Rotation  # 0.25 s to import: only when a URDF is generated

    return Rotation.from_matrix(np.asarray(matrix, dtype=float))


def _fmt(values) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)


def _origin(xyz, rotation: Rotation) -> str:
    with warnings.catch_warnings():
        # At pitch ±90° scipy picks one of the equivalent angle triples and warns; any is exact.
        warnings.simplefilter("ignore", UserWarning)
        rpy = rotation.as_euler("xyz")  # URDF rpy: fixed axes x, y, z
    return f'<origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/>'


def _geometry(shape) -> str:
    if isinstance(shape, Box):
        return f'<box size="{_fmt(shape.size)}"/>'
    if isinstance(shape, Cylinder):
        return f'<cylinder radius="{shape.radius:.9g}" length="{shape.length:.9g}"/>'
    if isinstance(shape, Capsule):
        return f'<capsule radius="{shape.radius:.9g}" length="{shape.length:.9g}"/>'
    raise TypeError(f"unsupported shape {shape!r}")


def _link(name: str, part) -> str:
    ixx, iyy, izz = part.inertia_diag
    lines = [
        f"<link name={quoteattr(name)}>",
        "<inertial>",
        _origin(part.com, _rotation(np.eye(3))),
        f'<mass value="{part.mass:.9g}"/>',
        f'<inertia ixx="{ixx:.9g}" iyy="{iyy:.9g}" izz="{izz:.9g}" ixy="0" ixz="0" iyz="0"/>',
        "</inertial>",
    ]
    for shape in part.shapes:
        placement = _origin(shape.position, _rotation(shape.rotation))
        geometry = f"<geometry>{_geometry(shape)}</geometry>"
        lines.append(f"<visual>{placement}{geometry}</visual>")
        lines.append(f"<collision>{placement}{geometry}</collision>")
    lines.append("</link>")
    return "\n".join(lines)


def _relative(parent: Pose, child: Pose) -> tuple[np.ndarray, Rotation]:
    """Child frame in parent coordinates."""
    r_parent = _rotation(parent.rotation)
    xyz = r_parent.inv().apply(np.subtract(child.position, parent.position))
    return xyz, r_parent.inv() * _rotation(child.rotation)


def urdf_string(description: BodyDescription, posture: str) -> str:
    """URDF text of a description in ``posture`` (zero joint positions = that posture).

    Parameters
    ----------
    description : BodyDescription
    posture : str

    Returns
    -------
    str

    Raises
    ------
    ValueError
        An unknown posture.
    """
    if posture not in description.postures:
        raise ValueError(f"unknown posture {posture!r}; the description has {description.postures}")
    main = description.main_body
    parts = [f"<robot name={quoteattr(description.name)}>", _link(MAIN_BODY, main)]
    for leg_id, leg in description.legs.items():
        for name, segment in leg.segments.items():
            parts.append(_link(link_name(leg_id, name), segment))
        for name, joint in leg.joints.items():
            child = leg.segments[joint.child]
            parent_pose = main.frame if joint.parent == MAIN_BODY else leg.segments[joint.parent].frame[posture]
            child_pose = child.frame[posture]
            xyz, rot = _relative(parent_pose, child_pose)
            sign = 1.0 if joint.output == "child" else -1.0
            axis = sign * _rotation(child_pose.rotation).inv().apply(joint.axis[posture])
            axis /= np.linalg.norm(axis)
            parts += [
                f'<joint name={quoteattr(joint_name(leg_id, name))} type="continuous">',
                f"<parent link={quoteattr(link_name(leg_id, joint.parent))}/>",
                f"<child link={quoteattr(link_name(leg_id, joint.child))}/>",
                _origin(xyz, rot),
                f'<axis xyz="{_fmt(axis)}"/>',
                '<dynamics damping="0" friction="0"/>',
                "</joint>",
            ]
    parts.append("</robot>")
    return "\n".join(parts)


@lru_cache(maxsize=1)
def _code_digest() -> str:
    return hashlib.sha256(Path(__file__).read_bytes()).hexdigest()[:16]


def urdf_and_orientation(description: BodyDescription, posture: str) -> tuple[str, list[float]]:
    """The URDF text of ``posture`` and the main body's start orientation (x, y, z, w).

    Both are kept in the cache folder (:func:`nwn_dsl.cache.cache_dir`), keyed by the
    description's content, the posture and this module's source, so that a run starts without
    generating them (which needs scipy's rotations): the same text and the same floats.

    Parameters
    ----------
    description : BodyDescription
    posture : str

    Returns
    -------
    (str, list of float)
    """
    key = hashlib.sha256("\0".join([description.model_dump_json(), posture, _code_digest()]).encode()).hexdigest()
    path = cache_dir().parent / "urdf" / f"{key[:32]}.json"
    if enabled():
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
            return entry["urdf"], entry["orientation"]
        except (OSError, ValueError, KeyError, TypeError):
            pass
    text = urdf_string(description, posture)
    orientation = [float(x) for x in _rotation(description.main_body.frame.rotation).as_quat()]
    if enabled():
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".json")
            with os.fdopen(fd, "w", encoding="utf-8") as handle:
                json.dump({"urdf": text, "orientation": orientation}, handle)
            os.replace(tmp, path)
        except OSError:
            pass
    return text, orientation


def build_ground(description: BodyDescription, client: int) -> int:
    """A static ground plane z = 0 with the description's contact coefficients.

    Parameters
    ----------
    description : BodyDescription
    client : int
        PyBullet client.

    Returns
    -------
    int
        The ground's body id.
    """
    shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
    ground = p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape, physicsClientId=client)
    contact = description.physics.ground
    p.changeDynamics(
        ground, -1, lateralFriction=contact.friction, restitution=contact.restitution, physicsClientId=client
    )
    return ground


def build_multibody(description: BodyDescription, posture: str, client: int, ground: int | None = None) -> BuiltBody:
    """Load the description into ``client`` in ``posture`` and set per-part contact dynamics.

    With a ``ground`` body, the parts not listed in ``physics.ground_contact`` get no contact with
    it: Bullet then never tests those pairs.

    Parameters
    ----------
    description : BodyDescription
    posture : str
    client : int
    ground : int, optional

    Returns
    -------
    BuiltBody
    """
    text, orientation = urdf_and_orientation(description, posture)
    flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_MAINTAIN_LINK_ORDER
    if description.physics.self_collision:
        flags |= p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
    fd, path = tempfile.mkstemp(suffix=".urdf", prefix=f"{description.name}_")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        frame = description.main_body.frame
        body = p.loadURDF(path, frame.position, orientation, flags=flags, physicsClientId=client)
    finally:
        os.unlink(path)

    index_of_joint: dict[str, int] = {}
    index_of_link: dict[str, int] = {MAIN_BODY: -1}
    for i in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, i, physicsClientId=client)
        index_of_joint[info[1].decode()] = i
        index_of_link[info[12].decode()] = i

    contact = description.physics.parts
    anchored = {MAIN_BODY} if description.main_body.friction_anchor else set()
    anchored |= {
        link_name(leg_id, name)
        for leg_id, leg in description.legs.items()
        for name, segment in leg.segments.items()
        if segment.friction_anchor
    }
    for name, link in index_of_link.items():
        p.changeDynamics(
            body,
            link,
            lateralFriction=contact.friction,
            restitution=contact.restitution,
            linearDamping=contact.linear_damping,
            angularDamping=contact.angular_damping,
            frictionAnchor=int(name in anchored),
            physicsClientId=client,
        )

    touching = description.physics.ground_contact
    if ground is not None and touching is not None:
        parts = {link_name(leg_id, name): name for leg_id, leg in description.legs.items() for name in leg.segments}
        parts[MAIN_BODY] = MAIN_BODY
        for name, link in index_of_link.items():
            if parts[name] not in touching:
                p.setCollisionFilterPair(body, ground, link, -1, 0, physicsClientId=client)

    names = tuple(joint_name(leg_id, j) for leg_id, leg in description.legs.items() for j in leg.joints)
    offsets = np.array([joint.angle[posture] for leg in description.legs.values() for joint in leg.joints.values()])
    distal = tuple(index_of_link[link_name(leg_id, list(leg.segments)[-1])] for leg_id, leg in description.legs.items())
    return BuiltBody(
        body_id=body,
        joint_indices=tuple(index_of_joint[n] for n in names),
        joint_names=names,
        angle_offsets=offsets,
        distal_links=distal,
    )
