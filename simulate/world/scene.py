"""Scenes as data: the ground a body walks on, read from ``scenes/NAME.yaml`` and validated.

A scene names one ground (``flat``, ``rough``, ``steps``, ``blocks`` or ``gaps``), where its
finite parts lie (``extent``), an optional incline and the ground's contact coefficients where
they differ from the body's. Every number is in SI units (m, s) but the incline's angle (degrees).
A bad scene is an error naming file, line and column, with the allowed range or a close match
for a misspelt key or type: a file that validates is read with libyaml (a run's start-up loads
no more of the language than it needs); one that does not is read again with the language's
located reader to say where.

Example::

    scene: rough
    description: a height field of 1 cm standard deviation
    extent: {x: [-1.5, 6.0], y: [-2.0, 2.0]}
    ground: {type: rough, amplitude: 0.01, correlation_length: 0.1, seed: 1, start: 1.0, cell: 0.02}
"""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, ValidationError, model_validator

from nwn_dsl.errors import CircuitError, Location, ProblemList, display_path, suggest
from nwn_dsl.inputs import InputFileError, read_input_file
from nwn_dsl.ranges import Range

__all__ = ["GROUND_TYPES", "Blocks", "Extent", "Flat", "Gaps", "Incline", "Rough", "Scene", "SceneError",
           "Steps", "load_scene"]

_Number = StrictInt | StrictFloat
#: A length in the world (m): a kilometre either way is far beyond any walk.
_COORDINATE = Range(lo=-1000, hi=1000)
_LENGTH = Range(lo=0, hi=1000, lo_open=True)
#: A height difference of the ground (m).
_HEIGHT = Range(lo=-10, hi=10)
_DEPTH = Range(lo=0, hi=10, lo_open=True)
_COUNT = Range(lo=1, hi=10_000, integer=True)
_SEED = Range(lo=0, hi=2**63 - 1, integer=True)
_FRICTION = Range(lo=0, hi=100)
_RESTITUTION = Range(lo=0, hi=1)
#: Incline angle (degrees): steeper than 60° is a wall, not a slope.
_ANGLE = Range(lo=0, hi=60, lo_open=True)
#: Most cells a height field may have (memory and PyBullet's build time stay small).
MAX_CELLS = 4_000_000

Coordinate = Annotated[_Number, _COORDINATE]
Length = Annotated[_Number, _LENGTH]


class SceneError(CircuitError):
    """A scene file is missing, malformed or inconsistent (located, one problem per line).

    See Also
    --------
    load_scene
    """


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _check_ranges(record: BaseModel, names: tuple[str, ...], strict: bool, prefix: str = "") -> None:
    """Each ``[low, high]`` field must increase (``strict``) or at least not decrease."""
    for name in names:
        low, high = getattr(record, name)
        if low > high or (strict and low == high):
            raise ValueError(f"{prefix}{name}: the range [{low:g}, {high:g}] must "
                             f"{'increase' if strict else 'not decrease'}")


class Extent(_Strict):
    """Where the finite parts of the ground lie: ``x`` and ``y`` ranges (m); beyond, the plane.

    Attributes
    ----------
    x, y : (float, float)
        m.
    """

    x: tuple[Coordinate, Coordinate]
    y: tuple[Coordinate, Coordinate]

    @model_validator(mode="after")
    def _increasing(self) -> Extent:
        _check_ranges(self, ("x", "y"), strict=True, prefix="extent.")
        return self


class Incline(_Strict):
    """The whole ground tilted by ``angle`` degrees: ``up`` (rising along +x, the walking
    direction), ``down`` (falling along +x) or ``across`` (rising towards +y, the left).

    Attributes
    ----------
    angle : float
        Degrees.
    direction : str
    """

    angle: Annotated[_Number, _ANGLE]
    direction: Literal["up", "down", "across"]


class _Ground(_Strict):
    """Contact coefficients of the ground; ``None``: the body description's ``physics.ground``."""

    friction: Annotated[_Number, _FRICTION] | None = None
    restitution: Annotated[_Number, _RESTITUTION] | None = None


class Flat(_Ground):
    """The plane z = 0.

    Attributes
    ----------
    type : "flat"
    friction, restitution : float or None
    """

    type: Literal["flat"]


class Rough(_Ground):
    """A height field: a Gaussian random field of standard deviation ``amplitude`` (m) whose
    heights are correlated as exp(-r²/2ℓ²) with ℓ = ``correlation_length`` (m), drawn from
    ``seed`` on a grid of ``cell`` (m). Flat for x < ``start``; the roughness grows to its full
    size over one correlation length after it.

    Attributes
    ----------
    amplitude, correlation_length, start, cell : float
        m.
    seed : int
    """

    type: Literal["rough"]
    amplitude: Annotated[_Number, Range(lo=0, hi=10)]
    correlation_length: Length
    seed: Annotated[StrictInt, _SEED]
    start: Coordinate
    cell: Length

    @model_validator(mode="after")
    def _resolved(self) -> Rough:
        if self.cell > self.correlation_length / 2:
            raise ValueError(f"cell {self.cell:g} m cannot resolve correlation_length {self.correlation_length:g} m: "
                             f"use at most half of it")
        return self


