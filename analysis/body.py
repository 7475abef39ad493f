"""Whole-body locomotion metrics: distance, speed, heading and falls.

Computed from ``body_pos`` [T, 3] (m, world frame, z up) and ``body_rpy``
[T, 3] (rad).  Distances are measured in the ground (x, y) plane so that body
bobbing does not count as travel. What counts as a fall is the body's: its
criteria come from the run's manifest (:func:`analysis.robustness.criteria_from_manifest`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .robustness import FallCriteria, detect_fall, height_above_ground

__all__ = ["BodyMetrics", "FallCriteria", "body_metrics", "detect_fall"]


@dataclass(frozen=True)
class BodyMetrics:
    """Body metrics of one window; NaN where the needed array is missing.

    ``fell`` is ``None`` when the run has no fall criteria.
    """

    duration: float
    distance: float
    displacement: float
    mean_speed: float
    net_speed: float
    heading_change: float
    mean_height: float
    fell: bool | None
    fall_time: float | None

    def to_dict(self) -> dict[str, float | bool | None]:
        return asdict(self)


def _rate(amount: float, duration: float) -> float:
    return amount / duration if duration > 0 else float("nan")


def body_metrics(
    t: np.ndarray,
    body_pos: np.ndarray,
    body_rpy: np.ndarray | None = None,
    criteria: FallCriteria | None = None,
    ground_height: np.ndarray | None = None,
) -> BodyMetrics:
    """Travel and posture metrics over the given (already windowed) samples.

    distance: path length in the ground plane; displacement: straight-line
    ground distance first→last sample; mean_speed = distance / duration;
    net_speed = displacement / duration; heading_change: unwrapped yaw change
    (rad, positive = counter-clockwise), so full turns are not lost; mean_height:
    above the ground below the centre of mass (``ground_height``, else z = 0).

    >>> m = body_metrics(np.array([0.0, 1.0, 2.0]), np.array([[0, 0, 0.2], [1, 0, 0.2], [2, 0, 0.05]]),
    ...                  criteria=FallCriteria(min_height=0.08, max_tilt=0.6))
    >>> (m.net_speed, m.fell, m.fall_time)
    (1.0, True, 2.0)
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
    height = height_above_ground(pos, ground_height)
    fall_time = detect_fall(t, height, body_rpy, criteria)
    return BodyMetrics(
        duration=duration,
        distance=distance,
        displacement=displacement,
        mean_speed=_rate(distance, duration),
        net_speed=_rate(displacement, duration),
        heading_change=heading,
        mean_height=float(height.mean()),
        fell=None if criteria is None else fall_time is not None,
        fall_time=fall_time,
    )
