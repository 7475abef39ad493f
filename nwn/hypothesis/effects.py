"""What a hypothesis changes, claim by claim and number by number, with bootstrap intervals.

Each side (base circuit, hypothesis) has, per figure, the figure's own build (its runs as
``nwn figures`` makes them) and one build per replicate (the walking runs again from a random
start posture). A claim is compared by whether it holds on the figure's own runs (``changed``)
and by the share of builds in which it holds; every number a figure measures (the numeric
leaves of its ``measured`` record and of each claim's measured value) gets the difference of
the means, hypothesis − base, with a seeded percentile-bootstrap interval over the builds
(:func:`analysis.compare.difference`). Leaves whose path names a phase are circular (cycles,
differences wrapped to [−0.5, 0.5)).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from analysis.compare import Bootstrap, describe, difference

__all__ = ["SIDES", "claim_effects", "flatten", "is_circular", "metric_effects"]

#: The two sides of a hypothesis test, in the order they are reported.
SIDES = ("base", "hypothesis")
#: Path segments of measured records that are bookkeeping (the analysed span), not results.
_SKIPPED = frozenset({"window"})


def flatten(value: Any, prefix: str = "") -> dict[str, float]:
    """The numeric leaves of a measured record as ``{dotted.path: number}`` (booleans as 0/1, None as NaN).

    Examples
    --------
    >>> flatten({"b30": {"period_mean": 8.3, "gait_class": "tripod", "fell": False}, "n": [1, None]})
    {'b30.period_mean': 8.3, 'b30.fell': 0.0, 'n.0': 1.0, 'n.1': nan}
    """
    out: dict[str, float] = {}
    if isinstance(value, Mapping):
        for key, item in value.items():
            if str(key) in _SKIPPED:
                continue
            out.update(flatten(item, f"{prefix}.{key}" if prefix else str(key)))
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            out.update(flatten(item, f"{prefix}.{i}" if prefix else str(i)))
    elif isinstance(value, bool):
        out[prefix or "value"] = float(value)
    elif isinstance(value, (int, float)):
        out[prefix or "value"] = float(value)
    elif value is None and prefix:
        out[prefix] = math.nan
    return out


def is_circular(path: str) -> bool:
    """A leaf whose path names a phase is a phase (cycles in [0, 1)).

    Examples
    --------
    >>> is_circular("b30.contralateral_phase.FR/FL"), is_circular("b30.period_mean")
    (True, False)
    """
    return any("phase" in part for part in path.split("."))


def _values(builds: Sequence[Mapping[str, float]], path: str) -> list[float]:
    return [b.get(path, math.nan) for b in builds]


def _compare(paths: Iterable[str], base: Sequence[Mapping[str, float]], hyp: Sequence[Mapping[str, float]],
             bootstrap: Bootstrap, stream: int) -> dict[str, dict[str, Any]]:
    """Per path: both sides described and the difference with its interval (a stream per path)."""
    out = {}
    for i, path in enumerate(paths):
        circular = is_circular(path)
        va, vb = _values(base, path), _values(hyp, path)
        out[path] = {"circular": circular, "base": describe(va, circular), "hypothesis": describe(vb, circular),
                     **difference(va, vb, circular, bootstrap, stream=stream + i)}
    return out


def _common(builds: Mapping[str, Sequence[Mapping[str, float]]]) -> list[str]:
    """Paths present in some build of each side, in first-seen order."""
    seen = [dict.fromkeys(p for b in builds[side] for p in b) for side in SIDES]
    return [p for p in seen[0] if p in seen[1]]


def metric_effects(figures: Mapping[str, Mapping[str, Sequence[Mapping[str, Any]]]],
                   bootstrap: Bootstrap) -> list[dict[str, Any]]:
    """One record per (figure, measured number): both sides over their builds and the difference.

    Parameters
    ----------
    figures
        figure id → side → the ``measured`` records of its builds (the figure's own first).
    bootstrap
        Resamples, seed and level of the intervals.
    """
    rows = []
    stream = 0
    for fig_id, sides in figures.items():
        builds = {side: [flatten(m) for m in sides[side]] for side in SIDES}
        paths = _common(builds)
        for path, stats in _compare(paths, builds["base"], builds["hypothesis"], bootstrap, stream).items():
            rows.append({"figure": fig_id, "metric": path, **stats})
        stream += len(paths)
    return rows


def _claim_builds(builds: Sequence[Sequence[Mapping[str, Any]]], text: str) -> list[Mapping[str, Any]]:
    return [c for claims in builds for c in claims if c["claim"] == text]


def _side(found: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    own = found[0] if found else None
    held = sum(bool(c["holds"]) for c in found)
    return {"measured": own["measured"] if own else None, "holds": bool(own["holds"]) if own else None,
            "held_in": held, "n": len(found), "holds_share": held / len(found) if found else None,
            **({"note": own["note"]} if own and own.get("note") else {})}


def claim_effects(figures: Mapping[str, Mapping[str, Sequence[Sequence[Mapping[str, Any]]]]],
                  bootstrap: Bootstrap, seeds: Sequence[int] = ()) -> list[dict[str, Any]]:
    """One record per claim: ``{figure, claim, paper, tolerance, base, hypothesis, changed, difference}``.

    ``base`` and ``hypothesis`` are ``{measured, holds}`` on the figure's own runs, with
    ``held_in`` of ``n`` builds and their share; ``changed`` is True when the claim holds on
    one side and not on the other (on the figure's own runs); ``difference`` maps each numeric
    leaf of the measured value to the difference of the means over the builds with its
    interval; ``replicates`` lists per seed whether the claim held on each side.

    Parameters
    ----------
    figures
        figure id → side → the claim lists (dicts as in figures.json) of its builds, the
        figure's own first, then one per replicate seed.
    bootstrap
        Resamples, seed and level of the intervals.
    seeds
        The replicate seeds, in build order after the figure's own.
    """
    rows = []
    stream = 1 << 20  # streams apart from the metrics'
    for fig_id, sides in figures.items():
        texts = list(dict.fromkeys(c["claim"] for side in SIDES for c in (sides[side][0] if sides[side] else [])))
        for text in texts:
            found = {side: _claim_builds(sides[side], text) for side in SIDES}
            base, hyp = _side(found["base"]), _side(found["hypothesis"])
            leaves = {side: [flatten(c["measured"]) for c in found[side]] for side in SIDES}
            paths = _common(leaves)
            ref = (found["base"] or found["hypothesis"])[0]
            replicates = [{"seed": seed, **{side: bool(found[side][k + 1]["holds"]) if k + 1 < len(found[side])
                                            else None for side in SIDES}} for k, seed in enumerate(seeds)]
            rows.append({
                "figure": fig_id, "claim": text, "paper": ref.get("paper"), "tolerance": ref.get("tolerance"),
                "base": base, "hypothesis": hyp,
                "changed": base["holds"] is not None and hyp["holds"] is not None and base["holds"] != hyp["holds"],
                "difference": _compare(paths, leaves["base"], leaves["hypothesis"], bootstrap, stream),
                **({"replicates": replicates} if replicates and len(found["base"]) > 1 else {}),
            })
            stream += len(paths)
    return rows