class Steps(_Ground):
    """``count`` steps across the path, each changing the ground's height by ``height`` (m,
    negative: down), the first at x = ``start``, the next ``spacing`` m further each.

    Attributes
    ----------
    start, height, spacing : float
        m.
    count : int
    """

    type: Literal["steps"]
    start: Coordinate
    height: Annotated[_Number, _HEIGHT]
    count: Annotated[StrictInt, _COUNT] = 1
    spacing: Length | None = None

    @model_validator(mode="after")
    def _spaced(self) -> Steps:
        if self.height == 0:
            raise ValueError("height 0 is no step: give the height difference in m (negative: down)")
        if self.count > 1 and self.spacing is None:
            raise ValueError(f"{self.count} steps need a spacing (m between their edges)")
        return self


class Blocks(_Ground):
    """``count`` boxes on the plane, placed from ``seed`` uniformly in x ∈ [start, start + length]
    and |y| ≤ width / 2, each with an edge ``size`` and a ``height`` drawn uniformly in the given
    [low, high] ranges (m) and a random turn about the vertical.

    Attributes
    ----------
    start, length, width : float
        m.
    count, seed : int
    size, height : (float, float)
        m.
    """

    type: Literal["blocks"]
    start: Coordinate
    length: Length
    width: Length
    count: Annotated[StrictInt, _COUNT]
    size: tuple[Length, Length]
    height: tuple[Length, Length]
    seed: Annotated[StrictInt, _SEED]

    @model_validator(mode="after")
    def _ranges(self) -> Blocks:
        _check_ranges(self, ("size", "height"), strict=False)
        return self


class Gaps(_Ground):
    """``count`` ditches across the path, ``width`` m wide and ``depth`` m deep, the first
    beginning at x = ``start``, the next ``spacing`` m further each.

    Attributes
    ----------
    start, width, depth, spacing : float
        m.
    count : int
    """

    type: Literal["gaps"]
    start: Coordinate
    width: Length
    depth: Annotated[_Number, _DEPTH]
    count: Annotated[StrictInt, _COUNT] = 1
    spacing: Length | None = None

    @model_validator(mode="after")
    def _spaced(self) -> Gaps:
        if self.count > 1 and self.spacing is None:
            raise ValueError(f"{self.count} ditches need a spacing (m between their starts)")
        if self.count > 1 and self.spacing <= self.width:
            raise ValueError(f"spacing {self.spacing:g} m must exceed the width {self.width:g} m (ditches would merge)")
        return self


Ground = Flat | Rough | Steps | Blocks | Gaps
#: Ground type name → its model.
GROUND_TYPES: dict[str, type[_Ground]] = {"flat": Flat, "rough": Rough, "steps": Steps, "blocks": Blocks,
                                          "gaps": Gaps}


class _SceneDocument(_Strict):
    scene: StrictStr = Field(min_length=1, max_length=200)
    description: StrictStr = ""
    source: StrictStr | None = None
    extent: Extent | None = None
    incline: Incline | None = None
    ground: dict[str, Any]


@dataclass(frozen=True)
class Scene:
    """A validated scene: its name, file, ground, extent and incline.

    ``sha256`` is the digest of the file's bytes, for the manifest.

    Attributes
    ----------
    name, description : str
    path : pathlib.Path
    sha256 : str
    ground : Flat, Rough, Steps, Blocks or Gaps
    extent : Extent or None
    incline : Incline or None
    """

    name: str
    description: str
    path: Path
    sha256: str
    ground: Ground
    extent: Extent | None
    incline: Incline | None

    @property
    def is_flat_plane(self) -> bool:
        """True for the untilted plane z = 0 (the world of every run before scenes existed)."""
        return isinstance(self.ground, Flat) and self.incline is None

    def to_json(self) -> dict[str, Any]:
        """Name, file and digest, and the scene's data as validated (for the manifest)."""
        return {"name": self.name, "description": self.description, "file": str(self.path), "sha256": self.sha256,
                "ground": self.ground.model_dump(),
                "extent": self.extent.model_dump() if self.extent else None,
                "incline": self.incline.model_dump() if self.incline else None}


