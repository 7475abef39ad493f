"""Simulated bodies: the body protocol, body descriptions as data, and PyBullet Hector."""

from simulate.bodies.description import (
    BodyDescription,
    BodyDescriptionError,
    load_body_description,
)
from simulate.bodies.hector import PyBulletHector
from simulate.bodies.protocol import Body

__all__ = ["Body", "BodyDescription", "BodyDescriptionError", "PyBulletHector", "load_body_description"]
