"""Build a scene's ground in a PyBullet client: static bodies with the ground's contact coefficients.

The plane z = 0 is built exactly as before scenes existed (one collision plane, one static body,
its friction and restitution), so runs on the ``flat`` scene are bit-identical to them. Other
grounds add a static body of boxes and a height field; every ground body gets a visual shape, so
videos show the scene.
"""

from __future__ import annotations

import math

from simulate.bodies.pybullet_module import pybullet as p

from .terrain import Box, Terrain

__all__ = ["GROUND_COLOUR", "build_ground", "ray_height"]

#: RGBA of the boxes and the height field in videos.
GROUND_COLOUR = (0.55, 0.5, 0.42, 1.0)
#: Most child shapes PyBullet builds into one shape array (it silently drops the rest).
_MAX_SHAPES = 16


def build_ground(ground: Terrain, friction: float, restitution: float, client: int) -> tuple[int, ...]:
    """The static bodies of ``ground`` in ``client``; the first is the plane when there is one.

    ``friction`` and ``restitution`` are used where the ground does not give its own (the body
    description's ``physics.ground``).

    Parameters
    ----------
    ground : Terrain
    friction, restitution : float
        The body description's ``physics.ground``, where the ground gives none of its own.
    client : int
        PyBullet client.

    Returns
    -------
    tuple of int
        The static bodies' ids.
    """
    friction = friction if ground.friction is None else ground.friction
    restitution = restitution if ground.restitution is None else ground.restitution
    bodies: list[int] = []
    if ground.plane is not None:
        shape = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client)
        if ground.plane == 0.0:
            bodies.append(p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape, physicsClientId=client))
        else:
            bodies.append(p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape,
                                            basePosition=[0.0, 0.0, ground.plane], physicsClientId=client))
    for first in range(0, len(ground.boxes), _MAX_SHAPES):
        bodies.append(_boxes(ground.boxes[first:first + _MAX_SHAPES], client))
    if ground.field is not None:
        bodies.append(_height_field(ground, client))
    for body in bodies:
        p.changeDynamics(body, -1, lateralFriction=friction, restitution=restitution, physicsClientId=client)
    return tuple(bodies)


def _boxes(boxes: tuple[Box, ...], client: int) -> int:
    """One static body holding ``boxes`` (a compound shape: one broad-phase entry)."""
    halves = [list(b.half_extents) for b in boxes]
    centres = [list(b.center) for b in boxes]
    turns = [list(p.getQuaternionFromEuler((0.0, 0.0, b.yaw))) for b in boxes]
    kinds = [p.GEOM_BOX] * len(boxes)
    collision = p.createCollisionShapeArray(kinds, halfExtents=halves, collisionFramePositions=centres,
                                            collisionFrameOrientations=turns, physicsClientId=client)
    visual = p.createVisualShapeArray(kinds, halfExtents=halves, visualFramePositions=centres,
                                      visualFrameOrientations=turns, physicsClientId=client)
    body = p.createMultiBody(baseMass=0, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
                             physicsClientId=client)
    p.changeVisualShape(body, -1, rgbaColor=list(GROUND_COLOUR), physicsClientId=client)
    return body


def _height_field(ground: Terrain, client: int) -> int:
    """The height field, placed so that its sample [0, 0] lies at its origin.

    PyBullet centres a height field on its bounding box: x and y on the grid's middle, z halfway
    between the lowest and the highest sample.
    """
    field = ground.field
    ny, nx = field.heights.shape
    shape = p.createCollisionShape(p.GEOM_HEIGHTFIELD, meshScale=[field.cell, field.cell, 1.0],
                                   heightfieldData=field.heights.ravel().tolist(), numHeightfieldRows=nx,
                                   numHeightfieldColumns=ny, physicsClientId=client)
    centre = [field.origin[0] + field.cell * (nx - 1) / 2, field.origin[1] + field.cell * (ny - 1) / 2,
              (float(field.heights.min()) + float(field.heights.max())) / 2]
    body = p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape, basePosition=centre,
                             physicsClientId=client)
    p.changeVisualShape(body, -1, rgbaColor=list(GROUND_COLOUR), physicsClientId=client)
    return body


def ray_height(bodies: tuple[int, ...], x: float, y: float, client: int, top: float = 100.0) -> float:
    """Height of the highest of ``bodies`` at ``(x, y)`` by a vertical ray (tests use it).

    Parameters
    ----------
    bodies : tuple of int
    x, y : float
    client : int
    top : float, optional
        The ray runs from ``top`` down to ``-top`` (m).

    Returns
    -------
    float
        ``-inf`` where the ray meets none of ``bodies`` first.
    """
    hits = p.rayTest([x, y, top], [x, y, -top], physicsClientId=client)
    best = -math.inf
    for hit in hits:
        if hit[0] in bodies:
            best = max(best, hit[3][2])
    return best