def load_scene(path: str | Path) -> Scene:
    """Read and validate one scene file.

    Parameters
    ----------
    path:
        A scene YAML file (``circuits/scenes/NAME.yaml``).

    Returns
    -------
    Scene
        The validated scene (kept per file version: a sweep reads each file once).

    Raises
    ------
    SceneError
        Every problem of the file, each naming file, line and column.
    """
    path = Path(path)
    try:
        stat = path.stat()
    except OSError as exc:
        raise SceneError(f"cannot read scene file: {exc}", Location(display_path(path))) from None
    return _load_version(path.resolve(), stat.st_mtime_ns, stat.st_size)


#: libyaml's safe loader where PyYAML has it (the fast path; errors are located by the slow one).
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@functools.lru_cache(maxsize=16)
def _load_version(path: Path, mtime_ns: int, size: int) -> Scene:
    try:
        content = read_input_file(path)
    except InputFileError as exc:
        raise SceneError(f"cannot read the scene file: {exc}", Location(display_path(path))) from None
    digest = hashlib.sha256(content).hexdigest()
    try:
        data = yaml.load(content, Loader=_YAML_LOADER)
        top = _SceneDocument.model_validate(data)
        ground = GROUND_TYPES[data["ground"]["type"]].model_validate(data["ground"])
    except (yaml.YAMLError, ValidationError, KeyError, TypeError, AttributeError):
        raise _located_problems(path) from None
    if _extent_problems(ground, top.extent):
        raise _located_problems(path)
    return Scene(top.scene, " ".join(top.description.split()), path, digest, ground, top.extent, top.incline)


def _located_problems(path: Path) -> SceneError:
    """Every problem of an invalid scene file, each at its file, line and column."""
    from nwn_dsl.raw import Item, Source
    from nwn_dsl.specs import validate_spec
    from nwn_dsl.yamlio import load_yaml

    try:
        doc = load_yaml(path)
    except CircuitError as exc:
        return SceneError(exc.problems)
    root = Source(doc, ())
    if not isinstance(doc.data, dict):
        return SceneError("a scene file is a mapping with the keys " + ", ".join(_SceneDocument.model_fields),
                          root.locate())
    problems = ProblemList()
    top = validate_spec(_SceneDocument, Item(doc.data, root), "scene", problems)
    ground = _ground(doc.data.get("ground"), root.child("ground"), problems)
    if top is not None and ground is not None:
        for field, message in _extent_problems(ground, top.extent):
            problems.add(root.locate("ground", field), message)
    return SceneError(problems.problems or "invalid scene file", Location(display_path(path)))


def _ground(data: Any, source, problems: ProblemList) -> Ground | None:
    """The ground of a scene by its ``type``, with a close-match hint for an unknown type."""
    from nwn_dsl.raw import Item
    from nwn_dsl.specs import validate_spec

    if not isinstance(data, dict):
        return None  # the document's model reports a missing or non-mapping ground
    kind = data.get("type")
    if kind not in GROUND_TYPES:
        problems.add(source.locate("type"), f"ground: unknown type {kind!r}{suggest(str(kind), GROUND_TYPES)}; "
                                            f"types: {', '.join(GROUND_TYPES)}")
        return None
    return validate_spec(GROUND_TYPES[kind], Item(data, source), f"ground '{kind}'", problems)


def _extent_problems(ground: Ground, extent: Extent | None) -> list[tuple[str, str]]:
    """(ground field, message) for a ground whose finite parts the extent does not hold."""
    if isinstance(ground, Flat):
        return []
    if extent is None:
        return [("type", f"ground '{ground.type}' needs an 'extent' (x and y ranges in m where its parts lie)")]
    low, high = extent.x
    if not low < ground.start < high:
        return [("start", f"start {ground.start:g} m lies outside extent.x [{low:g}, {high:g}]")]
    problems = []
    end = _last_x(ground)
    if end > high:
        problems.append(("start", f"the {ground.type} end at x = {end:g} m, beyond extent.x [{low:g}, {high:g}]"))
    if isinstance(ground, Blocks) and ground.width / 2 > min(-extent.y[0], extent.y[1]):
        problems.append(("width", f"width {ground.width:g} m does not fit into extent.y {list(extent.y)}"))
    if isinstance(ground, Rough):
        cells = ((high - low) / ground.cell + 1) * ((extent.y[1] - extent.y[0]) / ground.cell + 1)
        if cells > MAX_CELLS:
            problems.append(("cell", f"the extent needs {cells:,.0f} cells of {ground.cell:g} m, more than "
                                     f"{MAX_CELLS:,}: use larger cells or a smaller extent"))
    return problems


def _last_x(ground: Ground) -> float:
    """Where the last part of a ground along x ends (m)."""
    if isinstance(ground, Steps):
        return ground.start + (ground.count - 1) * (ground.spacing or 0.0)
    if isinstance(ground, Gaps):
        return ground.start + (ground.count - 1) * (ground.spacing or 0.0) + ground.width
    if isinstance(ground, Blocks):
        return ground.start + ground.length
    return ground.start
