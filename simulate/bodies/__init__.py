"""Simulated bodies: the body protocol, body descriptions as data, the registry of body names,
PyBullet Hector, the physics-free frozen and replay bodies, and forward kinematics of a
description (foot points from recorded joint angles).

Submodules load on first use: the frozen body never imports PyBullet.
"""

from simulate._lazy import lazy_attributes

_LAZY = {
    "Body": "protocol",
    "BodyDescription": "description",
    "BodyDescriptionError": "description",
    "load_body_description": "description",
    "FootKinematics": "kinematics",
    "FrozenBody": "frozen",
    "PyBulletHector": "hector",
    "ReplayBody": "replay",
    "body_names": "registry",
    "make_body": "registry",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
