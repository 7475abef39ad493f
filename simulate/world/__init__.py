"""The world a body walks in: scenes as data, their ground in PyBullet, and disturbances.

Submodules load on first use: reading a scene imports neither PyBullet nor scipy.
"""

from simulate._lazy import lazy_attributes

_LAZY = {
    "Scene": "scene",
    "SceneError": "scene",
    "load_scene": "scene",
    "Terrain": "terrain",
    "terrain": "terrain",
    "incline_gravity": "terrain",
    "build_ground": "build",
    "DEFAULT_SCENE": "registry",
    "resolve_scene": "registry",
    "scene_names": "registry",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY)
