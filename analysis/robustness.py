"""How well a run withstood its world: falls, stumbles, slips, body height and attitude, progress.

Everything is measured over the whole run (a fall before the analysis window still counts) and
against the body's own criteria, which the manifest carries (``body.robustness``, from the body
description): what counts as a fall, a stumble and a slip is the body's, not this module's.

* **Fall**: the centre of mass lower than ``fall.min_height`` above the ground below it (the
  trace's ``ground_height`` where the scene recorded it, else the plane z = 0), or roll or pitch
  beyond ``fall.max_tilt``. The first such sample is the fall's time.
* **Stumble**: a *missed step*, a swing after which the foot touches nothing for
  ``stumble.touchdown_within`` s, or a *hit*, a ground contact that begins inside the
  ``stumble.swing_window`` fractions of a swing (contacts near lift-off and touch-down are normal).
* **Slip**: a foot that slides more than ``slip.distance`` in the ground plane during one
  uninterrupted stance contact (foot positions from :mod:`analysis.kinematics`; the drag of a
  foot lifting off at the start of its swing is not a slip).
* **Distance made good**: the net displacement along the body's initial heading.

Amputated legs are left out of stumbles and slips: they have no foot.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .events import all_intervals, complete_intervals
from .kinematics import foot_positions
from .manifest import (
    FallCriteria,
    KinematicsRecord,
    Manifest,
    PushRecord,
    RobustnessCriteria,
    SlipCriteria,
    StumbleCriteria,
)

__all__ = ["FallCriteria", "RobustnessCriteria", "StumbleCriteria", "SlipCriteria", "criteria_from_manifest",
           "detect_fall", "robustness_metrics", "slips", "stumbles"]


def criteria_from_manifest(manifest: Manifest) -> RobustnessCriteria:
    """The body's robustness criteria, as the run's manifest records them (parts may be ``None``).

    Parameters
    ----------
    manifest : Manifest

    Returns
    -------
    RobustnessCriteria
    """
    return manifest.body.robustness


def height_above_ground(body_pos: np.ndarray, ground_height: np.ndarray | None) -> np.ndarray:
    """The centre of mass's height above the ground below it (m)."""
    z = np.asarray(body_pos, dtype=float)[:, 2]
    return z if ground_height is None else z - np.asarray(ground_height, dtype=float).reshape(z.shape)


def detect_fall(t: np.ndarray, height: np.ndarray | None, body_rpy: np.ndarray | None,
                criteria: FallCriteria | None) -> float | None:
    """Time of the first sample that violates ``criteria`` (``None``: no fall, or no criteria).

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    height : numpy.ndarray, shape (T,), optional
        Above the ground (m).
    body_rpy : numpy.ndarray, shape (T, 3), optional
    criteria : FallCriteria or None

    Returns
    -------
    float or None

    Examples
    --------
    >>> import numpy as np
    >>> detect_fall(np.array([0.0, 0.1]), np.array([0.2, 0.05]), None, FallCriteria(min_height=0.08, max_tilt=0.6))
    0.1
    """
    if criteria is None:
        return None
    bad = np.zeros(np.asarray(t).size, dtype=bool)
    if height is not None:
        bad |= np.asarray(height) < criteria.min_height
    if body_rpy is not None:
        bad |= np.abs(np.asarray(body_rpy)[:, :2]).max(axis=1) > criteria.max_tilt
    hits = np.flatnonzero(bad)
    return float(t[hits[0]]) if hits.size else None


