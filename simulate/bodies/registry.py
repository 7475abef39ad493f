"""The bodies a run can name, found from the body descriptions that ship in the circuit library.

Every description ``bodies/NAME.yaml`` of the library is the body ``NAME``, simulated in
PyBullet; ``frozen`` (or ``frozen:NAME``) is the same description with its joints held at the
start posture, the open-loop setting of the deafferented preparations. Unknown names get a
close-match hint, as Gymnasium's ``make`` does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from nwn_dsl.errors import suggest
from nwn_dsl.library import library_path

from .description import load_body_description

__all__ = ["BodySpec", "FROZEN", "body_names", "make_body", "resolve_body"]

#: The prefix of the physics-free variant of a description.
FROZEN = "frozen"
_BODIES_FOLDER = "bodies"


@dataclass(frozen=True)
class BodySpec:
    """What a body name stands for: a description file and how it is simulated.

    Attributes
    ----------
    name : str
    description_path : pathlib.Path
    frozen : bool
        Joints held at the posture (no physics) instead of PyBullet.
    """

    name: str
    description_path: Path
    frozen: bool


def _descriptions(roots: Sequence[Path] = ()) -> dict[str, Path]:
    """Body name → description file: ``ROOT/bodies/*.yaml`` of each root, then the library's.

    A circuit copied out with ``nwn circuits --copy`` thus runs on its own, editable, bodies.
    """
    found: dict[str, Path] = {}
    for folder in [Path(r) / _BODIES_FOLDER for r in roots] + [library_path(_BODIES_FOLDER)]:
        for path in sorted(folder.glob("*.yaml")):
            found.setdefault(load_body_description(path).name, path)
    return found


def body_names(roots: Sequence[Path] = ()) -> list[str]:
    """The names :func:`make_body` accepts: every description, ``frozen`` and ``frozen:NAME``.

    Parameters
    ----------
    roots : sequence of pathlib.Path, optional
        Circuit folders whose ``bodies/`` are searched before the library's.

    Returns
    -------
    list of str

    Examples
    --------
    >>> body_names()
    ['hector', 'frozen', 'frozen:hector']
    """
    names = list(_descriptions(roots))
    return names + [FROZEN] + [f"{FROZEN}:{n}" for n in names]


def resolve_body(name: str, roots: Sequence[Path] = ()) -> BodySpec:
    """The spec of a body name, searched in ``roots`` first.

    Parameters
    ----------
    name : str
    roots : sequence of pathlib.Path, optional

    Returns
    -------
    BodySpec

    Raises
    ------
    ValueError
        An unknown name; the message lists the choices and a close match.

    Examples
    --------
    >>> resolve_body("frozen").frozen, resolve_body("hector").description_path.name
    (True, 'hector.yaml')
    """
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
              seed: int | None = None, roots: Sequence[Path] = ()):
    """Build the body ``name`` at ``posture``.

    Parameters
    ----------
    name : str
        A name of :func:`body_names`.
    posture : str
    physics_dt : float, optional
        For a PyBullet body.
    gui : bool, optional
    seed : int, optional
        Draws a random posture.
    roots : sequence of pathlib.Path, optional

    Returns
    -------
    Body
        :class:`~simulate.bodies.hector.PyBulletHector` or :class:`~simulate.bodies.frozen.FrozenBody`.

    Raises
    ------
    ValueError
        An unknown body or posture.
    """
    spec = resolve_body(name, roots)
    if spec.frozen:
        from .frozen import FrozenBody

        return FrozenBody(spec.description_path, posture=posture, seed=seed)
    from .hector import PyBulletHector

    return PyBulletHector(spec.description_path, posture=posture, physics_dt=physics_dt, gui=gui, seed=seed)
