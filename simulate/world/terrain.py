"""The ground of a scene as geometry: an infinite plane, boxes and a height field, in numpy.

:func:`terrain` turns a validated :class:`~simulate.world.scene.Scene` into the few primitives a
physics engine builds (:mod:`simulate.world.build` for PyBullet) and answers how high the
ground is at a point (:meth:`Terrain.height`), which the body records under its centre of mass
where the ground is not the plane z = 0. Steps and gaps are height profiles along x spanning
the extent's width; blocks are boxes on the plane; rough ground is a height field. An incline
tilts gravity instead of the ground: on an infinite incline that is the same physics, and
heights, attitudes and distances stay measured in the incline's own frame (x up the slope, z
normal to it).

Example
-------
>>> import numpy as np
>>> t = Terrain(plane=0.0, boxes=(Box((1.5, 0.0, 0.05), (0.5, 1.0, 0.05)),), field=None)
>>> t.height(np.array([0.5, 1.5]), np.array([0.0, 0.0])).tolist()
[0.0, 0.1]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scene import Blocks, Extent, Flat, Gaps, Incline, Rough, Scene, Steps

__all__ = ["Box", "HeightField", "Terrain", "incline_gravity", "terrain"]

#: Uphill direction of each incline, in the scene's frame.
_UPHILL = {"up": (1.0, 0.0, 0.0), "down": (-1.0, 0.0, 0.0), "across": (0.0, 1.0, 0.0)}


@dataclass(frozen=True)
class Box:
    """A static box: centre (m), half extents (m) and a turn about the vertical (rad).

    Attributes
    ----------
    center, half_extents : (float, float, float)
        m.
    yaw : float
        rad.
    """

    center: tuple[float, float, float]
    half_extents: tuple[float, float, float]
    yaw: float = 0.0

    @property
    def top(self) -> float:
        return self.center[2] + self.half_extents[2]


@dataclass(frozen=True)
class HeightField:
    """Heights [ny, nx] (m) on a square grid of ``cell`` m whose sample [0, 0] sits at ``origin``.

    Attributes
    ----------
    heights : numpy.ndarray, shape (ny, nx)
    cell : float
    origin : (float, float)
    """

    heights: np.ndarray
    cell: float
    origin: tuple[float, float]

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Bilinear height at the points (NaN outside the grid).

        PyBullet splits each cell into two triangles, so inside a cell its surface differs from
        this by a fraction of the cell's height differences (well under the field's amplitude).
        """
        ny, nx = self.heights.shape
        u = (np.asarray(x, dtype=float) - self.origin[0]) / self.cell
        v = (np.asarray(y, dtype=float) - self.origin[1]) / self.cell
        inside = (u >= 0) & (u <= nx - 1) & (v >= 0) & (v <= ny - 1)
        i = np.clip(np.floor(u).astype(int), 0, nx - 2)
        j = np.clip(np.floor(v).astype(int), 0, ny - 2)
        fu, fv = np.clip(u - i, 0, 1), np.clip(v - j, 0, 1)
        h = self.heights
        value = ((1 - fu) * (1 - fv) * h[j, i] + fu * (1 - fv) * h[j, i + 1]
                 + (1 - fu) * fv * h[j + 1, i] + fu * fv * h[j + 1, i + 1])
        return np.where(inside, value, np.nan)


@dataclass(frozen=True)
class Terrain:
    """The primitives of a ground and its contact coefficients (``None``: the body's).

    Attributes
    ----------
    plane : float or None
        z of the infinite plane.
    boxes : tuple of Box
    field : HeightField or None
    friction, restitution : float or None
    """

    plane: float | None
    boxes: tuple[Box, ...]
    field: HeightField | None
    friction: float | None = None
    restitution: float | None = None

    @property
    def is_flat_plane(self) -> bool:
        """Only the plane z = 0."""
        return self.plane == 0.0 and not self.boxes and self.field is None

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Height of the ground's top surface at the points ``(x, y)`` (m; the highest part)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        top = np.full(np.broadcast(x, y).shape, -np.inf if self.plane is None else float(self.plane))
        for box in self.boxes:
            c, s = math.cos(box.yaw), math.sin(box.yaw)
            dx, dy = x - box.center[0], y - box.center[1]
            along, across = c * dx + s * dy, -s * dx + c * dy
            inside = (np.abs(along) <= box.half_extents[0]) & (np.abs(across) <= box.half_extents[1])
            top = np.where(inside, np.maximum(top, box.top), top)
        if self.field is not None:
            field = self.field.height(x, y)
            top = np.where(np.isfinite(field), np.maximum(top, np.nan_to_num(field, nan=-np.inf)), top)
        return top


