"""Comparison metrics: one flat set of numbers per run, and statistics of two ensembles.

``nwn compare`` puts two runs (or two ensembles of runs) side by side.  Every run is reduced
to scalar metrics over its analysis window (per-leg period, duty factor, swing and stance
durations, contralateral and ipsilateral phases, the fractions of each ipsilateral swing
order, the signed net speed, whether it fell) plus its gait class.  Ensembles are described
by mean ± sd; the difference B − A gets a seeded percentile-bootstrap interval, so the same
inputs always give the same numbers.  Phases are circular: their mean is the circular mean,
their spread the circular standard deviation, their difference wrapped to [−0.5, 0.5).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .events import circular_mean
from .run_dir import Run
from .sequence import chain_label, ipsilateral_chains
from .summary import summarize
from .window import analysis_window

__all__ = [
    "DEFAULT_BOOTSTRAP",
    "Bootstrap",
    "Metric",
    "RunMetrics",
    "describe",
    "difference",
    "run_metrics",
    "signed_speed",
]

#: Per-leg step statistics: (metric label, key in the gait summary, unit).
_LEG_FIELDS: tuple[tuple[str, str, str], ...] = (
    ("period", "period_mean", "s"),
    ("duty", "duty_factor", ""),
    ("swing", "swing_mean", "s"),
    ("stance", "stance_mean", "s"),
)


@dataclass(frozen=True)
class Metric:
    """Name, unit and kind of one compared number.

    Attributes
    ----------
    name : str
        As in the comparison table (``"FL period"``, ``"phase FR/FL"``).
    unit : str
        ``"s"``, ``"m/s"`` or empty.
    circular : bool
        A phase in [0, 1): means and differences are circular.
    """

    name: str
    unit: str = ""
    circular: bool = False


@dataclass(frozen=True)
class Bootstrap:
    """Percentile-bootstrap settings of a comparison.

    Attributes
    ----------
    n : int
        Resamples (default 2000).
    seed : int
        Seed of the resampling: the same inputs give the same interval.
    level : float
        Confidence level of the interval (default 0.95).
    """

    n: int = 2000
    seed: int = 0
    level: float = 0.95


DEFAULT_BOOTSTRAP = Bootstrap()


@dataclass
class RunMetrics:
    """The scalar metrics of one run (NaN where not measurable) and its gait class.

    Attributes
    ----------
    path : str
        The run directory.
    legs : tuple of str
    metrics : list of Metric
        In table order.
    values : dict of str to float
        Per metric name.
    gait_class : str
    """

    path: str
    legs: tuple[str, ...]
    metrics: list[Metric] = field(default_factory=list)
    values: dict[str, float] = field(default_factory=dict)
    gait_class: str = "none"

    def add(self, metric: Metric, value: float | None) -> None:
        self.metrics.append(metric)
        self.values[metric.name] = float("nan") if value is None else float(value)


def signed_speed(
    t: np.ndarray, body_pos: np.ndarray, body_rpy: np.ndarray | None, axis: tuple[float, float] = (1.0, 0.0)
) -> float:
    """Mean speed (m/s) along the body's own axis: positive forward, negative backward.

    Each ground-plane step is projected on ``axis`` (in body coordinates, default the body x
    axis) rotated by the yaw at the start of the step, so a backward walker reads negative
    even after turning.

    Parameters
    ----------
    t, body_pos, body_rpy
        Windowed time axis [T], body position [T, 3] and roll, pitch, yaw [T, 3] (rad);
        without ``body_rpy`` the yaw is taken as 0.
    axis
        Forward direction in body coordinates.
    """
    t = np.asarray(t, dtype=float)
    if t.size < 2 or t[-1] <= t[0]:
        return float("nan")
    steps = np.diff(np.asarray(body_pos, dtype=float)[:, :2], axis=0)
    yaw = np.zeros(t.size) if body_rpy is None else np.asarray(body_rpy, dtype=float)[:, 2]
    c, s = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    ax, ay = axis
    along = steps[:, 0] * (c * ax - s * ay) + steps[:, 1] * (s * ax + c * ay)
    return float(along.sum() / (t[-1] - t[0]))


def run_metrics(run: Run, t_start: float | None = None) -> RunMetrics:
    """Flat metrics of one run over its analysis window.

    The compared phases and swing-sequence chains come from the run's topology: each
    second-side leg relative to its first-side partner, each leg relative to its anterior
    neighbour, each side's chain from posterior to anterior.

    Parameters
    ----------
    run
        A loaded run directory with a ``swing`` array.
    t_start
        Window start in s (default: the analysis default).
    """
    summary = summarize(run, t_start=t_start)
    gait = summary.get("gait") or {}
    out = RunMetrics(path=str(run.path), legs=tuple(run.legs), gait_class=gait.get("gait_class", "none"))
    legs = gait.get("legs") or {}
    for leg in run.legs:
        for label, key, unit in _LEG_FIELDS:
            out.add(Metric(f"{leg} {label}", unit), (legs.get(leg) or {}).get(key))
    phases = {**(gait.get("contralateral_phase") or {}), **(gait.get("ipsilateral_phase") or {})}
    topo = run.topology
    pairs = [(b, a) for a, b in topo.contralateral_pairs()] + [(post, ant) for ant, post in topo.ipsilateral_pairs()]
    for leg, ref in pairs:
        out.add(Metric(f"phase {leg}/{ref}", circular=True), phases.get(f"{leg}/{ref}"))
    sequences = gait.get("ipsilateral_sequence") or {}
    for chain in ipsilateral_chains(topo):
        if len(chain) < 3:
            continue
        seq = sequences.get(chain_label(chain)) or {}
        for order in (chain, list(reversed(chain))):
            out.add(Metric(f"sequence {chain_label(order)}"), seq.get(chain_label(order)))
    pos = run.get("body_pos")
    speed = None
    if pos is not None:
        win = analysis_window(run.t, t_start).slice
        rpy = run.get("body_rpy")
        speed = signed_speed(run.t[win], pos[win], None if rpy is None else rpy[win])
    out.add(Metric("net speed", "m/s"), speed)
    body = summary.get("body")
    out.add(Metric("fell"), None if body is None else float(bool(body.get("fell"))))
    return out


def _finite(values: Sequence[float]) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return v[np.isfinite(v)]


def _circular_sd(phases: np.ndarray) -> float:
    r = min(float(np.abs(np.exp(2j * np.pi * phases).mean())), 1.0)
    return float(np.sqrt(max(0.0, -2.0 * np.log(max(r, 1e-300)))) / (2 * np.pi))


def describe(values: Sequence[float], circular: bool = False) -> dict[str, float | int]:
    """Mean, standard deviation and count of the finite values.

    Parameters
    ----------
    values
        One value per run (NaN = not measurable, ignored).
    circular
        Phases in [0, 1): circular mean and circular standard deviation.
    """
    v = _finite(values)
    if v.size == 0:
        return {"mean": float("nan"), "sd": float("nan"), "n": 0}
    if circular:
        return {"mean": circular_mean(v)[0], "sd": _circular_sd(v), "n": int(v.size)}
    return {"mean": float(v.mean()), "sd": float(v.std(ddof=1)) if v.size > 1 else 0.0, "n": int(v.size)}


def _wrap(d: np.ndarray | float) -> np.ndarray:
    return np.mod(np.asarray(d, dtype=float) + 0.5, 1.0) - 0.5


def _resampled_means(v: np.ndarray, rng: np.random.Generator, n: int, circular: bool) -> np.ndarray:
    idx = rng.integers(0, v.size, size=(n, v.size))
    if circular:
        return np.mod(np.angle(np.exp(2j * np.pi * v[idx]).mean(axis=1)) / (2 * np.pi), 1.0)
    return v[idx].mean(axis=1)


def difference(
    a: Sequence[float],
    b: Sequence[float],
    circular: bool = False,
    bootstrap: Bootstrap = DEFAULT_BOOTSTRAP,
    stream: int = 0,
) -> dict[str, float | list[float] | None]:
    """Difference of the means B − A and its percentile-bootstrap interval.

    Parameters
    ----------
    a, b
        One value per run of each side (NaN ignored).
    circular
        Phases: difference of circular means, wrapped to [−0.5, 0.5).
    bootstrap
        Resamples, seed and level; both sides are resampled independently.
    stream
        Index of the metric, so that every metric draws its own reproducible random stream.

    Returns
    -------
    dict
        ``value`` (NaN when a side has no value) and ``ci`` ([low, high], or None when
        neither side has more than one value).
    """
    va, vb = _finite(a), _finite(b)
    if va.size == 0 or vb.size == 0:
        return {"value": float("nan"), "ci": None}
    ma, mb = describe(va, circular)["mean"], describe(vb, circular)["mean"]
    value = float(_wrap(mb - ma)) if circular else float(mb - ma)
    if va.size < 2 and vb.size < 2:
        return {"value": value, "ci": None}
    rng = np.random.default_rng([bootstrap.seed, stream])
    ra = _resampled_means(va, rng, bootstrap.n, circular)
    rb = _resampled_means(vb, rng, bootstrap.n, circular)
    diffs = rb - ra
    if circular:
        diffs = value + _wrap(diffs - value)
    tail = 100.0 * (1.0 - bootstrap.level) / 2.0
    lo, hi = np.percentile(diffs, [tail, 100.0 - tail])
    return {"value": value, "ci": [float(lo), float(hi)]}
