"""Whole-body locomotion metrics: distance, speed, heading and falls.

Computed from ``body_pos`` [T, 3] (m, world frame, z up) and ``body_rpy``
[T, 3] (rad).  Distances are measured in the ground (x, y) plane so that body
bobbing does not count as travel.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["BodyMetrics", "DEFAULT_FALL_CRITERIA", "FallCriteria", "body_metrics", "detect_fall"]


@dataclass(frozen=True)
class FallCriteria:
    """Thresholds of :func:`detect_fall`.

    min_height: body height (m) below which the animal is considered fallen
        (default 0.08 m).
    max_tilt: largest admissible |roll| or |pitch| (rad, default 0.6 rad).
    """

    min_height: float = 0.08
    max_tilt: float = 0.6


DEFAULT_FALL_CRITERIA = FallCriteria()


@dataclass(frozen=True)
class BodyMetrics:
    """Body metrics of one window; NaN where the needed array is missing."""

    duration: float
    distance: float
    displacement: float
    mean_speed: float
    net_speed: float
    heading_change: float
    mean_height: float
    fell: bool
    fall_time: float | None

    def to_dict(self) -> dict[str, float | bool | None]:
        return asdict(self)


def _rate(amount: float, duration: float) -> float:
    return amount / duration if duration > 0 else float("nan")


def detect_fall(
    t: np.ndarray,
    body_pos: np.ndarray | None,
    body_rpy: np.ndarray | None,
    criteria: FallCriteria = DEFAULT_FALL_CRITERIA,
) -> float | None:
    """Time of the first sample violating the fall criteria, or None."""
    bad = np.zeros(t.size, dtype=bool)
    if body_pos is not None:
        bad |= body_pos[:, 2] < criteria.min_height
    if body_rpy is not None:
        bad |= np.abs(body_rpy[:, :2]).max(axis=1) > criteria.max_tilt
    hits = np.flatnonzero(bad)
    return float(t[hits[0]]) if hits.size else None


def body_metrics(
    t: np.ndarray,
    body_pos: np.ndarray,
    body_rpy: np.ndarray | None = None,
    criteria: FallCriteria = DEFAULT_FALL_CRITERIA,
) -> BodyMetrics:
    """Travel and posture metrics over the given (already windowed) samples.

    distance: path length in the ground plane; displacement: straight-line
    ground distance first→last sample; mean_speed = distance / duration;
    net_speed = displacement / duration; heading_change: unwrapped yaw change
    (rad, positive = counter-clockwise), so full turns are not lost.
    """
    t = np.asarray(t, dtype=float)
    pos = np.asarray(body_pos, dtype=float)
    duration = float(t[-1] - t[0])
    steps = np.diff(pos[:, :2], axis=0)
    distance = float(np.hypot(steps[:, 0], steps[:, 1]).sum())
    displacement = float(np.hypot(*(pos[-1, :2] - pos[0, :2])))
    heading = float("nan")
    if body_rpy is not None:
        yaw = np.unwrap(np.asarray(body_rpy, dtype=float)[:, 2])
        heading = float(yaw[-1] - yaw[0])
    fall_time = detect_fall(t, pos, body_rpy, criteria)
    return BodyMetrics(
        duration=duration,
        distance=distance,
        displacement=displacement,
        mean_speed=_rate(distance, duration),
        net_speed=_rate(displacement, duration),
        heading_change=heading,
        mean_height=float(pos[:, 2].mean()),
        fell=fall_time is not None,
        fall_time=fall_time,
    )