def incline_gravity(gravity: tuple[float, float, float], incline: Incline | None) -> tuple[float, float, float]:
    """Gravity in the frame of an inclined ground: its size, pulled down the slope by sin(angle).

    >>> [round(g, 4) for g in incline_gravity((0.0, 0.0, -9.81), Incline(angle=30, direction="up"))]
    [-4.905, 0.0, -8.4957]

    Parameters
    ----------
    gravity : (float, float, float)
        m/s².
    incline : Incline or None

    Returns
    -------
    (float, float, float)
    """
    if incline is None:
        return tuple(gravity)
    size = float(np.linalg.norm(gravity))
    angle = math.radians(incline.angle)
    uphill = np.asarray(_UPHILL[incline.direction])
    tilted = -size * (math.sin(angle) * uphill + math.cos(angle) * np.array([0.0, 0.0, 1.0]))
    return tuple(float(v) + 0.0 for v in tilted)  # + 0.0: no negative zeros


def terrain(scene: Scene) -> Terrain:
    """The primitives of ``scene``'s ground (deterministic: seeds are part of the scene).

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    Terrain
    """
    ground = scene.ground
    contact = {"friction": ground.friction, "restitution": ground.restitution}
    if isinstance(ground, Flat):
        return Terrain(0.0, (), None, **contact)
    extent = scene.extent
    if isinstance(ground, Steps):
        edges = [ground.start + k * (ground.spacing or 0.0) for k in range(ground.count)]
        levels = [ground.height * (k + 1) for k in range(ground.count)]
        return _profile([extent.x[0], *edges], [0.0, *levels], extent, contact)
    if isinstance(ground, Gaps):
        pieces_x, pieces_level = [extent.x[0]], [0.0]
        for k in range(ground.count):
            begin = ground.start + k * (ground.spacing or 0.0)
            pieces_x += [begin, begin + ground.width]
            pieces_level += [-ground.depth, 0.0]
        return _profile(pieces_x, pieces_level, extent, contact)
    if isinstance(ground, Blocks):
        return Terrain(0.0, _blocks(ground), None, **contact)
    if isinstance(ground, Rough):
        field = _rough(ground, extent)
        return Terrain(float(field.heights.min()), (), field, **contact)
    raise TypeError(f"unsupported ground {ground!r}")


def _profile(starts: list[float], levels: list[float], extent: Extent, contact: dict) -> Terrain:
    """A ground whose height is ``levels[k]`` from ``starts[k]`` to the next start (the last to the
    extent's end): the plane at the lowest level and a box wherever the ground is higher."""
    plane = min(levels)
    ends = [*starts[1:], extent.x[1]]
    y_half = (extent.y[1] - extent.y[0]) / 2
    y_mid = (extent.y[1] + extent.y[0]) / 2
    boxes = []
    for begin, end, level in zip(starts, ends, levels, strict=True):
        if level > plane and end > begin:
            half = ((end - begin) / 2, y_half, (level - plane) / 2)
            boxes.append(Box(((begin + end) / 2, y_mid, plane + half[2]), half))
    return Terrain(float(plane), tuple(boxes), None, **contact)


def _blocks(ground: Blocks) -> tuple[Box, ...]:
    rng = np.random.default_rng(ground.seed)
    n = ground.count
    x = rng.uniform(ground.start, ground.start + ground.length, n)
    y = rng.uniform(-ground.width / 2, ground.width / 2, n)
    size = rng.uniform(*ground.size, n)
    height = rng.uniform(*ground.height, n)
    yaw = rng.uniform(0.0, math.pi / 2, n)
    return tuple(Box((float(x[k]), float(y[k]), float(height[k] / 2)), (float(size[k] / 2), float(size[k] / 2),
                     float(height[k] / 2)), float(yaw[k])) for k in range(n))


def _rough(ground: Rough, extent: Extent) -> HeightField:
    from scipy.ndimage import gaussian_filter  # only rough ground needs it

    nx = int(math.floor((extent.x[1] - extent.x[0]) / ground.cell + 1e-9)) + 1
    ny = int(math.floor((extent.y[1] - extent.y[0]) / ground.cell + 1e-9)) + 1
    rng = np.random.default_rng(ground.seed)
    white = rng.standard_normal((ny, nx))
    # White noise filtered by a Gaussian of width l/sqrt(2) has the covariance exp(-r^2 / 2 l^2).
    smooth = gaussian_filter(white, sigma=ground.correlation_length / (math.sqrt(2.0) * ground.cell), mode="reflect")
    spread = float(smooth.std())
    heights = smooth * (ground.amplitude / spread if spread > 0 else 0.0)
    x = extent.x[0] + ground.cell * np.arange(nx)
    ramp = np.clip((x - ground.start) / ground.correlation_length, 0.0, 1.0)
    heights = heights * (ramp * ramp * (3.0 - 2.0 * ramp))[None, :]
    return HeightField(heights, float(ground.cell), (float(extent.x[0]), float(extent.y[0])))
