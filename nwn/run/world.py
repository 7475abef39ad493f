"""The world of a run: its scene, the disturbances of its body and an amputation, from its settings.

The ``run:`` blocks and the command line give them as settings like any other (``scene``,
``push.at``, ``push.duration``, ``push.force``, ``slip.leg``, ..., ``amputation``), so the
manifest records each with its source and ``--set push.force.y=60`` or a sweep's
``--param push.at=10,20`` override single values. This module sorts the command line's
assignments into circuit parameters and world settings, and turns the resolved settings into
the scene, the disturbances and the amputation the body is built with.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from nwn.errors import UsageError
from nwn_dsl.errors import Location, suggest

if TYPE_CHECKING:
    from simulate.world.disturbances import Disturbances
    from simulate.world.scene import Scene

__all__ = ["WORLD_BLOCKS", "World", "check_world", "combine_components", "is_world_setting", "numeric_world_fields",
           "resolve_world", "split_assignments", "world_fields"]

_HERE = Location("nwn run")
#: The disturbance blocks of a ``run:`` block, and their fields (settings ``BLOCK.FIELD``).
WORLD_BLOCKS: dict[str, tuple[str, ...]] = {"push": ("at", "duration", "force"),
                                            "slip": ("leg", "at", "duration", "friction")}
#: Fields that hold a name, not a number.
_NAMES = {"slip.leg"}
#: Vector fields and their components (``push.force.y``).
_VECTORS = {"push.force": ("x", "y", "z")}
#: The setting of the scene's name.
SCENE = "scene"
#: The setting of the amputation (leg → the segment it is cut below).
AMPUTATION = "amputation"


def world_fields() -> list[str]:
    """Every world setting ``--set`` and ``--param`` accept (``push.force.x`` and its kin included).

    Returns
    -------
    list of str
        ``push.at``, ..., ``slip.friction``, ``push.force.x``, ``push.force.y``, ``push.force.z``.
    """
    fields = [f"{block}.{name}" for block, names in WORLD_BLOCKS.items() for name in names]
    return fields + [f"{vector}.{c}" for vector, parts in _VECTORS.items() for c in parts]


def numeric_world_fields() -> list[str]:
    """The world settings that take one number (what a sweep's ``--param`` can vary).

    Returns
    -------
    list of str
        The world fields that are numbers (not ``slip.leg``, not the vector ``push.force``).
    """
    return [name for name in world_fields() if name not in _NAMES and name not in _VECTORS]


def is_world_setting(name: str) -> bool:
    """Whether an assignment's name addresses the world (``push.``, ``slip.``) rather than the circuit.

    Parameters
    ----------
    name : str
        An assignment's name.

    Returns
    -------
    bool

    Examples
    --------
    >>> is_world_setting("push.at"), is_world_setting("R3i")
    (True, False)
    """
    return name.partition(".")[0] in WORLD_BLOCKS


def split_assignments(items: Sequence[str], option: str = "--set") -> tuple[list[str], dict[str, Any]]:
    """``NAME=VALUE`` items → (the circuit's items, as given; world settings, parsed).

    Raises UsageError for a bad world setting.

    >>> split_assignments(["R3i=0.5", "push.at=20", "slip.leg=FL"])
    (['R3i=0.5'], {'push.at': 20.0, 'slip.leg': 'FL'})

    Parameters
    ----------
    items : sequence of str
        ``NAME=VALUE`` items (``--set``).
    option : str, optional
        The option, for messages.

    Returns
    -------
    (list of str, dict)
        The circuit's items as given, and the world settings by name.
    """
    circuit, world = [], {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not is_world_setting(name):
            circuit.append(item)
            continue
        world[name] = _world_value(name, value, option)
    return circuit, world


def check_world(settings: Mapping[str, Any], option: str = "world") -> dict[str, Any]:
    """World settings given by a caller (:func:`nwn.run`'s ``world=``), checked and converted.

    >>> check_world({"push.at": 20, "slip.leg": "FL"})
    {'push.at': 20.0, 'slip.leg': 'FL'}

    Parameters
    ----------
    settings : mapping of str to object
        World setting name → value.
    option : str, optional
        For messages.

    Returns
    -------
    dict
        The settings with numbers as floats and names as text.

    Raises
    ------
    UsageError
        An unknown setting (with a close match) or a value of the wrong kind.
    """
    return {str(name): _world_value(str(name), value, option) for name, value in settings.items()}


def _world_value(name: str, value: Any, option: str) -> Any:
    fields = world_fields()
    if name not in fields:
        raise UsageError(f"{option} {name}: not a world setting{suggest(name, fields)}; world settings: "
                         f"{', '.join(fields)}", _HERE)
    if name in _NAMES:
        if not str(value).strip():
            raise UsageError(f"{option} {name}: empty name", _HERE)
        return str(value).strip()
    try:
        return float(value)
    except (TypeError, ValueError):
        raise UsageError(f"{option} {name}: {str(value)!r} is not a number", _HERE) from None


@dataclass(frozen=True)
class World:
    """What a run's body meets: a scene, disturbances and an amputation (records for the manifest).

    Attributes
    ----------
    scene : simulate.world.scene.Scene
    disturbances : simulate.world.disturbances.Disturbances
    amputation : dict of str to str
        Leg → the segment it is cut below.
    """

    scene: Scene
    disturbances: Disturbances
    amputation: dict[str, str]

    def to_json(self) -> dict[str, Any]:
        push, slip = self.disturbances.push, self.disturbances.slip
        return {"push": push.model_dump(mode="json") if push else None,
                "slip": slip.model_dump(mode="json") if slip else None}


def combine_components(settings: dict, make_setting) -> None:
    """Fold component settings (``push.force.y``) into their vector (``push.force``), in place.

    Parameters
    ----------
    settings : dict of str to Setting
        The resolved settings, changed in place.
    make_setting : callable
        Builds a setting from a value and a source.
    """
    for vector, parts in _VECTORS.items():
        given = [(k, f"{vector}.{c}") for k, c in enumerate(parts) if f"{vector}.{c}" in settings]
        if not given:
            continue
        base = settings.get(vector)
        values = list(base.value) if base is not None and isinstance(base.value, (list, tuple)) else [0.0] * len(parts)
        sources = [base.source] if base is not None else []
        for k, key in given:
            values[k] = settings.pop(key).value
        sources.append(f"{', '.join(key for _, key in given)} from the command line")
        settings[vector] = make_setting(values, "; ".join(sources))


def resolve_world(settings: Mapping[str, Any], roots: Sequence[Path]) -> World:
    """The scene, disturbances and amputation the resolved ``settings`` (name → Setting) ask for.

    Raises
    ------
    UsageError
        For an unknown scene (close match and the list), an incomplete or invalid push or slip,
        naming where each of its values came from.
    """
    from pydantic import ValidationError

    from simulate.world.disturbances import Disturbances, Push, Slip
    from simulate.world.registry import resolve_scene

    scene_setting = settings[SCENE]
    try:
        scene = resolve_scene(str(scene_setting.value), roots)
    except ValueError as exc:
        raise UsageError(f"{exc} (scene from {scene_setting.source})", _HERE) from None
    blocks: dict[str, Any] = {}
    for block, model in (("push", Push), ("slip", Slip)):
        given = {name: settings[f"{block}.{name}"] for name in WORLD_BLOCKS[block] if f"{block}.{name}" in settings}
        if not given:
            continue
        missing = [name for name in WORLD_BLOCKS[block] if name not in given]
        where = "; ".join(f"{block}.{k} from {s.source}" for k, s in given.items())
        if missing:
            raise UsageError(f"{block}: missing {', '.join(missing)} ({where})", _HERE)
        try:
            blocks[block] = model(**{k: s.value for k, s in given.items()})
        except ValidationError as exc:
            problems = "; ".join(f"{block}.{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
            raise UsageError(f"{problems} ({where})", _HERE) from None
    amputation = settings.get(AMPUTATION)
    return World(scene, Disturbances(**blocks), dict(amputation.value) if amputation is not None else {})
