"""The study file of ``nwn sensitivity`` and ``nwn search``: runs, parameters with ranges, metrics, the method.

A study is data (YAML, validated like every file nwn reads, every problem with ``file:line:col``)::

    nwn_study: 1
    study: gait_sensitivity
    description: ...
    circuit: ../hexapod.yaml            # relative to this file; default: the packaged circuit
    runs:                               # what every sample runs
      walk: {velocity: [30, 15], duration: 60, t_start: 20}
      fig8: {figure: fig8, overlays: [../hypotheses/knebel_symmetry_break.yaml]}
    parameters:                         # global, or per leg NAME[LEG,...]
      R1a: {low: 0.5, high: 2}
      pep[FL,FR,ML,MR,HL,HR]: {low: 4, high: 8}
    metrics:                            # a path into each run's summary.json (or a figure's measured numbers)
      period: {run: walk, path: gait.legs.FL.period_mean}
    sensitivity: {method: morris, trajectories: 4}     # nwn sensitivity
    search: {trials: 40, objective: [{metric: period, target: 5}]}   # nwn search

A run with several velocities is evaluated at each: its metrics become ``NAME@V`` (one per
velocity). A ``figure:`` run is that figure's runs of ``figures.yaml`` (with ``overlays`` on
top, settings pinned as for a hypothesis); its metrics are paths into the figure's measured
numbers and search terms may name its claims.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from nwn_dsl.errors import Problem, ProblemList

__all__ = ["Metric", "ParameterRange", "RunCondition", "SearchSettings", "SensitivityMethod", "StudyDocument",
           "Term", "load_study", "parameter_label"]

_LABEL = re.compile(r"^(?P<name>[A-Za-z_][\w.]*)(?:\[(?P<legs>[A-Za-z_]\w*(?:\s*,\s*[A-Za-z_]\w*)*)\])?$")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def parameter_label(label: str) -> tuple[str, tuple[str, ...]]:
    """``"R1a"`` → ``("R1a", ())``; ``"pep[FL, HR]"`` → ``("pep", ("FL", "HR"))``; ValueError otherwise.

    Examples
    --------
    >>> parameter_label("pep[FL, HR]")
    ('pep', ('FL', 'HR'))
    """
    m = _LABEL.match(label.strip())
    if not m:
        raise ValueError(f"a parameter is NAME or NAME[LEG,...], got '{label}'")
    legs = tuple(leg.strip() for leg in (m["legs"] or "").split(",") if leg.strip())
    if len(set(legs)) != len(legs):
        raise ValueError(f"'{label}' names a leg twice")
    return m["name"], legs


class ParameterRange(_Strict):
    """A parameter's range: ``{low, high}`` (``log: true`` samples it on a log scale).

    Attributes
    ----------
    low, high : float
        The bounds; ``low < high``.
    log : bool
        Sample on a log scale (then ``low > 0``).

    Raises
    ------
    pydantic.ValidationError
        Bounds out of order, or a log range that reaches 0.

    Examples
    --------
    >>> ParameterRange(low=0.5, high=2)
    ParameterRange(low=0.5, high=2.0, log=False)
    """

    low: float
    high: float
    log: bool = False

    @model_validator(mode="after")
    def _ordered(self) -> ParameterRange:
        if not self.low < self.high:
            raise ValueError(f"low must be below high, got {self.low:g} .. {self.high:g}")
        if self.log and self.low <= 0:
            raise ValueError("a log range needs low > 0")
        return self


class RunCondition(_Strict):
    """What every sample runs: an experiment (or the base circuit) with its settings, or a figure's runs.

    Attributes
    ----------
    figure : str or None
        A figure of ``figures.yaml``: its runs, with their own settings (then only ``overlays``
        may be given besides).
    experiment : str or None
        ``<circuit dir>/experiments/NAME.yaml``.
    overlays : list of str
        Overlay files (relative to the study file), applied after the experiment.
    velocity : float, str, list of float or None
        A value, a ``T:V,...`` step schedule, or several values (an axis: each is run).
    duration, t_start : float or None
        Simulated seconds and the analysis window start (default: the run blocks).
    body, posture : str or None
    seed : int
    set : dict of str to float
        Global parameters set for every sample.

    Raises
    ------
    pydantic.ValidationError
        Settings beside ``figure``, an empty or repeating velocity list.

    Examples
    --------
    >>> RunCondition(velocity=[30, 15]).velocities, RunCondition(velocity=[30]).fixed_velocity
    ((30.0, 15.0), 30.0)
    """

    figure: str | None = None
    experiment: str | None = None
    overlays: list[str] = Field(default_factory=list)
    velocity: float | str | list[float] | None = None
    duration: float | None = Field(default=None, gt=0)
    t_start: float | None = Field(default=None, ge=0)
    body: str | None = None
    posture: str | None = None
    seed: int = Field(default=0, ge=0)
    set: dict[str, float] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _figure_alone(self) -> RunCondition:
        if self.figure is not None:
            given = [k for k in ("experiment", "velocity", "duration", "t_start", "body", "posture")
                     if getattr(self, k) is not None] + (["set"] if self.set else [])
            if given:
                raise ValueError(f"a figure's runs come from figures.yaml; drop {', '.join(given)} "
                                 "(overlays may be added)")
        if isinstance(self.velocity, list):
            if not self.velocity:
                raise ValueError("velocity: an empty list")
            if len(set(self.velocity)) != len(self.velocity):
                raise ValueError("velocity: a value repeats")
        return self

    @property
    def velocities(self) -> tuple[float, ...] | None:
        """The velocity axis (several values), else None."""
        if isinstance(self.velocity, list) and len(self.velocity) > 1:
            return tuple(float(v) for v in self.velocity)
        return None

    @property
    def fixed_velocity(self) -> float | str | None:
        """The one velocity (or step schedule) of every run, when it is not an axis."""
        if isinstance(self.velocity, list):
            return float(self.velocity[0]) if len(self.velocity) == 1 else None
        return self.velocity


class Metric(_Strict):
    """One number per run: ``path`` into its summary.json (a figure run: into the figure's measured numbers).

    ``circular`` wraps a phase into ``[center − 0.5, center + 0.5)``; ``equals`` makes an
    indicator (1 when the value equals it, else 0), e.g. a gait class.

    Attributes
    ----------
    run : str
        The study's run it is measured on.
    path : str or list of str or int
        Dotted keys (``gait.legs.FL.period_mean``), or the keys as a list.
    circular : bool
    center : float
        The centre of the circular range.
    equals : str, float, bool or None

    Examples
    --------
    >>> Metric(run="walk", path="gait.legs.FL.period_mean").keys
    ['gait', 'legs', 'FL', 'period_mean']
    """

    run: str
    path: str | list[str | int]
    circular: bool = False
    center: float = 0.5
    equals: str | float | bool | None = None

    @field_validator("path")
    @classmethod
    def _not_empty(cls, value: str | list) -> str | list:
        if not value:
            raise ValueError("an empty path")
        return value

    @property
    def keys(self) -> list[str]:
        """The path as keys (a dotted string is split at the dots)."""
        return [str(k) for k in self.path] if isinstance(self.path, list) else self.path.split(".")


class SensitivityMethod(_Strict):
    """The sensitivity design: ``morris`` (r ``trajectories`` on a grid of ``levels``) or ``sobol`` (N ``samples``).

    Attributes
    ----------
    method : {"morris", "sobol"}
    trajectories : int
        Morris: the number of trajectories r (at least 2).
    levels : int
        Morris: the grid levels (even, at least 2).
    samples : int
        Sobol: the base sample size N (at least 2).
    seed : int
        Seed of the design and of the bootstrap.
    resamples : int
        Bootstrap resamples of the confidence intervals (at least 100).
    level : float
        Confidence level of the intervals, in (0, 1).

    Raises
    ------
    pydantic.ValidationError
        An odd number of Morris levels, or a value out of its range.
    """

    method: Literal["morris", "sobol"]
    trajectories: int = Field(default=4, ge=2)
    levels: int = Field(default=4, ge=2)
    samples: int = Field(default=16, ge=2)
    seed: int = Field(default=0, ge=0)
    resamples: int = Field(default=1000, ge=100)
    level: float = Field(default=0.95, gt=0, lt=1)

    @model_validator(mode="after")
    def _levels(self) -> SensitivityMethod:
        if self.method == "morris" and self.levels % 2:
            raise ValueError(f"morris levels must be even, got {self.levels}")
        return self


class Term(_Strict):
    """One part of a search objective (minimised): a metric against a target or bound, or a claim.

    ``target`` costs the distance (circular for a circular metric); ``at_most`` / ``at_least``
    the excess beyond the bound; ``below`` the amount by which the metric fails to stay under
    every listed metric by ``margin``; ``claim`` (a text of one of the ``run`` figure's claims,
    or part of several) the share of those claims that fail. Each is multiplied by ``weight``.

    Attributes
    ----------
    metric : str or None
        A metric output (``NAME`` or ``NAME@V``).
    claim : str or None
        Text contained in claims of the figure run ``run``.
    run : str or None
        The figure run of a claim term.
    target, at_most, at_least : float or None
        The metric's target or bound (exactly one of them, or ``below``, for a metric term).
    below : list of str
        Metric outputs the metric must stay under.
    margin : float
        How far under them (≥ 0).
    weight : float
        Multiplies the cost (> 0).

    Raises
    ------
    pydantic.ValidationError
        Neither or both of metric and claim, not exactly one bound for a metric term, a claim
        term without ``run`` or with a bound.

    Examples
    --------
    >>> Term(metric="period", target=5).label, Term(claim="in phase", run="fig8").label
    ('period target 5', 'claim fig8: in phase')
    """

    metric: str | None = None
    claim: str | None = None
    run: str | None = None
    target: float | None = None
    at_most: float | None = None
    at_least: float | None = None
    below: list[str] = Field(default_factory=list)
    margin: float = Field(default=0.0, ge=0)
    weight: float = Field(default=1.0, gt=0)

    @model_validator(mode="after")
    def _one_kind(self) -> Term:
        if (self.metric is None) == (self.claim is None):
            raise ValueError("a term names either a metric or a claim")
        bounds = [k for k in ("target", "at_most", "at_least") if getattr(self, k) is not None] + \
            (["below"] if self.below else [])
        if self.metric is not None and len(bounds) != 1:
            raise ValueError("a metric term has exactly one of target, at_most, at_least, below"
                             + (f" (got {', '.join(bounds)})" if bounds else ""))
        if self.claim is not None and (bounds or self.run is None):
            raise ValueError("a claim term names the figure run it belongs to (run:) and no target or bound")
        return self

    @property
    def label(self) -> str:
        if self.claim is not None:
            return f"claim {self.run}: {self.claim}"
        bound = next(f"{k} {getattr(self, k):g}" for k in ("target", "at_most", "at_least")
                     if getattr(self, k) is not None) if not self.below else f"below {', '.join(self.below)}"
        return f"{self.metric} {bound}"


class SearchSettings(_Strict):
    """The search: a trial budget, trials per batch, the sampler and the objective's terms.

    Attributes
    ----------
    trials : int
        The trial budget (every trial of the study counts).
    batch : int
        Trials asked for, and evaluated, at once.
    seed : int
        The sampler's seed.
    sampler : {"tpe", "random"}
    missing : float
        The cost of a term whose metric cannot be measured.
    objective : list of Term
        At least one; the objective is the weighted sum of their costs.
    """

    trials: int = Field(ge=1)
    batch: int = Field(default=4, ge=1)
    seed: int = Field(default=0, ge=0)
    sampler: Literal["tpe", "random"] = "tpe"
    missing: float = Field(default=1.0, ge=0)
    objective: list[Term] = Field(min_length=1)


class StudyDocument(_Strict):
    """A whole study file (see the module docstring).

    Attributes
    ----------
    nwn_study : 1
        The format version.
    study : str
        The study's name (letters, digits, ``_``, ``.``, ``-``).
    description : str
    circuit : str or None
        The circuit file, relative to the study file (default: the packaged circuit).
    runs : dict of str to RunCondition
    parameters : dict of str to ParameterRange
        By label: ``NAME`` (global) or ``NAME[LEG,...]`` (an instance column on those legs).
    metrics : dict of str to Metric
    sensitivity : SensitivityMethod or None
    search : SearchSettings or None

    Examples
    --------
    >>> study = StudyDocument(nwn_study=1, study="s", description="", runs={"walk": RunCondition(velocity=[30, 15])},
    ...                       parameters={"a": ParameterRange(low=0, high=1)},
    ...                       metrics={"period": Metric(run="walk", path="gait.legs.FL.period_mean")})
    >>> study.outputs("period")
    [('period@30', 30.0), ('period@15', 15.0)]
    """

    nwn_study: Literal[1]
    study: str = Field(pattern=r"^[A-Za-z0-9_][\w.-]*$")
    description: str
    circuit: str | None = None
    runs: dict[str, RunCondition] = Field(min_length=1)
    parameters: dict[str, ParameterRange] = Field(min_length=1)
    metrics: dict[str, Metric] = Field(default_factory=dict)
    sensitivity: SensitivityMethod | None = None
    search: SearchSettings | None = None

    def outputs(self, metric: str) -> list[tuple[str, float | None]]:
        """The output names of a metric and their velocities: ``[("period@30", 30.0), ...]``, or
        ``[("period", None)]`` when its run has one velocity."""
        velocities = self.runs[self.metrics[metric].run].velocities
        if velocities is None:
            return [(metric, None)]
        return [(f"{metric}@{v:g}", v) for v in velocities]

    def output_names(self) -> list[str]:
        return [name for metric in self.metrics for name, _ in self.outputs(metric)]


def _references(study: StudyDocument, doc) -> list[Problem]:
    """Cross-references: metrics name runs, terms name metrics or figure runs' claims."""
    problems = []
    for label in study.parameters:
        try:
            parameter_label(label)
        except ValueError as exc:
            problems.append(Problem(doc.locate(("parameters", label, "<key>")), f"parameter {label}: {exc}"))
    runs = list(study.runs)
    for name, metric in study.metrics.items():
        if metric.run not in study.runs:
            problems.append(Problem(doc.locate(("metrics", name, "run")),
                                    f"metric {name}: unknown run '{metric.run}'; runs: {', '.join(runs)}"))
    outputs = study.output_names() if not problems else []
    if study.search is not None and not problems:
        for i, term in enumerate(study.search.objective):
            where = doc.locate(("search", "objective", i))
            for ref in ([term.metric] if term.metric else []) + term.below:
                if ref not in outputs:
                    problems.append(Problem(where, f"search term {i + 1}: unknown metric output '{ref}'; outputs: "
                                                   f"{', '.join(outputs) or 'none'}"))
            if term.claim is not None and (term.run not in study.runs or study.runs[term.run].figure is None):
                figures = [k for k, r in study.runs.items() if r.figure is not None]
                problems.append(Problem(where, f"search term {i + 1}: claims belong to a figure run; figure runs: "
                                               f"{', '.join(figures) or 'none'}"))
    return problems


def load_study(path: str | Path, require: str | None = None) -> StudyDocument:
    """Read and validate a study file; ``require`` (``"sensitivity"`` or ``"search"``) must be present.

    Raises
    ------
    CircuitError
        Every problem of the file, each with its ``file:line:col``.
    """
    from nwn_dsl.documents import load_document
    from nwn_dsl.errors import Location
    from nwn_dsl.yamlio import load_yaml

    study = load_document(path, StudyDocument, "study")
    doc = load_yaml(path)
    problems = ProblemList()
    for problem in _references(study, doc):
        problems.add(problem.location, problem.message)
    if require is not None and getattr(study, require) is None:
        problems.add(Location(str(path), 1, 1), f"study: no '{require}:' block, so nwn {require} has nothing to do")
    if require == "sensitivity" and not study.metrics:
        problems.add(doc.locate(("metrics",)) if "metrics" in doc.data else Location(str(path), 1, 1),
                     "study: a sensitivity analysis needs metrics")
    problems.raise_if_any()
    return study


def check_parameters(study: StudyDocument, compiled_by_run: dict[str, Any], path: str | Path) -> None:
    """Every parameter exists in every run's circuit (global, or an instance column with known legs)."""
    from nwn_dsl.errors import suggest
    from nwn_dsl.yamlio import load_yaml

    doc = load_yaml(path)
    problems = ProblemList()
    for label in study.parameters:
        name, legs = parameter_label(label)
        where = doc.locate(("parameters", label, "<key>"))
        for run, compiled in compiled_by_run.items():
            columns = set(next(iter(compiled.instance_params.values()), {}))
            if not legs and name not in compiled.params:
                hint = " (an instance parameter: give the legs, NAME[FL,...])" if name in columns else \
                    suggest(name, compiled.params)
                problems.add(where, f"parameter {label}: not a global parameter of run {run}'s circuit{hint}")
                break
            if legs:
                unknown = [leg for leg in legs if leg not in compiled.instance_params]
                if name not in columns or unknown:
                    what = f"unknown leg(s) {', '.join(unknown)}" if name in columns else \
                        f"not an instance parameter{suggest(name, columns)}"
                    problems.add(where, f"parameter {label}: {what} in run {run}'s circuit")
                    break
    problems.raise_if_any()
