"""Evaluate parameter samples of a study: every run of every sample on the sweep executor, then its metrics.

Each of the study's runs is one sweep (:mod:`nwn.sweep`) whose points are the samples (the
parameters varied together, ``--zip``; times the run's velocities): so the points run on the
sweep executor — worker processes or a Dask cluster, frozen-body points of one circuit in one
engine batch — and a folder evaluated before is resumed (complete run directories whose
configuration hash matches are kept). A figure run (``figure: fig8``) is one sweep per run of
the figure; its samples are then measured and checked by the figure's own code.

The folder holds one sweep folder per run (``<folder>/<run>/``, for a figure run
``<folder>/<run>/<owner figure>/<figure run>/``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analysis.run_dir import SUMMARY_NAME
from nwn.errors import UsageError
from nwn.run.settings import RunSpec
from nwn_dsl.errors import Location

from .document import Metric, RunCondition, StudyDocument, check_parameters, parameter_label

__all__ = ["Evaluation", "StudyContext", "evaluate", "metric_value", "study_context"]

_HERE = Location("nwn study")


@dataclass
class Evaluation:
    """One sample evaluated: its metric outputs (NaN where not measurable), its figure runs' claims, errors.

    Attributes
    ----------
    outputs : dict of str to float
        Metric output (``NAME`` or ``NAME@V``) → value.
    claims : dict of str to list of dict
        Figure run → its claims, checked on this sample (``Claim.to_dict()``).
    errors : list of str
        Runs that failed or left no summary: ``"<run>/<point or figure run>: <message>"``.
    absent : dict
        Metric → where its path stopped and the keys found there (see :func:`metric_value`).
    """

    outputs: dict[str, float] = field(default_factory=dict)
    claims: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)
    absent: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StudyContext:
    """A study with what it runs resolved: the circuit, each run's base spec (or the figure's plans).

    Attributes
    ----------
    study : StudyDocument
    path : pathlib.Path
        The study file.
    circuit : pathlib.Path
        The circuit every run uses.
    specs : dict of str to RunSpec
        Each plain run's base configuration (a sweep's base).
    figures : dict of str to (Catalog, list of RunPlan)
        Each figure run's catalogue and planned runs (with the run's overlays, settings pinned).
    names : list of str
        The parameter labels, in the study's order (the order of a sample's values).
    """

    study: StudyDocument
    path: Path
    circuit: Path
    specs: dict[str, RunSpec]
    figures: dict[str, Any]

    @property
    def names(self) -> list[str]:
        return list(self.study.parameters)

    def overlays(self, run: str) -> list[Path]:
        """The ``overlays`` of one of the study's runs, resolved against the study file's folder."""
        return [_resolve(self.path.parent, o) for o in self.study.runs[run].overlays]


def _resolve(base: Path, text: str) -> Path:
    path = Path(text)
    return path if path.is_absolute() else base / path


def study_context(study: StudyDocument, path: Path, circuit: Path | None = None) -> StudyContext:
    """Resolve the study's circuit, runs and figure plans, and check its parameters against each circuit.

    Raises
    ------
    CircuitError
        A file that is missing or invalid, a parameter unknown to a run's circuit.
    """
    from nwn.figures.build import load_checked_catalog, select_figures
    from nwn.figures.runs import plan_runs
    from nwn.run.orchestrate import resolve_run
    from nwn.run.settings import default_circuit, make_spec

    folder = path.parent
    if circuit is None:
        circuit = _resolve(folder, study.circuit) if study.circuit else default_circuit()
    specs: dict[str, RunSpec] = {}
    figures: dict[str, Any] = {}
    compiled: dict[str, Any] = {}
    for name, run in study.runs.items():
        overlays = [_resolve(folder, o) for o in run.overlays]
        if run.figure is not None:
            catalog = load_checked_catalog(circuit)
            select_figures(catalog, [run.figure])
            plans = plan_runs(catalog, circuit, [run.figure], False, overlays)
            missing = [p.missing for p in plans if p.config is None]
            if missing:
                raise UsageError(f"run {name}: {missing[0]}", _HERE)
            figures[name] = (catalog, plans)
            compiled[name] = resolve_run(plans[0].config)[0]
            continue
        specs[name] = make_spec(circuit, overlays=overlays, experiment=run.experiment, velocity=run.fixed_velocity,
                                duration=run.duration, body=run.body, posture=run.posture, seed=run.seed,
                                params=run.set, t_start=run.t_start)
        compiled[name] = resolve_run(specs[name])[0]
    check_parameters(study, compiled, path)
    return StudyContext(study, path, circuit, specs, figures)


def _axes(ctx: StudyContext, samples: Sequence[Sequence[float]], velocities: tuple[float, ...] | None):
    from nwn.sweep.axes import Axes, SweepParam

    params = []
    for k, label in enumerate(ctx.names):
        name, legs = parameter_label(label)
        params.append(SweepParam(name, legs, tuple(float(s[k]) for s in samples)))
    return Axes(params=tuple(params), zipped=True, velocities=velocities, short_names=True)


def _sweep(base: RunSpec, axes, out: Path, options: dict[str, Any]):
    """Run (or resume) one sweep; its rows in point order."""
    from nwn.sweep.core import SweepSpec, run_sweep

    spec = SweepSpec(base=base, axes=axes, out=out, workers=options.get("workers"),
                     scheduler=options.get("scheduler"), batch=options.get("batch", True),
                     progress=options.get("progress", False))
    return run_sweep(spec, log=options.get("log")).rows


def _summary(folder: Path, row: dict[str, Any]) -> dict[str, Any] | None:
    if "error" in row:
        return None
    from analysis.bounded import JsonFileError, read_json

    try:
        return read_json(folder / row["run"] / SUMMARY_NAME)
    except (OSError, JsonFileError):
        return None


class _Absent:
    """A path that leads nowhere: the keys found where it stopped."""

    def __init__(self, at: str, keys: Sequence[str]) -> None:
        self.at, self.keys = at, list(keys)


def _dig(data: Any, keys: Sequence[str]) -> Any:
    for depth, key in enumerate(keys):
        if isinstance(data, dict) and key in data:
            data = data[key]
        elif isinstance(data, list) and key.isdigit() and int(key) < len(data):
            data = data[int(key)]
        elif data is None:
            return None
        else:
            found = list(data) if isinstance(data, dict) else []
            return _Absent(".".join(keys[: depth + 1]), [str(k) for k in found])
    return data


def metric_value(metric: Metric, data: Any, name: str, absent: dict[str, Any] | None = None) -> float:
    """The metric's number in ``data`` (a summary, or a figure's measured record); NaN where absent.

    A path whose key is missing (not merely None) is recorded in ``absent`` (name → where it
    stopped and the keys there): :func:`evaluate` fails when a metric is absent in every sample,
    which is a misspelt path, not a run that could not be measured.

    Raises
    ------
    UsageError
        The path leads to something that is not a number (and the metric has no ``equals``).

    Examples
    --------
    >>> m = Metric(run="walk", path="gait.contralateral_phase.FR/FL", circular=True, center=0.0)
    >>> round(metric_value(m, {"gait": {"contralateral_phase": {"FR/FL": 0.9}}}, "contra"), 9)
    -0.1
    >>> metric_value(Metric(run="walk", path="gait.gait_class", equals="tetrapod"),
    ...              {"gait": {"gait_class": "tetrapod"}}, "tetrapod")
    1.0
    """
    value = _dig(data, metric.keys)
    if isinstance(value, _Absent):
        if absent is not None:
            absent[name] = value
        return 0.0 if metric.equals is not None else math.nan
    if metric.equals is not None:
        return 1.0 if value == metric.equals else 0.0
    if value is None:
        return math.nan
    if isinstance(value, bool):
        return float(value)
    if not isinstance(value, (int, float)):
        raise UsageError(f"metric {name}: {'.'.join(metric.keys)} is {value!r}, not a number (an indicator needs "
                         "equals:)", _HERE)
    value = float(value)
    if metric.circular and math.isfinite(value):
        low = metric.center - 0.5
        value = low + (value - low) % 1.0
    return value


def _plain(ctx: StudyContext, name: str, run: RunCondition, samples, folder: Path, options,
           results: list[Evaluation]) -> None:
    velocities = run.velocities
    rows = _sweep(ctx.specs[name], _axes(ctx, samples, velocities), folder / name, options)
    n = len(samples)
    for v_index, velocity in enumerate(velocities or (None,)):
        for j in range(n):
            row = rows[v_index * n + j]
            summary = _summary(folder / name, row)
            if summary is None:
                results[j].errors.append(f"{name}/{row['run']}: {row.get('error', 'no summary')}")
            for metric_name, metric in ctx.study.metrics.items():
                if metric.run != name:
                    continue
                output = metric_name if velocity is None else f"{metric_name}@{velocity:g}"
                results[j].outputs[output] = math.nan if summary is None else \
                    metric_value(metric, summary, metric_name, results[j].absent)


def _figure(ctx: StudyContext, name: str, run: RunCondition, samples, folder: Path, options,
            results: list[Evaluation]) -> None:
    from nwn.figures.base import FigureContext, rounded
    from nwn.figures.build import build_figure
    from nwn.figures.runs import RunOutcome

    catalog, plans = ctx.figures[name]
    rows = {}
    for plan in plans:
        target = folder / name / plan.figure / plan.name
        rows[plan.key] = (target, _sweep(plan.config, _axes(ctx, samples, None), target, options))
    entry = catalog.figures[run.figure]
    for j, result in enumerate(results):
        outcomes = {}
        for key, (_, sweep_rows) in rows.items():
            if "error" in sweep_rows[j]:
                outcomes[key] = RunOutcome(key, "failed", 0.0, str(sweep_rows[j]["error"]))
                result.errors.append(f"{name}/{key}: {sweep_rows[j]['error']}")

        def locate(owner: str, run_name: str, j: int = j) -> Path:
            target, sweep_rows = rows[f"{owner}/{run_name}"]
            return target / sweep_rows[j]["run"]

        built = build_figure(FigureContext(run.figure, entry, catalog, folder / name, False, outcomes,
                                           locate=locate, draw=False))
        measured = rounded(built.measured, 9)
        result.claims[name] = [c.to_dict() for c in built.claims]
        for metric_name, metric in ctx.study.metrics.items():
            if metric.run == name:
                result.outputs[metric_name] = metric_value(metric, measured, metric_name, result.absent)


def evaluate(ctx: StudyContext, samples: Sequence[Sequence[float]], folder: Path, *, workers: int | None = None,
             scheduler: str | None = None, batch: bool = True, progress: bool = False,
             log: Callable[[str], None] | None = None) -> list[Evaluation]:
    """Run (or resume) every sample in ``folder``; one :class:`Evaluation` per sample, in order.

    Parameters
    ----------
    ctx
        The study (:func:`study_context`).
    samples
        One row of parameter values per sample, in the study's parameter order.
    folder
        Where the sweeps live (calling again with the same samples keeps their complete runs).
    workers, scheduler, batch, progress, log
        As :class:`nwn.sweep.core.SweepSpec` takes them.
    """
    if not len(samples):
        return []
    options = {"workers": workers, "scheduler": scheduler, "batch": batch, "progress": progress, "log": log}
    results = [Evaluation() for _ in samples]
    for name, run in ctx.study.runs.items():
        if run.figure is not None:
            _figure(ctx, name, run, samples, folder, options, results)
        else:
            _plain(ctx, name, run, samples, folder, options, results)
    _check_paths(ctx, results)
    return results


def _check_paths(ctx: StudyContext, results: Sequence[Evaluation]) -> None:
    """A metric whose path is absent from every measured sample is misspelt: one error naming the keys there."""
    problems = []
    for name, metric in ctx.study.metrics.items():
        measured = [r for r in results if not any(e.startswith(f"{metric.run}/") for e in r.errors)]
        stops = [r.absent[name] for r in measured if name in r.absent]
        if measured and len(stops) == len(measured):
            where = "the figure's measured numbers" if ctx.study.runs[metric.run].figure else "the runs' summary.json"
            keys = ", ".join(stops[0].keys[:12]) or "none"
            problems.append(f"metric {name}: {stops[0].at} is not in {where} (keys there: {keys})")
    if problems:
        raise UsageError("; ".join(problems), _HERE)
