"""The axes of ``nwn sweep`` and the points they span.

Five axes, each optional, spanned as a grid in this order (the last varies fastest):

- ``--overlay-set A.yaml,B.yaml,none``: a hypothesis axis, one extra overlay per value
  (``none``: no extra overlay);
- ``--scene flat,rough``: the world axis, one scene per value (a single name is not an axis
  but the scene of every run);
- ``--velocity 50,40,30``: the velocity command (a single value or a ``T:V,...`` schedule is
  not an axis but the fixed input of every run);
- ``--param NAME=V1,...`` / ``NAME[FL,FR]=V1,...``: global or per-leg instance parameters
  (several form a grid, or vary together with ``--zip``), or disturbances of the body
  (``push.at=10,20``, ``push.force.y=0,40,80``, ``slip.friction=...``);
- ``--seeds 0-7`` / ``1,5,9``: the ensemble axis (the run's seed, e.g. the random start posture).

Each point gets a run-directory name from its index and values, e.g.
``05_v=30_R5ch=0.3_seed=2``.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from nwn.errors import UsageError
from nwn.limits import MAX_SEED, MAX_SWEEP_POINTS, check_count
from nwn_dsl.errors import Location, suggest

__all__ = ["Axes", "NO_OVERLAY", "Point", "SweepParam", "check_params", "count_points", "grid", "param_axis",
           "parse_overlay_set", "parse_param", "parse_scenes", "parse_seeds", "parse_velocities", "points", "seed_axis"]

_HERE = Location("nwn sweep")
_PARAM = re.compile(r"^\s*(?P<name>[A-Za-z_][\w.]*)\s*(?:\[(?P<legs>[^\]]*)\])?\s*=(?P<values>.*)$")
_SEED_RANGE = re.compile(r"^\s*(\d+)\s*-\s*(\d+)\s*$")
#: The ``--overlay-set`` word for "no extra overlay".
NO_OVERLAY = "none"


@dataclass(frozen=True)
class SweepParam:
    """One swept parameter: a global one (``legs`` empty) or an instance column for ``legs``.

    Attributes
    ----------
    name : str
    legs : tuple of str
    values : tuple of float
    label : str
        ``"pilo[FL,FR]"`` (the table's column).
    slug : str
        ``"pilo.FL-FR"`` (in run-directory names).

    Examples
    --------
    >>> p = parse_param("pilo[FL,FR]=0,1")
    >>> p.values, p.label, p.slug
    ((0.0, 1.0), 'pilo[FL,FR]', 'pilo.FL-FR')
    """

    name: str
    legs: tuple[str, ...]
    values: tuple[float, ...]

    @property
    def label(self) -> str:
        return f"{self.name}[{','.join(self.legs)}]" if self.legs else self.name

    @property
    def slug(self) -> str:
        """The label as a file-name part."""
        return f"{self.name}.{'-'.join(self.legs)}" if self.legs else self.name


def parse_param(text: str) -> SweepParam:
    """Parse ``--param``: ``NAME=0,0.1`` (a global parameter) or ``NAME[FL,FR]=0,1`` (one of those legs).

    Parameters
    ----------
    text : str

    Returns
    -------
    SweepParam

    Raises
    ------
    UsageError
        Not of that form, or a value that is not a number.

    Examples
    --------
    >>> parse_param("R5chD=0,0.1")
    SweepParam(name='R5chD', legs=(), values=(0.0, 0.1))
    """
    m = _PARAM.match(text)
    if not m:
        raise UsageError(f"--param expects NAME=V1,V2,... or NAME[LEG,...]=V1,..., got '{text}'", _HERE)
    legs = tuple(leg.strip() for leg in (m["legs"] or "").split(",") if leg.strip())
    if m["legs"] is not None and not legs:
        raise UsageError(f"--param {m['name']}: empty leg list in '{text}'", _HERE)
    values = _numbers(m["values"], f"--param {m['name']}")
    return SweepParam(m["name"], legs, values)


def param_axis(label: str, values: Iterable[float]) -> SweepParam:
    """A swept parameter from its label (``"R5chD"``, ``"pep[FL,HR]"``) and values, as :func:`nwn.sweep` takes it.

    Examples
    --------
    >>> param_axis("pep[FL,HR]", [6, 9])
    SweepParam(name='pep', legs=('FL', 'HR'), values=(6.0, 9.0))
    """
    try:
        numbers = [repr(float(v)) for v in values]
    except (TypeError, ValueError):
        raise UsageError(f"params[{label!r}]: expects a list of numbers, got {values!r}", _HERE) from None
    return parse_param(f"{label}={','.join(numbers)}")


def seed_axis(seeds: Iterable[int] | str | None) -> tuple[int, ...] | None:
    """The seeds of an ensemble axis: integers, or text as ``--seeds`` takes it (``"0-7"``).

    Examples
    --------
    >>> seed_axis(range(3)), seed_axis("0-2,8")
    ((0, 1, 2), (0, 1, 2, 8))
    """
    if seeds is None or isinstance(seeds, str):
        return parse_seeds(seeds)
    values = list(seeds)
    if not values or any(isinstance(v, bool) or not isinstance(v, int) or v < 0 for v in values):
        raise UsageError(f"seeds: expects non-negative integers, got {values!r}", _HERE)
    return parse_seeds(",".join(map(str, values)))


def _numbers(text: str, option: str) -> tuple[float, ...]:
    """Comma-separated distinct numbers (CircuitError naming ``option`` otherwise)."""
    items = [v.strip() for v in text.split(",")]
    if not items or any(not v for v in items):
        raise UsageError(f"{option}: empty value in '{text}'", _HERE)
    values = []
    for item in items:
        try:
            values.append(float(item))
        except ValueError:
            raise UsageError(f"{option}: '{item}' is not a number", _HERE) from None
    if len(set(values)) != len(values):
        raise UsageError(f"{option}: repeated value in '{text}'", _HERE)
    return tuple(values)


def parse_velocities(text: str | None) -> tuple[float, ...] | None:
    """Parse ``--velocity`` as an axis: ``50,40,30``; None when it is no axis.

    Parameters
    ----------
    text : str or None

    Returns
    -------
    tuple of float or None
        None when absent, one value, or a ``T:V`` schedule (those are the fixed input of every run).

    Raises
    ------
    UsageError
        A value that is not a number.

    Examples
    --------
    >>> parse_velocities("50,40,30"), parse_velocities("30"), parse_velocities("0:0,2:30")
    ((50.0, 40.0, 30.0), None, None)
    """
    if text is None or ":" in text or "," not in text:
        return None
    return _numbers(text, "--velocity")


def parse_scenes(text: str | None) -> tuple[str, ...] | None:
    """``flat,rough`` → the scene axis; None for no axis (absent or a single scene).

    >>> parse_scenes("flat,rough"), parse_scenes("rough")
    (('flat', 'rough'), None)

    Parameters
    ----------
    text : str, optional
        The ``--scene`` flag.

    Returns
    -------
    tuple of str or None

    Raises
    ------
    UsageError
        An empty or repeated name.
    """
    if text is None or "," not in text:
        return None
    names = [name.strip() for name in text.split(",")]
    if any(not name for name in names):
        raise UsageError(f"--scene: empty name in '{text}'", _HERE)
    if len(set(names)) != len(names):
        raise UsageError(f"--scene: repeated scene in '{text}'", _HERE)
    return tuple(names)


def parse_seeds(text: str | None) -> tuple[int, ...] | None:
    """Parse ``--seeds``: ``0-7``, ``1,5,9`` or a mix.

    Parameters
    ----------
    text : str or None

    Returns
    -------
    tuple of int or None
        None when absent.

    Raises
    ------
    UsageError
        A bad range or number, or a repeated seed.

    Examples
    --------
    >>> parse_seeds("0-3,8")
    (0, 1, 2, 3, 8)
    """
    if text is None:
        return None
    seeds: list[int] = []
    for item in text.split(","):
        span = _SEED_RANGE.match(item)
        if span:
            lo, hi = int(span[1]), int(span[2])
            if hi < lo:
                raise UsageError(f"--seeds: empty range '{item.strip()}'", _HERE)
            check_count(len(seeds) + hi - lo + 1, f"--seeds {text.strip()}:", MAX_SWEEP_POINTS, unit="seeds",
                        where=_HERE)
            seeds += range(lo, hi + 1)
        elif item.strip().isdigit():
            seeds.append(int(item))
        else:
            raise UsageError(f"--seeds expects N-M or N,M,... (non-negative integers), got '{item.strip()}'", _HERE)
    if len(set(seeds)) != len(seeds):
        raise UsageError(f"--seeds: repeated seed in '{text}'", _HERE)
    if any(seed > MAX_SEED for seed in seeds):
        raise UsageError(f"--seeds: a seed is larger than {MAX_SEED}", _HERE)
    return tuple(seeds)


def parse_overlay_set(text: str | None) -> tuple[Path | None, ...] | None:
    """Parse ``--overlay-set``: ``A.yaml,B.yaml,none`` (a hypothesis axis).

    Parameters
    ----------
    text : str or None

    Returns
    -------
    tuple of pathlib.Path or None, or None
        One entry per value (None for ``none``); None when absent.

    Raises
    ------
    UsageError
        An empty entry, a file that does not exist, or two entries with the same file name.
    """
    if text is None:
        return None
    items = [item.strip() for item in text.split(",")]
    if any(not item for item in items):
        raise UsageError(f"--overlay-set: empty entry in '{text}'", _HERE)
    paths: list[Path | None] = []
    for item in items:
        if item == NO_OVERLAY:
            paths.append(None)
            continue
        path = Path(item)
        if not path.is_file():
            raise UsageError(f"--overlay-set: overlay file {path} does not exist", _HERE)
        paths.append(path)
    stems = [_overlay_label(p) for p in paths]
    if len(set(stems)) != len(stems):
        raise UsageError(f"--overlay-set: two entries share the name {stems} (file names must differ)", _HERE)
    return tuple(paths)


def _overlay_label(path: Path | None) -> str:
    return NO_OVERLAY if path is None else path.stem


def check_params(params: list[SweepParam], compiled) -> None:
    """Every swept name must exist: a global parameter, an instance parameter with known legs, or
    a numeric world setting (``push.at``, ``push.force.y``, ...).

    Parameters
    ----------
    params : list of SweepParam
    compiled : CompiledCircuit
        The base circuit.

    Raises
    ------
    UsageError
        Every unknown parameter or leg at once, with close-match hints.
    """
    from nwn.run.world import is_world_setting, numeric_world_fields

    problems: list[str] = []
    instance_params = compiled.instance_params
    instances = list(instance_params)
    columns = set(next(iter(instance_params.values()), {}))
    for p in params:
        if is_world_setting(p.name):
            fields = numeric_world_fields()
            if p.legs or p.name not in fields:
                problems.append(f"--param: '{p.label}' is not a numeric world setting{suggest(p.name, fields)}")
            continue
        if not p.legs and p.name not in compiled.params:
            hint = " (an instance parameter: give the legs, NAME[FL,FR]=...)" if p.name in columns else \
                suggest(p.name, compiled.params)
            problems.append(f"--param: unknown global parameter '{p.name}'{hint}")
        if p.legs:
            if p.name not in columns:
                problems.append(f"--param: unknown instance parameter '{p.name}'{suggest(p.name, columns)}")
            unknown = [leg for leg in p.legs if leg not in instances]
            if unknown:
                problems.append(f"--param {p.name}: unknown leg(s) {', '.join(unknown)}; legs: {', '.join(instances)}")
    if len({p.label for p in params}) != len(params):
        problems.append("--param: the same parameter is swept twice")
    if problems:
        raise UsageError("; ".join(problems), _HERE)


def grid(params: list[SweepParam], zipped: bool) -> list[tuple[float, ...]]:
    """The parameter points: the cartesian product of the values, or the values side by side with ``zipped``.

    Parameters
    ----------
    params : list of SweepParam
    zipped : bool

    Returns
    -------
    list of tuple of float

    Raises
    ------
    UsageError
        ``zipped`` with value lists of different lengths.

    Examples
    --------
    >>> a, b = parse_param("a=0,1"), parse_param("b=5,6")
    >>> grid([a, b], zipped=False), grid([a, b], zipped=True)
    ([(0.0, 5.0), (0.0, 6.0), (1.0, 5.0), (1.0, 6.0)], [(0.0, 5.0), (1.0, 6.0)])
    """
    if zipped:
        lengths = {len(p.values) for p in params}
        if len(lengths) > 1:
            raise UsageError("--zip: every --param needs the same number of values", _HERE)
        return list(zip(*(p.values for p in params)))
    return list(itertools.product(*(p.values for p in params)))


@dataclass(frozen=True)
class Axes:
    """What a sweep varies; an axis that is None (or no params) is not varied.

    Together the axes form a grid, the last varying fastest: overlay set, velocity, parameters,
    seeds.

    Attributes
    ----------
    params : tuple of SweepParam
    zipped : bool
        Vary the parameters together instead of as a grid.
    velocities : tuple of float or None
    seeds : tuple of int or None
    overlays : tuple of pathlib.Path or None, or None

    short_names : bool
        Leave the parameter values out of the run names (``0042_v=30``): for samples of many
        parameters (a sensitivity design, a search batch) whose values would make names too
        long; the values are in the manifest and the results table all the same.

    Raises
    ------
    UsageError
        No axis at all.
    """

    params: tuple[SweepParam, ...] = ()
    zipped: bool = False
    velocities: tuple[float, ...] | None = None
    seeds: tuple[int, ...] | None = None
    overlays: tuple[Path | None, ...] | None = None
    scenes: tuple[str, ...] | None = None
    short_names: bool = False

    def __post_init__(self) -> None:
        if not self.params and all(axis is None for axis in (self.velocities, self.seeds, self.overlays,
                                                              self.scenes)):
            raise UsageError("nothing to sweep: give --param, --velocity V1,V2,..., --seeds, --scene A,B or "
                             "--overlay-set", _HERE)

    def columns(self) -> list[str]:
        """Column names of the axis values in the results table, in axis order."""
        cols = ["overlay"] if self.overlays is not None else []
        cols += ["scene"] if self.scenes is not None else []
        cols += ["velocity"] if self.velocities is not None else []
        cols += [p.label for p in self.params]
        return cols + (["seed"] if self.seeds is not None else [])


@dataclass(frozen=True)
class Point:
    """One run of the sweep: its index, run-directory name and the values of every axis.

    Attributes
    ----------
    index : int
    name : str
        ``"05_ov=none_v=30_R5ch=0.3_seed=2"``.
    overlay : pathlib.Path or None
    velocity : float or None
    values : tuple of float
        The swept parameters' values.
    seed : int or None
    """

    index: int
    name: str
    overlay: Path | None
    velocity: float | None
    values: tuple[float, ...]
    seed: int | None
    scene: str | None = None

    def row(self, axes: Axes) -> dict[str, object]:
        """The axis columns of this point's row in the results table."""
        row: dict[str, object] = {}
        if axes.overlays is not None:
            row["overlay"] = _overlay_label(self.overlay)
        if axes.scenes is not None:
            row["scene"] = self.scene
        if axes.velocities is not None:
            row["velocity"] = self.velocity
        row.update({p.label: v for p, v in zip(axes.params, self.values)})
        if axes.seeds is not None:
            row["seed"] = self.seed
        return row


def count_points(axes: Axes) -> int:
    """How many points the grid has, without listing them.

    Parameters
    ----------
    axes : Axes

    Returns
    -------
    int

    Examples
    --------
    >>> count_points(Axes(params=(parse_param("R5chD=0,0.1"),), seeds=tuple(range(10 ** 6))))
    2000000
    """
    n_values = 1
    if axes.params:
        n_values = len(axes.params[0].values) if axes.zipped else math.prod(len(p.values) for p in axes.params)
    return math.prod(len(axis) for axis in (axes.overlays, axes.velocities, axes.seeds) if axis is not None) * n_values


def points(axes: Axes) -> list[Point]:
    """Every point of the grid, named ``NN_part_part...`` (the index's width grows with the count).

    At most :data:`nwn.limits.MAX_SWEEP_POINTS`: the count is checked before any point is made.

    Parameters
    ----------
    axes : Axes

    Returns
    -------
    list of Point

    Raises
    ------
    UsageError
        More points than the limit.

    Examples
    --------
    >>> axes = Axes(params=(parse_param("R5chD=0,0.1"),), velocities=(20.0, 40.0))
    >>> [p.name for p in points(axes)]
    ['00_v=20_R5chD=0', '01_v=20_R5chD=0.1', '02_v=40_R5chD=0', '03_v=40_R5chD=0.1']
    >>> points(axes)[1].row(axes)
    {'velocity': 20.0, 'R5chD': 0.1}
    """
    check_count(count_points(axes), "sweep of", MAX_SWEEP_POINTS, unit="points", where=_HERE)
    overlays = axes.overlays if axes.overlays is not None else (None,)
    scenes = axes.scenes if axes.scenes is not None else (None,)
    velocities = axes.velocities if axes.velocities is not None else (None,)
    values = grid(list(axes.params), axes.zipped) if axes.params else [()]
    seeds = axes.seeds if axes.seeds is not None else (None,)
    combos = list(itertools.product(overlays, scenes, velocities, values, seeds))
    width = max(2, len(str(len(combos) - 1)))
    result = []
    for i, (overlay, scene, velocity, vals, seed) in enumerate(combos):
        parts = [f"ov={_overlay_label(overlay)}"] if axes.overlays is not None else []
        parts += [f"scene={scene}"] if scene is not None else []
        parts += [f"v={velocity:g}"] if velocity is not None else []
        parts += [] if axes.short_names else [f"{p.slug}={v:g}" for p, v in zip(axes.params, vals)]
        parts += [f"seed={seed}"] if seed is not None else []
        name = "_".join([f"{i:0{width}d}", *parts])
        result.append(Point(i, name, overlay, velocity, tuple(vals), seed, scene))
    return result
