"""Typed body descriptions: a rigid multibody kept as data (YAML), validated on load.

The schema is generic: parts made of boxes, cylinders and capsules, revolute joints given in
world coordinates per posture, and one series-elastic drive law for all joints. Robot numbers
live in the YAML file (``circuits/bodies/hector.yaml``), never in Python.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from nwn_dsl.library import library_path

__all__ = [
    "Actuator", "BodyDescription", "BodyDescriptionError", "Box", "BusEncoding", "Capsule", "Cylinder", "DEFAULT_PATH",
    "FallCriteria", "FootPoint", "GroundContact", "IDENTITY", "Joint", "Layout", "Leg", "MAIN_BODY", "MainBody", "Mat3",
    "PartContact", "Physics", "Pose", "RANDOM_POSTURE", "RandomPosture", "Robustness", "Segment", "Shape",
    "SlipCriteria", "StumbleCriteria", "Vec3", "load_body_description",
]

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

IDENTITY: Mat3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
MAIN_BODY = "main_body"
#: Posture name that draws a start posture from the description's ``random_posture`` block.
RANDOM_POSTURE = "random"
DEFAULT_PATH = library_path("bodies/hector.yaml")
#: libyaml's safe loader where PyYAML has it (about 8x faster than the pure-Python one; a body
#: description needs no source locations, its errors name the field).
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

# Tolerance for consistency checks between redundant numbers (the sources round to ~5 digits).
_GEOMETRY_TOL = 1e-3


class BodyDescriptionError(ValueError):
    """A body description file is missing, malformed or inconsistent; the message names the file and the field.

    See Also
    --------
    load_body_description : raises it.
    """


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _ShapeBase(_Strict):
    position: Vec3 = (0.0, 0.0, 0.0)
    rotation: Mat3 = IDENTITY


class Box(_ShapeBase):
    """A box with full edge lengths ``size``, centred at ``position`` of its part.

    Attributes
    ----------
    type : "box"
    size : (float, float, float)
        m.
    """

    type: Literal["box"]
    size: Vec3


class Cylinder(_ShapeBase):
    """A cylinder along its local z axis.

    Attributes
    ----------
    type : "cylinder"
    radius, length : float
        m; ``length`` is the full length.
    """

    type: Literal["cylinder"]
    radius: float = Field(gt=0)
    length: float = Field(gt=0)


class Capsule(_ShapeBase):
    """A capsule along its local z axis.

    Attributes
    ----------
    type : "capsule"
    radius, length : float
        m; ``length`` is the cylindrical part, caps excluded.
    """

    type: Literal["capsule"]
    radius: float = Field(gt=0)
    length: float = Field(gt=0)


Shape = Annotated[Box | Cylinder | Capsule, Field(discriminator="type")]


class Pose(_Strict):
    """The frame of a part in world coordinates: ``p_world = position + rotation @ p_part``.

    Attributes
    ----------
    position : (float, float, float)
    rotation : 3 × 3 nested tuples
    """

    position: Vec3
    rotation: Mat3


class _PartBase(_Strict):
    mass: float = Field(gt=0)
    com: Vec3
    inertia_diag: Vec3
    friction_anchor: bool = False
    shapes: list[Shape]


class MainBody(_PartBase):
    """The free-floating root part; its frame is the same in every posture.

    Attributes
    ----------
    source : str
        Where the numbers come from (the authors' files).
    frame : Pose
    mass, com, inertia_diag, friction_anchor, shapes
        As every part: kg, centre of mass and diagonal inertia in its frame, collision shapes.
    """

    source: str
    frame: Pose


class Segment(_PartBase):
    """A leg segment; its frame sits on the joint that carries it, per posture.

    Attributes
    ----------
    frame : dict of str to Pose
        Per posture name.
    mass, com, inertia_diag, friction_anchor, shapes
        As every part.
    """

    frame: dict[str, Pose]


class Joint(_Strict):
    """A revolute joint between two parts, in world coordinates per posture.

    Attributes
    ----------
    parent, child : str
    output : "child" or "parent"
        Which side the drive moves.
    anchor, axis : dict of str to (float, float, float)
        Per posture.
    angle : dict of str to float
        The joint's angle (rad) in each posture.
    """

    parent: str
    child: str
    output: Literal["child", "parent"]
    anchor: dict[str, Vec3]
    axis: dict[str, Vec3]
    angle: dict[str, float]


class Leg(_Strict):
    """A chain of segments hanging off the main body.

    Attributes
    ----------
    name, source : str
    side, segment : str
        The leg's side and body segment (the run's topology comes from these).
    segments : dict of str to Segment
    joints : dict of str to Joint
        In order from the body outwards (the channel order).
    """

    name: str
    source: str
    side: str = Field(min_length=1)
    segment: str = Field(min_length=1)
    segments: dict[str, Segment]
    joints: dict[str, Joint]


class GroundContact(_Strict):
    """Contact coefficients with the ground.

    Attributes
    ----------
    friction : float
    restitution : float
        0 … 1.
    """
    friction: float = Field(ge=0)
    restitution: float = Field(ge=0, le=1)


class PartContact(GroundContact):
    """Contact coefficients and damping of the robot's parts.

    Attributes
    ----------
    friction, restitution : float
    linear_damping, angular_damping : float
    """
    linear_damping: float = Field(ge=0)
    angular_damping: float = Field(ge=0)


class Physics(_Strict):
    """Simulator settings; ``control_dt`` must be a whole number of ``physics_dt``.

    Attributes
    ----------
    source : str
    gravity : (float, float, float)
    physics_dt : float
        The default step (s).
    reference_physics_dt : float, optional
        The step of the simulator the body was taken from, where the two differ.
    control_dt : float
        The control tick (s).
    ground : GroundContact
    parts : PartContact
    self_collision : bool
    friction : "cone" or "pyramid"
        PyBullet's default cone, or two independent directions (ODE's ``dContactApprox1``).
    solver_iterations : int, optional
        Iteration limit per physics step (None: PyBullet's 50).
    ground_contact : list of str, optional
        Parts (``main_body`` or segment names) that collide with the ground; None: all.
    """

    source: str
    gravity: Vec3
    physics_dt: float = Field(gt=0)
    reference_physics_dt: float | None = Field(default=None, gt=0)
    control_dt: float = Field(gt=0)
    ground: GroundContact
    parts: PartContact
    self_collision: bool
    friction: Literal["cone", "pyramid"] = "cone"
    solver_iterations: int | None = Field(default=None, ge=1)
    ground_contact: list[str] | None = Field(default=None, min_length=1)


class Actuator(_Strict):
    """The series-elastic drive: ``torque = k*t*|t| + d*(u - joint speed)``, clipped.

    Attributes
    ----------
    source : str
    model : "series_elastic"
    spring_coefficient, damping, max_torque, command_limit : float
        See :class:`~simulate.bodies.actuator.SeriesElasticDrives`.
    """

    source: str
    model: Literal["series_elastic"]
    spring_coefficient: float = Field(gt=0)
    damping: float = Field(ge=0)
    max_torque: float = Field(gt=0)
    command_limit: float = Field(gt=0)


class FootPoint(_Strict):
    """The point of a leg that stands on the ground.

    Attributes
    ----------
    segment : str
    point : (float, float, float)
        In the frame of ``segment``.
    """

    segment: str
    point: Vec3


class RandomPosture(_Strict):
    """How ``posture: random`` draws a start posture (deterministic per seed).

    Every joint named in ``half_width`` is drawn uniformly in ``angle[around] ± half_width``; then,
    per leg, the ``level`` joint is solved (within ``± level_range`` of its ``around`` angle) so
    that the foot is as high as in ``around``, i.e. on the ground. The body then stands for
    ``settle`` seconds with its drives holding the drawn angles before t = 0.

    Attributes
    ----------
    source : str
    around : str
        The named posture drawn around.
    half_width : dict of str to float
        Joint → half width (rad).
    level : str
        The joint solved to keep the foot on the ground.
    level_range : float
    foot : FootPoint or None
        Default: the description's ``foot``.
    settle : float
        s.
    """

    source: str
    around: str
    half_width: dict[str, float]
    level: str
    level_range: float = Field(gt=0)
    foot: FootPoint | None = None
    settle: float = Field(ge=0)

    @model_validator(mode="after")
    def _check(self) -> RandomPosture:
        if self.level in self.half_width:
            raise ValueError(f"random_posture.level {self.level!r} is solved, it cannot also be drawn")
        if any(w < 0 for w in self.half_width.values()):
            raise ValueError("random_posture.half_width: widths must be >= 0")
        return self


class BusEncoding(_Strict):
    """Fixed-point transport of angles and commands between controller and drives.

    The drive side counts ``counts_per_turn`` per full turn (rad, or rad/s for commands); the host
    side maps counts in ``client_range`` linearly onto ``host_range`` (see
    :mod:`simulate.bodies.bus`).

    Attributes
    ----------
    source : str
    enabled : bool
        The default; ``PyBulletHector(bus_encoding=...)`` overrides it.
    counts_per_turn : int
    client_range : (int, int)
    host_range : (float, float)
    """

    source: str
    enabled: bool
    counts_per_turn: int = Field(gt=1)
    client_range: tuple[int, int]
    host_range: tuple[float, float]

    @model_validator(mode="after")
    def _check(self) -> BusEncoding:
        if self.client_range[0] >= self.client_range[1] or self.host_range[0] >= self.host_range[1]:
            raise ValueError("bus_encoding: client_range and host_range must be increasing pairs")
        return self


class FallCriteria(_Strict):
    """A fall: the main body's centre of mass lower than ``min_height`` (m) above the ground
    below it, or its roll or pitch beyond ``max_tilt`` (rad) in either direction.

    Attributes
    ----------
    min_height : float
        m.
    max_tilt : float
        rad.
    """

    min_height: float = Field(gt=0)
    max_tilt: float = Field(gt=0, le=3.15)


class StumbleCriteria(_Strict):
    """A stumble: a swing after which the foot finds no ground within ``touchdown_within`` s of
    its end (a missed step), or a swing in which the foot meets something between the fractions
    ``swing_window`` of its duration (an obstacle; contacts near lift-off and touch-down are normal).

    Attributes
    ----------
    touchdown_within : float
        s.
    swing_window : (float, float)
        Fractions of a swing.
    """

    touchdown_within: float = Field(gt=0)
    swing_window: tuple[float, float]

    @model_validator(mode="after")
    def _window(self) -> StumbleCriteria:
        low, high = self.swing_window
        if not 0 <= low < high <= 1:
            raise ValueError("robustness.stumble.swing_window: fractions 0 <= low < high <= 1 of a swing")
        return self


class SlipCriteria(_Strict):
    """A slip: a foot that slides more than ``distance`` (m, in the ground plane) during one
    uninterrupted ground contact.

    Attributes
    ----------
    distance : float
        m.
    """

    distance: float = Field(gt=0)


class Robustness(_Strict):
    """What the analysis counts as a fall, a stumble and a slip of this body (the manifest
    carries it; ``analysis.robustness`` reads it from there).

    Attributes
    ----------
    source : str
    fall : FallCriteria
    stumble : StumbleCriteria
    slip : SlipCriteria
    """

    source: str
    fall: FallCriteria
    stumble: StumbleCriteria
    slip: SlipCriteria


class Layout(_Strict):
    """Where the legs sit.

    Attributes
    ----------
    sides : list of str
        Side names (plot order, top first).
    segments : list of str
        From front to back.
    plot_order : list of str
        Legs from the top row down in footfall plots (default: by side and segment).
    """

    sides: list[str] = Field(min_length=1)
    segments: list[str] = Field(min_length=1)
    plot_order: list[str] = Field(default_factory=list)


class BodyDescription(_Strict):
    """A whole robot as data: main body, legs, drives and the physics it was tuned for (circuits/bodies/*.yaml).

    Attributes
    ----------
    name, source : str
    postures : list of str
        Named postures (every segment frame, joint anchor and angle is given per posture).
    layout : Layout
    physics : Physics
    actuator : Actuator
    bus_encoding : BusEncoding, optional
    main_body : MainBody
    legs : dict of str to Leg
    random_posture : RandomPosture, optional
    total_mass : float
        kg.

    Examples
    --------
    >>> hector = load_body_description()
    >>> hector.name, list(hector.legs), hector.postures, round(hector.total_mass, 2)
    ('hector', ['FL', 'FR', 'ML', 'MR', 'HL', 'HR'], ['default', 'start'], 11.8)
    """

    name: str
    source: str
    postures: list[str] = Field(min_length=1)
    layout: Layout
    physics: Physics
    actuator: Actuator
    bus_encoding: BusEncoding | None = None
    main_body: MainBody
    legs: dict[str, Leg] = Field(min_length=1)
    #: The point of each leg that stands on the ground (random postures level it; slips are
    #: measured there).
    foot: FootPoint | None = None
    random_posture: RandomPosture | None = None
    robustness: Robustness | None = None

    @model_validator(mode="after")
    def _check_consistency(self) -> BodyDescription:
        postures = set(self.postures)
        if self.foot is not None:
            for leg_id, leg in self.legs.items():
                if self.foot.segment not in leg.segments:
                    raise ValueError(f"foot: leg {leg_id} has no segment {self.foot.segment!r}")
        if RANDOM_POSTURE in postures:
            raise ValueError(f"postures: {RANDOM_POSTURE!r} is reserved for the random_posture block")
        if self.random_posture is not None:
            _check_random_posture(self)
        places: dict[tuple[str, str], str] = {}
        for leg_id, leg in self.legs.items():
            where = f"legs.{leg_id}"
            if leg.side not in self.layout.sides or leg.segment not in self.layout.segments:
                raise ValueError(f"{where}: side {leg.side!r} / segment {leg.segment!r} not in layout "
                                 f"{self.layout.sides} / {self.layout.segments}")
            if (leg.side, leg.segment) in places:
                raise ValueError(f"{where}: {places[(leg.side, leg.segment)]} already sits at {leg.side} {leg.segment}")
            places[(leg.side, leg.segment)] = leg_id
            for seg_name, seg in leg.segments.items():
                _require_postures(seg.frame, postures, f"{where}.segments.{seg_name}.frame")
            children: set[str] = set()
            for joint_name, joint in leg.joints.items():
                jw = f"{where}.joints.{joint_name}"
                for field in ("anchor", "axis", "angle"):
                    _require_postures(getattr(joint, field), postures, f"{jw}.{field}")
                if joint.child not in leg.segments:
                    raise ValueError(f"{jw}.child: unknown segment {joint.child!r}")
                if joint.parent != MAIN_BODY and joint.parent not in leg.segments:
                    raise ValueError(f"{jw}.parent: unknown part {joint.parent!r}")
                if joint.child in children:
                    raise ValueError(f"{jw}.child: segment {joint.child!r} has two joints")
                children.add(joint.child)
                for posture in self.postures:
                    _check_joint_geometry(leg.segments[joint.child], joint, posture, jw)
            missing = set(leg.segments) - children
            if missing:
                raise ValueError(f"{where}: segments without a joint: {sorted(missing)}")
        contact = self.physics.ground_contact
        if contact is not None:
            parts = {MAIN_BODY} | {name for leg in self.legs.values() for name in leg.segments}
            unknown = sorted(set(contact) - parts)
            if unknown:
                raise ValueError(f"physics.ground_contact: unknown part(s) {unknown}; have {sorted(parts)}")
        if self.layout.plot_order and sorted(self.layout.plot_order) != sorted(self.legs):
            raise ValueError(f"layout.plot_order {self.layout.plot_order} must list every leg once")
        for field in ("physics_dt", "reference_physics_dt"):
            step = getattr(self.physics, field)
            if step is None:
                continue
            ratio = self.physics.control_dt / step
            if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
                raise ValueError(f"physics.control_dt must be a whole number of physics.{field}")
        return self

    @property
    def foot_point(self) -> FootPoint | None:
        """The foot of every leg: the description's ``foot``, else the random posture's."""
        if self.foot is not None:
            return self.foot
        return self.random_posture.foot if self.random_posture is not None else None

    @property
    def total_mass(self) -> float:
        """Sum of all part masses."""
        legs = sum(seg.mass for leg in self.legs.values() for seg in leg.segments.values())
        return self.main_body.mass + legs


def _check_random_posture(description: BodyDescription) -> None:
    spec = description.random_posture
    if spec.around not in description.postures:
        raise ValueError(f"random_posture.around: unknown posture {spec.around!r}; have {description.postures}")
    for leg_id, leg in description.legs.items():
        for joint in (*spec.half_width, spec.level):
            if joint not in leg.joints:
                raise ValueError(f"random_posture: leg {leg_id} has no joint {joint!r}")
        if description.foot_point is None:
            raise ValueError("random_posture needs a foot (the description's 'foot' or its own)")
        if description.foot_point.segment not in leg.segments:
            raise ValueError(f"random_posture.foot: leg {leg_id} has no segment {description.foot_point.segment!r}")


def _require_postures(values: dict, postures: set[str], where: str) -> None:
    if set(values) != postures:
        raise ValueError(f"{where}: needs exactly the postures {sorted(postures)}, got {sorted(values)}")


def _check_joint_geometry(child: Segment, joint: Joint, posture: str, where: str) -> None:
    """The child's frame must sit on the joint anchor, and the axis must be a unit vector."""
    anchor = np.asarray(joint.anchor[posture])
    origin = np.asarray(child.frame[posture].position)
    if np.linalg.norm(anchor - origin) > _GEOMETRY_TOL:
        raise ValueError(f"{where}.anchor[{posture}] {anchor.tolist()} is not the child frame origin {origin.tolist()}")
    norm = float(np.linalg.norm(joint.axis[posture]))
    if abs(norm - 1.0) > _GEOMETRY_TOL:
        raise ValueError(f"{where}.axis[{posture}] has length {norm:.4f}, expected a unit vector")


def load_body_description(path: str | Path | None = None) -> BodyDescription:
    """Read and validate a body description YAML.

    The (frozen) description is kept per file version, so the bodies of a sweep, built one after
    another in one process, read and validate the file once.

    Parameters
    ----------
    path : str or pathlib.Path, optional
        Default: Hector (``circuits/bodies/hector.yaml`` of the library).

    Returns
    -------
    BodyDescription

    Raises
    ------
    BodyDescriptionError
        The file is missing or invalid (every problem named with its field).
    """
    path = Path(path) if path is not None else DEFAULT_PATH
    try:
        stat = path.stat()
    except OSError as exc:
        raise BodyDescriptionError(f"cannot read body description {path}: {exc}") from exc
    return _load_version(path.resolve(), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=8)
def _load_version(path: Path, mtime_ns: int, size: int) -> BodyDescription:
    from nwn_dsl.inputs import InputFileError, read_input_file

    try:
        raw = yaml.load(read_input_file(path), Loader=_YAML_LOADER)
    except InputFileError as exc:
        raise BodyDescriptionError(f"cannot read body description {path}: {exc}") from exc
    except yaml.YAMLError as exc:
        raise BodyDescriptionError(f"{path} is not valid YAML: {exc}") from exc
    if not isinstance(raw, dict):
        raise BodyDescriptionError(f"{path}: expected a mapping at the top level")
    try:
        return BodyDescription.model_validate(raw)
    except ValidationError as exc:
        raise BodyDescriptionError(f"{path}: invalid body description\n{exc}") from exc
