"""Amputation as a body overlay: a leg cut at a named segment loses every segment below it.

``{"ML": "femur"}`` keeps ML's coxa and femur and removes its tibia: the removed segments are
left out of the multibody, so that foot never touches anything. The joints that carried them
are gone as well, but the leg's controller keeps running: each removed joint's drive turns
unloaded, its joint side following its motor side exactly (torsion 0, speed = command), and the
body reports those angles as before (:class:`~simulate.bodies.hector.PyBulletHector`).

Example
-------
>>> from simulate.bodies.description import load_body_description
>>> removed_segments(load_body_description(), {"ML": "femur"})
{'ML': ('tibia',)}
"""

from __future__ import annotations

from collections.abc import Mapping

from nwn_dsl.errors import suggest

from .description import BodyDescription, Leg

__all__ = ["AmputationError", "removed_joints", "removed_segments"]


class AmputationError(ValueError):
    """An amputation names an unknown leg or segment, or cuts nothing.

    See Also
    --------
    removed_segments
    """


def _below(leg: Leg, segment: str) -> list[str]:
    """The segments carried, directly or not, by ``segment``, proximal first."""
    children = {}
    for joint in leg.joints.values():
        children.setdefault(joint.parent, []).append(joint.child)
    found, todo = [], list(children.get(segment, []))
    while todo:
        part = todo.pop(0)
        found.append(part)
        todo += children.get(part, [])
    return found


def removed_segments(description: BodyDescription, cuts: Mapping[str, str]) -> dict[str, tuple[str, ...]]:
    """Leg → the segments an amputation removes (those below the named, kept, segment).

    Raises
    ------
    AmputationError
        For an unknown leg or segment (with a close match) or a cut below which nothing hangs.
    """
    removed: dict[str, tuple[str, ...]] = {}
    for leg_id, segment in cuts.items():
        if leg_id not in description.legs:
            raise AmputationError(f"amputation: unknown leg '{leg_id}'{suggest(leg_id, description.legs)}; "
                                  f"legs: {', '.join(description.legs)}")
        leg = description.legs[leg_id]
        if segment not in leg.segments:
            raise AmputationError(f"amputation of {leg_id}: unknown segment '{segment}'"
                                  f"{suggest(str(segment), leg.segments)}; segments: {', '.join(leg.segments)}")
        below = _below(leg, segment)
        if not below:
            raise AmputationError(f"amputation of {leg_id} at {segment}: nothing hangs below {segment}; name the "
                                  f"segment that is kept (the cut is below it)")
        removed[leg_id] = tuple(below)
    return removed


def removed_joints(description: BodyDescription, removed: Mapping[str, tuple[str, ...]]) -> list[int]:
    """Channel positions (legs, then joints within a leg) of the joints whose child is removed.

    Parameters
    ----------
    description : BodyDescription
    removed : mapping of str to tuple of str
        What :func:`removed_segments` returns.

    Returns
    -------
    list of int
    """
    positions, k = [], 0
    for leg_id, leg in description.legs.items():
        gone = set(removed.get(leg_id, ()))
        for joint in leg.joints.values():
            if joint.child in gone:
                positions.append(k)
            k += 1
    return positions
