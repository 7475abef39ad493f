"""The bodies a run can name, found from the body descriptions that ship in the circuit library.

Every description ``bodies/NAME.yaml`` of the library is the body ``NAME``, simulated in
PyBullet; ``frozen`` (or ``frozen:NAME``) is the same description with its joints held at the
start posture, the open-loop setting of the deafferented preparations. Unknown names get a
close-match hint, as Gymnasium's ``make`` does.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from nwn_dsl.errors import suggest
from nwn_dsl.library import named_documents

from .description import load_body_description

__all__ = ["BodySpec", "FROZEN", "body_names", "make_body", "resolve_body"]

#: The prefix of the physics-free variant of a description.
FROZEN = "frozen"
_BODIES_FOLDER = "bodies"


@dataclass(frozen=True)
class BodySpec:
    """What a body name stands for: a description file and how it is simulated."""

    name: str
    description_path: Path
    frozen: bool


def _descriptions(roots: Sequence[Path] = ()) -> dict[str, Path]:
    """Body name → description file: ``ROOT/bodies/*.yaml`` of each root, then the library's.

    A circuit copied out with ``nwn circuits --copy`` thus runs on its own, editable, bodies.
    """
    return named_documents(_BODIES_FOLDER, roots, lambda path: load_body_description(path).name)


def body_names(roots: Sequence[Path] = ()) -> list[str]:
    """The names ``make_body`` accepts: the descriptions, ``frozen`` and ``frozen:NAME``."""
    names = list(_descriptions(roots))
    return names + [FROZEN] + [f"{FROZEN}:{n}" for n in names]


def resolve_body(name: str, roots: Sequence[Path] = ()) -> BodySpec:
    """The spec of a body name, searched in ``roots`` first; ``ValueError`` naming the choices."""
    descriptions = _descriptions(roots)
    kind, _, described = name.partition(":")
    if kind == FROZEN:
        target = described or next(iter(descriptions), "")
        if target in descriptions:
            return BodySpec(name, descriptions[target], frozen=True)
    elif not described and name in descriptions:
        return BodySpec(name, descriptions[name], frozen=False)
    choices = body_names(roots)
    raise ValueError(f"unknown body '{name}'{suggest(name, choices)}; bodies: {', '.join(choices)}")


def make_body(name: str, posture: str, *, physics_dt: float | None = None, gui: bool = False,
              seed: int | None = None, roots: Sequence[Path] = (), scene=None, disturbances=None,
              amputation: Mapping[str, str] | None = None):
    """Build the body ``name`` at ``posture`` in ``scene``, with ``disturbances`` and an ``amputation``.

    Raises
    ------
    ValueError
        For an unknown body or posture, or a world a frozen body cannot have (its joints never
        move: it stands on no ground, is pushed by nothing and has all its legs).
    """
    spec = resolve_body(name, roots)
    if spec.frozen:
        from .frozen import FrozenBody

        worldly = [what for what, given in (("a scene other than the plane z = 0",
                                             scene is not None and not scene.is_flat_plane),
                                            ("disturbances", bool(disturbances)), ("an amputation", bool(amputation)))
                   if given]
        if worldly:
            raise ValueError(f"body '{name}' holds its joints and touches nothing: it cannot have "
                             f"{' or '.join(worldly)}")
        return FrozenBody(spec.description_path, posture=posture, seed=seed)
    from .hector import PyBulletHector

    return PyBulletHector(spec.description_path, posture=posture, physics_dt=physics_dt, gui=gui, seed=seed,
                          scene=scene, disturbances=disturbances, amputation=amputation)
