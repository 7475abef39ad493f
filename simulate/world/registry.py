"""The scenes a run can name, found from the scene files that ship in the circuit library.

Every file ``scenes/NAME.yaml`` of a library root is the scene its ``scene:`` key names; a
circuit copied out with ``nwn circuits --copy`` finds its own (editable) scenes first. Unknown
names get a close-match hint, as body names do.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from nwn_dsl.errors import suggest
from nwn_dsl.library import named_documents

from .scene import Scene, load_scene

__all__ = ["DEFAULT_SCENE", "resolve_scene", "scene_files", "scene_names"]

#: The scene of a run that names none: the plane z = 0.
DEFAULT_SCENE = "flat"
_SCENES_FOLDER = "scenes"


def scene_files(roots: Sequence[Path] = ()) -> dict[str, Path]:
    """Scene name → file: ``ROOT/scenes/*.yaml`` of each root, then the library's.

    Parameters
    ----------
    roots : sequence of pathlib.Path, optional

    Returns
    -------
    dict of str to pathlib.Path
    """
    return named_documents(_SCENES_FOLDER, roots, lambda path: load_scene(path).name)


def scene_names(roots: Sequence[Path] = ()) -> list[str]:
    """The names :func:`resolve_scene` accepts, sorted.

    Parameters
    ----------
    roots : sequence of pathlib.Path, optional

    Returns
    -------
    list of str

    Examples
    --------
    >>> "flat" in scene_names()
    True
    """
    return sorted(scene_files(roots))


def resolve_scene(name: str, roots: Sequence[Path] = ()) -> Scene:
    """The scene called ``name``, searched in ``roots`` first.

    Raises
    ------
    ValueError
        For an unknown name, with a close match and the list of scenes.
    SceneError
        When a scene file is invalid (located).
    """
    files = scene_files(roots)
    if name in files:
        return load_scene(files[name])
    raise ValueError(f"unknown scene '{name}'{suggest(name, files)}; scenes: {', '.join(sorted(files))}")