def stumbles(t: np.ndarray, swing: np.ndarray, contact: np.ndarray, legs: Sequence[str],
             criteria: StumbleCriteria, skip: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Stumble events ``{"leg", "t", "kind"}`` (``missed_step`` or ``hit``), by time.

    A swing is a complete swing interval; ``t`` is its end for a missed step and the contact's
    start for a hit. A swing still running at the end of the trace is not judged.

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    swing, contact : numpy.ndarray of bool, shape (T, legs)
    legs : sequence of str
    criteria : StumbleCriteria
    skip : sequence of str, optional
        Legs not judged (amputated).

    Returns
    -------
    list of dict
    """
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    window = max(int(round(criteria.touchdown_within / dt)), 1) if dt > 0 else 1
    low, high = criteria.swing_window
    events: list[dict[str, Any]] = []
    for li, leg in enumerate(legs):
        if leg in skip:
            continue
        touching = np.asarray(contact[:, li], dtype=bool)
        starts, ends = complete_intervals(np.asarray(swing[:, li], dtype=bool))
        for begin, end in zip(starts, ends, strict=True):
            if end + window <= t.size and not touching[end:end + window].any():
                events.append({"leg": leg, "t": float(t[end]), "kind": "missed_step"})
            span = end - begin
            inner = touching[begin:end]
            onsets = np.flatnonzero(inner[1:] & ~inner[:-1]) + 1
            hit = onsets[(onsets >= low * span) & (onsets <= high * span)]
            if hit.size:
                events.append({"leg": leg, "t": float(t[begin + hit[0]]), "kind": "hit"})
    return sorted(events, key=lambda e: (e["t"], e["leg"]))


def slips(t: np.ndarray, contact: np.ndarray, feet: np.ndarray, legs: Sequence[str],
          criteria: SlipCriteria) -> tuple[list[dict[str, Any]], dict[str, float]]:
    """Slip events ``{"leg", "t", "slide"}`` (contact start, largest ground-plane distance from
    the foot's first contact point, m) and each leg's largest slide in any contact.

    ``contact`` [T, legs] is the contact to judge (the summary passes stance contact: in
    contact and not in swing).

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    contact : numpy.ndarray of bool, shape (T, legs)
    feet : numpy.ndarray, shape (T, legs, 3)
        Foot positions (:func:`analysis.kinematics.foot_positions`).
    legs : sequence of str
    criteria : SlipCriteria

    Returns
    -------
    (list of dict, dict of str to float)
    """
    events: list[dict[str, Any]] = []
    largest: dict[str, float] = {}
    for li, leg in enumerate(legs):
        foot = feet[:, li, :2]
        if not np.all(np.isfinite(foot)):
            continue
        starts, ends = all_intervals(np.asarray(contact[:, li], dtype=bool))
        worst = 0.0
        for begin, end in zip(starts, ends, strict=True):
            slide = float(np.hypot(*(foot[begin:end] - foot[begin]).T).max())
            worst = max(worst, slide)
            if slide > criteria.distance:
                events.append({"leg": leg, "t": float(t[begin]), "slide": slide})
        largest[leg] = worst
    return sorted(events, key=lambda e: (e["t"], e["leg"])), largest


def _range(values: np.ndarray) -> dict[str, float]:
    return {"min": float(np.min(values)), "max": float(np.max(values))}


def _counted(events: list[dict[str, Any]], legs: Sequence[str]) -> dict[str, int]:
    return {leg: sum(1 for e in events if e["leg"] == leg) for leg in legs}


def robustness_metrics(t: np.ndarray, *, body_pos: np.ndarray, body_rpy: np.ndarray | None, legs: Sequence[str],
                       criteria: RobustnessCriteria, swing: np.ndarray | None = None,
                       contact: np.ndarray | None = None, joint_pos: np.ndarray | None = None,
                       ground_height: np.ndarray | None = None, chains: KinematicsRecord | None = None,
                       amputated: Sequence[str] = (), push: PushRecord | None = None) -> dict[str, Any]:
    """The robustness section of a run's summary (whole run; JSON-ready values, rad and m).

    ``push`` (the manifest's) adds whether the body fell after it and when. Metrics whose inputs
    or criteria are missing are ``None``.

    Parameters
    ----------
    t : numpy.ndarray, shape (T,)
    body_pos, body_rpy : numpy.ndarray, shape (T, 3)
    legs : sequence of str
    criteria : RobustnessCriteria
    swing, contact : numpy.ndarray of bool, shape (T, legs), optional
    joint_pos : numpy.ndarray, shape (T, legs, joints), optional
    ground_height : numpy.ndarray, shape (T,), optional
    chains : KinematicsRecord, optional
    amputated : sequence of str, optional
    push : PushRecord, optional

    Returns
    -------
    dict
    """
    t = np.asarray(t, dtype=float)
    pos = np.asarray(body_pos, dtype=float)
    height = height_above_ground(pos, ground_height)
    fall_time = detect_fall(t, height, body_rpy, criteria.fall)
    yaw0 = float(body_rpy[0, 2]) if body_rpy is not None else 0.0
    heading = np.array([np.cos(yaw0), np.sin(yaw0)])
    out: dict[str, Any] = {
        "criteria": criteria.model_dump(exclude={"source"}),
        "fell": None if criteria.fall is None else fall_time is not None,
        "fall_time": fall_time,
        "height": {**_range(height), "mean": float(height.mean())},
        "roll": _range(body_rpy[:, 0]) if body_rpy is not None else None,
        "pitch": _range(body_rpy[:, 1]) if body_rpy is not None else None,
        "distance_made_good": float((pos[-1, :2] - pos[0, :2]) @ heading),
        "amputated_legs": [leg for leg in legs if leg in amputated],
        "stumbles": None,
        "slips": None,
    }
    feet_legs = [leg for leg in legs if leg not in amputated]
    if criteria.stumble is not None and swing is not None and contact is not None:
        events = stumbles(t, swing, contact, legs, criteria.stumble, skip=amputated)
        out["stumbles"] = {"count": len(events), "missed_steps": sum(e["kind"] == "missed_step" for e in events),
                           "hits": sum(e["kind"] == "hit" for e in events), "per_leg": _counted(events, feet_legs),
                           "events": events}
    if criteria.slip is not None and contact is not None and joint_pos is not None and chains and body_rpy is not None:
        feet = foot_positions(chains, legs, joint_pos, pos, body_rpy)
        stance = np.asarray(contact, dtype=bool) & (~np.asarray(swing, dtype=bool) if swing is not None else True)
        events, largest = slips(t, stance, feet, legs, criteria.slip)
        out["slips"] = {"count": len(events), "per_leg": _counted(events, feet_legs), "largest_slide": largest,
                        "events": events}
    if push is not None:
        after = fall_time is not None and fall_time >= push.at
        out["push"] = {"at": push.at, "duration": push.duration,
                       "fell_before": fall_time is not None and fall_time < push.at, "fell_after": after,
                       "fall_delay": fall_time - push.at if after else None,
                       "survived": fall_time is None and t[-1] >= push.at + push.duration}
    return out
