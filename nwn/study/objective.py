"""A search objective from its terms: metrics against targets or bounds, and figure claims; minimised.

Every term costs a number ≥ 0 (0: satisfied), times its weight; the objective is their sum.
A metric that cannot be measured (a leg that never steps) costs ``missing`` (per weight), so a
setting that breaks the measurement is never mistaken for one that meets its target.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from nwn.errors import UsageError
from nwn_dsl.errors import Location

from .document import StudyDocument, Term

__all__ = ["objective", "term_cost"]

_HERE = Location("nwn search")


def _distance(value: float, target: float, circular: bool) -> float:
    d = value - target
    return abs((d + 0.5) % 1.0 - 0.5) if circular else abs(d)


def _circular(study: StudyDocument, output: str) -> bool:
    return study.metrics[output.split("@")[0]].circular


def _claims(term: Term, claims: Mapping[str, Sequence[Mapping[str, Any]]]) -> list[Mapping[str, Any]]:
    found = [c for c in claims.get(term.run or "", []) if term.claim in c["claim"]]
    if not found:
        texts = "; ".join(c["claim"] for c in claims.get(term.run or "", []))
        raise UsageError(f"search term '{term.label}': no claim of run {term.run} contains that text; its claims: "
                         f"{texts or 'none'}", _HERE)
    return found


def term_cost(term: Term, study: StudyDocument, outputs: Mapping[str, float],
              claims: Mapping[str, Sequence[Mapping[str, Any]]], missing: float) -> float:
    """The cost of one term (before its weight).

    Examples
    --------
    >>> from nwn.study.document import Metric, ParameterRange, RunCondition, StudyDocument, Term
    >>> study = StudyDocument(nwn_study=1, study="s", description="", runs={"r": RunCondition()},
    ...                       parameters={"a": ParameterRange(low=0, high=1)},
    ...                       metrics={"p": Metric(run="r", path="x", circular=True)})
    >>> term_cost(Term(metric="p", target=0.5), study, {"p": 0.9}, {}, 1.0)
    0.4
    >>> term_cost(Term(metric="p", target=0.05), study, {"p": 0.95}, {}, 1.0)  # across the wrap
    0.1
    """
    if term.claim is not None:
        found = _claims(term, claims)
        return sum(not c["holds"] for c in found) / len(found)
    value = outputs.get(term.metric, math.nan)
    if not math.isfinite(value):
        return missing
    if term.target is not None:
        return round(_distance(value, term.target, _circular(study, term.metric)), 12)
    if term.at_most is not None:
        return max(0.0, value - term.at_most)
    if term.at_least is not None:
        return max(0.0, term.at_least - value)
    others = [outputs.get(name, math.nan) for name in term.below]
    if not all(math.isfinite(v) for v in others):
        return missing
    return max(0.0, value - min(others) + term.margin)


def objective(study: StudyDocument, outputs: Mapping[str, float],
              claims: Mapping[str, Sequence[Mapping[str, Any]]]) -> tuple[float, list[dict[str, Any]]]:
    """The objective (the weighted sum of the terms' costs) and each term's cost.

    Parameters
    ----------
    study : StudyDocument
        A study with a ``search:`` block.
    outputs : mapping of str to float
        A sample's metric outputs (NaN or absent: not measured).
    claims : mapping of str to sequence of mapping
        Figure run → its checked claims (each with ``claim`` and ``holds``).

    Returns
    -------
    (float, list of dict)
        The objective, and per term its ``term`` label, ``weight`` and ``cost``.

    Raises
    ------
    UsageError
        A claim term whose text is in none of its run's claims.

    Examples
    --------
    >>> from nwn.study.document import Metric, ParameterRange, RunCondition, SearchSettings, StudyDocument, Term
    >>> study = StudyDocument(nwn_study=1, study="s", description="", runs={"r": RunCondition()},
    ...                       parameters={"a": ParameterRange(low=0, high=1)},
    ...                       metrics={"p": Metric(run="r", path="x"), "q": Metric(run="r", path="y")},
    ...                       search=SearchSettings(trials=8, objective=[Term(metric="p", target=5),
    ...                                                                  Term(metric="q", at_most=1, weight=2)]))
    >>> objective(study, {"p": 5.5, "q": 1.25}, {})[0]
    1.0
    >>> objective(study, {"p": 5.0}, {})[0]  # q not measured: it costs ``missing``
    2.0
    """
    assert study.search is not None
    parts = []
    for term in study.search.objective:
        cost = term_cost(term, study, outputs, claims, study.search.missing)
        parts.append({"term": term.label, "weight": term.weight, "cost": cost})
    return sum(p["weight"] * p["cost"] for p in parts), parts
