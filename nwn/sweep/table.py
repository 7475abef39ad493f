"""The results table of ``nwn sweep``: one row per run, read from the runs' summary.json.

The columns are the quantities of a Fig-8-style motor-burst comparison: per-leg burst period
and phase relative to the reference leg, the contralateral phases per segment and two pattern
flags (all legs in phase; ipsilateral in phase with contralateral anti-phase). Everything comes
from the summary that ``nwn analyze`` writes, so a row can always be recomputed from its run.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from analysis.deafferented import DEFAULT_IN_PHASE_TOLERANCE
from analysis.events import circular_distance

__all__ = [
    "ANTI_PHASE", "LOCKED_CONCENTRATION", "LOCKED_PERIOD_SPREAD", "SHOWN_DIGITS", "columns", "markdown",
    "pattern_flags", "period_spread", "phase_lock", "summary_row", "walking_row", "write_csv",
]

#: Phase of anti-phase coupling (fraction of a cycle).
ANTI_PHASE = 0.5
#: Smallest phase concentration (mean resultant length, 0..1) of every leg relative to the
#: reference for the run to count as phase-locked; a drifting pair has a low concentration.
LOCKED_CONCENTRATION = 0.9
#: Largest spread of the legs' burst periods, relative to their mean, for phase-locked legs; it
#: catches slow drifts that the concentration over a few cycles misses.
LOCKED_PERIOD_SPREAD = 0.001
#: Digits of the floats in the printed and markdown tables (the CSV keeps full precision).
SHOWN_DIGITS = 3


def _dig(data: Any, path: str) -> Any:
    """``data`` at the dotted ``path`` (``deafferented.legs.FL.phase``), None where absent."""
    for key in path.split("."):
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data


def _near(phase: float | None, target: float, tolerance: float) -> bool:
    return phase is not None and math.isfinite(phase) and circular_distance(phase, target) <= tolerance


def period_spread(deaff: dict[str, Any]) -> float | None:
    """(max − min) / mean of the legs' phase-channel burst periods.

    Parameters
    ----------
    deaff : dict
        The ``deafferented`` section of a summary.

    Returns
    -------
    float or None
        None if any leg has no period.
    """
    channel = deaff.get("phase_channel", "depressor")
    periods = [_dig(leg, f"{channel}.period_mean") for leg in (deaff.get("legs") or {}).values()]
    if not periods or any(p is None for p in periods):
        return None
    mean = sum(periods) / len(periods)
    return (max(periods) - min(periods)) / mean if mean > 0 else None


def phase_lock(deaff: dict[str, Any]) -> float | None:
    """The smallest phase concentration of any leg relative to the reference.

    Parameters
    ----------
    deaff : dict
        The ``deafferented`` section of a summary.

    Returns
    -------
    float or None
        None without bursts.
    """
    values = [leg.get("phase_concentration") for leg in (deaff.get("legs") or {}).values()]
    return None if not values or any(v is None for v in values) else float(min(values))


def pattern_flags(deaff: dict[str, Any], tolerance: float = DEFAULT_IN_PHASE_TOLERANCE) -> dict[str, bool]:
    """``all_in_phase`` and ``ipsi_in_contra_anti`` (the paper's Fig 8D pattern) of one summary.

    Both need every leg phase-locked to the reference (phase concentration and equal periods):
    a drifting pair passes through every phase, so its mean phase can fall anywhere.

    Parameters
    ----------
    deaff : dict
        The ``deafferented`` section of a summary.
    tolerance : float, optional
        Phase tolerance (cycles).

    Returns
    -------
    dict of str to bool
    """
    lock = phase_lock(deaff)
    spread = period_spread(deaff)
    locked = lock is not None and lock >= LOCKED_CONCENTRATION and spread is not None \
        and spread <= LOCKED_PERIOD_SPREAD
    silent = bool(deaff.get("legs_without_bursts")) or not locked
    ipsi_phases = list((deaff.get("ipsilateral_phase") or {}).values())
    ipsi = bool(ipsi_phases) and all(_near(p, 0.0, tolerance) for p in ipsi_phases)
    contra_phases = list((deaff.get("contralateral_phase") or {}).values())
    contra = bool(contra_phases) and all(_near(p, ANTI_PHASE, tolerance) for p in contra_phases)
    return {"all_in_phase": locked and bool(deaff.get("all_in_phase")),
            "ipsi_in_contra_anti": not silent and ipsi and contra}


def _mean(values: list) -> float | None:
    finite = [float(v) for v in values if isinstance(v, (int, float)) and math.isfinite(v)]
    return sum(finite) / len(finite) if finite else None


def walking_row(summary: dict[str, Any]) -> dict[str, Any]:
    """Gait class, mean step period and duty factor over the legs, net speed and fall of a walk.

    Parameters
    ----------
    summary : dict

    Returns
    -------
    dict
        ``gait``, ``period``, ``duty``, ``net_speed``, ``fell`` (None where not measured).

    Examples
    --------
    >>> import json
    >>> row = walking_row(json.load(open("tests/data/walk_small/summary.json")))
    >>> sorted(row), row["fell"]
    (['duty', 'fell', 'gait', 'net_speed', 'period'], False)
    """
    gait = summary.get("gait") or {}
    body = summary.get("body") or {}
    legs = (gait.get("legs") or {}).values()
    return {"gait": gait.get("gait_class"), "period": _mean([leg.get("period_mean") for leg in legs]),
            "duty": _mean([leg.get("duty_factor") for leg in legs]), "net_speed": body.get("net_speed"),
            "fell": body.get("fell")}


def summary_row(summary: dict[str, Any], metrics: Sequence[str] = (),
                tolerance: float = DEFAULT_IN_PHASE_TOLERANCE) -> dict[str, Any]:
    """The table columns of one run's summary (without the swept parameter values).

    A walk gets :func:`walking_row`; a deafferented run the per-leg burst periods and phases.

    Parameters
    ----------
    summary : dict
    metrics : sequence of str, optional
        Dotted summary paths added as columns (``--metric``).
    tolerance : float, optional

    Returns
    -------
    dict
    """
    if summary.get("kind") == "walking":
        return {**walking_row(summary), **{path: _dig(summary, path) for path in metrics}}
    deaff = summary.get("deafferented") or {}
    legs = deaff.get("legs") or {}
    channel = deaff.get("phase_channel", "depressor")
    row: dict[str, Any] = {}
    for name, leg in legs.items():
        row[f"T_{name}"] = _dig(leg, f"{channel}.period_mean")
    for name, leg in legs.items():
        row[f"phase_{name}"] = leg.get("phase")
    for pair, value in (deaff.get("contralateral_phase") or {}).items():
        row[f"contra_{pair.replace('/', '_')}"] = value
    row["phase_lock"] = phase_lock(deaff)
    row["period_spread"] = period_spread(deaff)
    row.update(pattern_flags(deaff, tolerance))
    row["silent_legs"] = " ".join(deaff.get("legs_without_bursts") or []) or "-"
    for path in metrics:
        row[path] = _dig(summary, path)
    return row


def _shown(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return "nan" if not math.isfinite(value) else f"{value:.{SHOWN_DIGITS}f}"
    return str(value)


def columns(rows: Sequence[dict[str, Any]]) -> list[str]:
    """All column names of ``rows`` in first-seen order.

    Parameters
    ----------
    rows : sequence of dict

    Returns
    -------
    list of str

    Examples
    --------
    >>> columns([{"a": 1}, {"b": 2, "a": 3}])
    ['a', 'b']
    """
    return list(dict.fromkeys(key for row in rows for key in row))


def markdown(rows: Sequence[dict[str, Any]]) -> str:
    """A GitHub markdown table of ``rows`` (missing values as ``-``).

    Parameters
    ----------
    rows : sequence of dict

    Returns
    -------
    str

    Examples
    --------
    >>> print(markdown([{"a": 1, "b": None}]), end="")
    | a | b |
    |---|---|
    | 1 | - |
    """
    cols = columns(rows)
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    lines += ["| " + " | ".join(_shown(row.get(c)) for c in cols) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def write_csv(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """``rows`` as CSV: full precision, empty cells for missing values.

    Parameters
    ----------
    rows : sequence of dict
    path : pathlib.Path
    """
    cols = columns(rows)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=cols)
        writer.writeheader()
        for row in rows:
            writer.writerow({c: ("" if row.get(c) is None else row.get(c)) for c in cols})
