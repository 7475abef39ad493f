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
    """Travel and posture of the body over one window; NaN where the needed array is missing.

    Attributes
    ----------
    duration : float
        Window length (s).
    distance : float
        Path length in the ground plane (m).
    displacement : float
        Straight-line ground distance from the first to the last sample (m).
    mean_speed, net_speed : float
        ``distance / duration`` and ``displacement / duration`` (m/s).
    heading_change : float
        Unwrapped yaw change (rad, positive counter-clockwise), so full turns are not lost.
    mean_height : float
        Mean height above the ground below the centre of mass (m).
    fell : bool or None
        Whether a sample violated the fall criteria (``None``: the run has no criteria).
    fall_time : float or None
        Time (s) of the first such sample.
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
        """The metrics as a plain dict (for ``summary.json``)."""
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

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    body_pos : numpy.ndarray, shape (T, 3)
        Body position (m), x forward at the start, z up.
    body_rpy : numpy.ndarray, shape (T, 3), optional
        Roll, pitch, yaw (rad); without it the heading change and the tilt test are NaN / skipped.
    criteria : FallCriteria, optional
        What counts as a fall (the body's, from the run's manifest); ``None``: no fall test.
    ground_height : numpy.ndarray, shape (T,), optional
        Height of the ground below the centre of mass (m; default the plane z = 0).

    Returns
    -------
    BodyMetrics

    Notes
    -----
    Assumed, not checked: the samples are equally spaced and the body's frame at the start of the
    window is the reference for "forward"; ``net_speed`` has no sign (backward walking is positive
    too).

    Examples
    --------
    >>> import numpy as np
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
