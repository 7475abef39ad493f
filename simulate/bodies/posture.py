"""Start postures of a body description: the named ones, and random ones drawn per seed.

A random posture perturbs a named posture's joint angles within the ranges of the
description's ``random_posture`` block and re-levels every foot onto the ground by solving one
joint per leg. The kinematics is plain numpy on the description (no physics engine), so the
frozen body and the PyBullet body draw exactly the same angles for a seed.
"""

from __future__ import annotations

import numpy as np

from simulate.bodies.description import MAIN_BODY, RANDOM_POSTURE, BodyDescription, Leg

__all__ = ["angles_by_leg", "available_postures", "base_posture", "foot_position", "posture_angles"]


def available_postures(description: BodyDescription) -> tuple[str, ...]:
    """The named postures of a description, plus ``"random"`` when it says how to draw one.

    Parameters
    ----------
    description : BodyDescription

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> from simulate.bodies.description import load_body_description
    >>> available_postures(load_body_description())
    ('default', 'start', 'random')
    """
    extra = (RANDOM_POSTURE,) if description.random_posture is not None else ()
    return (*description.postures, *extra)


def base_posture(description: BodyDescription, posture: str) -> str:
    """The named posture whose geometry a posture starts from (``random`` → its ``around``).

    Parameters
    ----------
    description : BodyDescription
    posture : str

    Returns
    -------
    str

    Raises
    ------
    ValueError
        An unknown posture (the message lists the available ones).

    Examples
    --------
    >>> from simulate.bodies.description import load_body_description
    >>> base_posture(load_body_description(), "random")
    'start'
    """
    if posture == RANDOM_POSTURE and description.random_posture is not None:
        return description.random_posture.around
    if posture not in description.postures:
        raise ValueError(f"unknown posture {posture!r}; choose one of {list(available_postures(description))}")
    return posture


def _chain(leg: Leg, segment: str) -> list[str]:
    """Joint names from the main body down to ``segment``, proximal first."""
    by_child = {joint.child: name for name, joint in leg.joints.items()}
    chain: list[str] = []
    part = segment
    while part != MAIN_BODY:
        name = by_child[part]
        chain.append(name)
        part = leg.joints[name].parent
    return chain[::-1]


def foot_position(description: BodyDescription, posture: str, leg_id: str, deltas: dict[str, float]) -> np.ndarray:
    """World position of a leg's foot when its joints turn by ``deltas`` from ``posture``.

    The main body stays where ``posture`` puts it. Distal joints turn first, about their axes in
    ``posture``; each proximal turn then carries everything below it.

    Parameters
    ----------
    description : BodyDescription
    posture : str
    leg_id : str
    deltas : dict of str to float
        Joint → turn (rad).

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    from scipy.spatial.transform import Rotation  # random postures only; 0.25 s to import

    leg = description.legs[leg_id]
    foot = description.random_posture.foot
    frame = leg.segments[foot.segment].frame[posture]
    point = np.asarray(frame.position) + np.asarray(frame.rotation) @ np.asarray(foot.point)
    for name in reversed(_chain(leg, foot.segment)):
        joint = leg.joints[name]
        # The authors' angle turns the output part; when that is the parent, the child turns back.
        sign = 1.0 if joint.output == "child" else -1.0
        turn = Rotation.from_rotvec(sign * deltas.get(name, 0.0) * np.asarray(joint.axis[posture]))
        anchor = np.asarray(joint.anchor[posture])
        point = anchor + turn.apply(point - anchor)
    return point


def _draw_leg(description: BodyDescription, leg_id: str, rng: np.random.Generator) -> dict[str, float]:
    """Deltas of one leg: drawn joints uniform in their half-width, the level joint solved."""
    spec = description.random_posture
    deltas = {name: float(rng.uniform(-width, width)) for name, width in spec.half_width.items()}
    height = foot_position(description, spec.around, leg_id, {})[2]

    def misfit(level: float) -> float:
        return float(foot_position(description, spec.around, leg_id, {**deltas, spec.level: level})[2] - height)

    from scipy.optimize import brentq  # only random postures need it (0.2-0.4 s to import)

    low, high = -spec.level_range, spec.level_range
    if misfit(low) * misfit(high) > 0:
        raise ValueError(f"random posture: leg {leg_id}'s foot cannot be levelled by {spec.level} within "
                         f"±{spec.level_range} rad; narrow random_posture.half_width")
    deltas[spec.level] = float(brentq(misfit, low, high, xtol=1e-12))
    return deltas


def posture_angles(description: BodyDescription, posture: str, seed: int | None = None) -> np.ndarray:
    """Joint angles [legs × joints, channel order] of ``posture``; ``random`` draws them from ``seed``.

    Raises
    ------
    ValueError
        For an unknown posture, or ``random`` without a seed or without a ``random_posture`` block.
    """
    base = base_posture(description, posture)
    legs = description.legs
    named = np.array([joint.angle[base] for leg in legs.values() for joint in leg.joints.values()])
    if posture != RANDOM_POSTURE:
        return named
    if seed is None:
        raise ValueError("posture 'random' needs a seed (the draw is deterministic per seed)")
    rng = np.random.default_rng(seed)
    deltas = [_draw_leg(description, leg_id, rng) for leg_id in legs]
    drawn = [d.get(name, 0.0) for d, leg in zip(deltas, legs.values()) for name in leg.joints]
    return named + np.array(drawn)


def angles_by_leg(description: BodyDescription, angles: np.ndarray) -> dict[str, dict[str, float]]:
    """``{leg: {joint: angle}}`` of a channel-ordered angle vector (for manifests).

    Parameters
    ----------
    description : BodyDescription
    angles : numpy.ndarray
        One angle per joint, legs in description order.

    Returns
    -------
    dict of str to dict of str to float
    """
    values = iter(np.asarray(angles, dtype=float).tolist())
    return {leg_id: {name: next(values) for name in leg.joints} for leg_id, leg in description.legs.items()}
