"""Simulated bodies: the body protocol, body descriptions as data, the registry of body names,
PyBullet Hector, and the physics-free frozen and replay bodies.

Submodules load on first use: the frozen body never imports PyBullet.
"""

from importlib import import_module

_LAZY = {
    "Body": "protocol",
    "BodyDescription": "description",
    "BodyDescriptionError": "description",
    "load_body_description": "description",
    "FrozenBody": "frozen",
    "PyBulletHector": "hector",
    "ReplayBody": "replay",
    "body_names": "registry",
    "make_body": "registry",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
