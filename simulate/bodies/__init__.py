"""Simulated bodies: the body protocol, body descriptions as data, PyBullet Hector, and the
physics-free frozen and replay bodies."""

from simulate.bodies.description import (
    BodyDescription,
    BodyDescriptionError,
    load_body_description,
)
from simulate.bodies.frozen import FrozenBody
from simulate.bodies.hector import PyBulletHector
from simulate.bodies.protocol import Body
from simulate.bodies.replay import ReplayBody

__all__ = [
    "Body",
    "BodyDescription",
    "BodyDescriptionError",
    "FrozenBody",
    "PyBulletHector",
    "ReplayBody",
    "load_body_description",
]
