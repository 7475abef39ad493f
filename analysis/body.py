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

    Attributes
    ----------
    min_height : float
        Body height (m) below which the animal counts as fallen (default 0.08 m).
    max_tilt : float
        Largest admissible absolute roll or pitch (rad, default 0.6 rad).
    """

    min_height: float = 0.08
    max_tilt: float = 0.6


DEFAULT_FALL_CRITERIA = FallCriteria()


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
        Mean body height (m).
    fell : bool
        Whether a sample violated the fall criteria.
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
    """Time of the first sample that violates the fall criteria, or None.

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    body_pos : numpy.ndarray, shape (T, 3), optional
        Body position (m); its height is ``body_pos[:, 2]``.
    body_rpy : numpy.ndarray, shape (T, 3), optional
        Roll, pitch, yaw (rad).
    criteria : FallCriteria, optional

    Returns
    -------
    float or None

    Examples
    --------
    >>> import numpy as np
    >>> pos = np.array([[0, 0, 0.12], [0, 0, 0.11], [0, 0, 0.05]])
    >>> detect_fall(np.array([0.0, 0.1, 0.2]), pos, None)
    0.2
    """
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

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
        Sample times (s).
    body_pos : numpy.ndarray, shape (T, 3)
        Body position (m), x forward at the start, z up.
    body_rpy : numpy.ndarray, shape (T, 3), optional
        Roll, pitch, yaw (rad); without it the heading change and the tilt test are NaN / skipped.
    criteria : FallCriteria, optional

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
    >>> t = np.linspace(0, 2, 3)
    >>> m = body_metrics(t, np.array([[0, 0, 0.1], [0.1, 0, 0.1], [0.2, 0, 0.1]]))
    >>> round(m.distance, 6), round(m.net_speed, 6), m.fell
    (0.2, 0.1, False)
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
