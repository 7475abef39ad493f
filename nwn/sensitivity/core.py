"""``nwn sensitivity``: which parameters govern each metric of a study, by SALib (Morris or Sobol).

The study file (:mod:`nwn.study.document`) names the runs, the parameters with their ranges,
the metrics and the method. The design's samples are evaluated on the sweep executor
(:mod:`nwn.study.evaluate`), so the points run in worker processes or on a Dask cluster,
frozen-body points in engine batches, and rerunning the command after an interruption keeps
every complete run. Each metric output (a metric at each velocity of its run) then gets its
indices with confidence intervals:

* **Morris** (r trajectories of k + 1 points on a grid of ``levels``; ``n_valid`` counts the
  trajectories used): μ* (the mean absolute
  elementary effect, per unit of the parameter's range, in the output's own unit), its
  bootstrap interval, μ and σ (spread of the effects: interactions or non-linearity).
  Trajectories with an output that cannot be measured (NaN) are left out of that output.
* **Sobol** (N (k + 2) points, Saltelli): first-order S1 and total ST with their intervals;
  an output with a NaN anywhere has no indices (the estimator needs every point).

A parameter **dominates** an output when its index (μ*, or ST) is at least half the largest
and its interval excludes zero. Writes ``DIR/sensitivity.json``, ``DIR/samples.csv``,
``DIR/sensitivity.png``/``.svg``, ``DIR/index.html`` and the runs under ``DIR/runs/``.
"""

from __future__ import annotations

import csv
import datetime as dt
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from analysis.jsonable import jsonable
from analysis.outputs import SENSITIVITY, lock
from nwn.errors import require
from nwn.study.document import StudyDocument
from nwn.study.evaluate import evaluate
from nwn.study.spec import StudySpec, open_study
from nwn.sweep.store import write_json_atomic
from nwn_dsl.errors import Location

__all__ = ["DOMINANCE", "SCHEMA", "SENSITIVITY_JSON", "SensitivitySpec", "design", "dominant", "run_sensitivity"]

SCHEMA = "nwn.sensitivity/1"
SENSITIVITY_JSON = "sensitivity.json"
SAMPLES_CSV = "samples.csv"
RUNS_DIR = "runs"
PAGE_NAME = "index.html"
PLOT_STEM = "sensitivity"
#: A dominant parameter's index is at least this share of the largest index of the output.
DOMINANCE = 0.5
_HERE = Location("nwn sensitivity")


@dataclass(frozen=True)
class SensitivitySpec(StudySpec):
    """What ``nwn sensitivity`` is asked to do (:class:`~nwn.study.spec.StudySpec`; the study file
    needs a ``sensitivity:`` block and metrics).

    Attributes
    ----------
    study, out, circuit, workers, scheduler, batch, progress
        As :class:`~nwn.study.spec.StudySpec` (no fields of its own).
    """


def _problem(study: StudyDocument) -> dict[str, Any]:
    bounds = []
    for r in study.parameters.values():
        bounds.append([math.log(r.low), math.log(r.high)] if r.log else [r.low, r.high])
    return {"num_vars": len(study.parameters), "names": list(study.parameters), "bounds": bounds}


def design(study: StudyDocument) -> tuple[np.ndarray, np.ndarray]:
    """The design's points: ``(unit, values)``: as SALib samples them (log ranges in log space) and as run.

    Examples
    --------
    >>> from nwn.study.document import ParameterRange, RunCondition, SensitivityMethod, StudyDocument
    >>> study = StudyDocument(nwn_study=1, study="s", description="", runs={"r": RunCondition()},
    ...                       parameters={"a": ParameterRange(low=0, high=1), "b": ParameterRange(low=1, high=100,
    ...                       log=True)}, sensitivity=SensitivityMethod(method="morris", trajectories=2))
    >>> unit, values = design(study)
    >>> unit.shape, bool(np.all((values[:, 1] >= 1) & (values[:, 1] <= 100)))
    ((6, 2), True)
    """
    require("SALib", "study", "nwn sensitivity")
    method = study.sensitivity
    assert method is not None
    problem = _problem(study)
    if method.method == "morris":
        from SALib.sample import morris

        unit = morris.sample(problem, N=method.trajectories, num_levels=method.levels, seed=method.seed)
    else:
        from SALib.sample import sobol

        unit = sobol.sample(problem, method.samples, calc_second_order=False, seed=method.seed)
    values = unit.copy()
    for k, r in enumerate(study.parameters.values()):
        if r.log:
            values[:, k] = np.clip(np.exp(unit[:, k]), r.low, r.high)  # exp(log(x)) may round past x
    return unit, values


def _morris(study: StudyDocument, unit: np.ndarray, y: np.ndarray) -> tuple[dict[str, Any] | None, int, str]:
    from SALib.analyze import morris

    method = study.sensitivity
    k = unit.shape[1]
    rows = y.reshape(-1, k + 1)
    keep = np.all(np.isfinite(rows), axis=1)
    note = "" if keep.all() else f"{int((~keep).sum())} of {keep.size} trajectories left out (not measurable)"
    if keep.sum() < 2:
        return None, int(keep.sum()), note or "fewer than two trajectories"
    x = unit.reshape(-1, k + 1, k)[keep].reshape(-1, k)
    result = morris.analyze(_problem(study), x, rows[keep].ravel(), num_resamples=method.resamples,
                            conf_level=method.level, num_levels=method.levels, seed=method.seed)
    indices = {name: {"mu_star": float(result["mu_star"][i]), "mu_star_conf": float(result["mu_star_conf"][i]),
                      "mu": float(result["mu"][i]), "sigma": float(result["sigma"][i])}
               for i, name in enumerate(study.parameters)}
    return indices, int(keep.sum()), note


def _sobol(study: StudyDocument, y: np.ndarray) -> tuple[dict[str, Any] | None, int, str]:
    from SALib.analyze import sobol

    method = study.sensitivity
    if not np.all(np.isfinite(y)):
        return None, int(np.isfinite(y).sum()), f"{int((~np.isfinite(y)).sum())} points not measurable: no indices"
    result = sobol.analyze(_problem(study), y, calc_second_order=False, num_resamples=method.resamples,
                           conf_level=method.level, seed=method.seed)
    indices = {name: {"S1": float(result["S1"][i]), "S1_conf": float(result["S1_conf"][i]),
                      "ST": float(result["ST"][i]), "ST_conf": float(result["ST_conf"][i])}
               for i, name in enumerate(study.parameters)}
    return indices, y.size, ""


def dominant(indices: dict[str, dict[str, float]] | None, method: str) -> tuple[list[str], list[str]]:
    """(ranking, dominant): parameters by their index, and those that dominate (see the module docstring).

    Examples
    --------
    >>> dominant({"a": {"mu_star": 3.0, "mu_star_conf": 0.5}, "b": {"mu_star": 0.1, "mu_star_conf": 0.2},
    ...           "c": {"mu_star": 2.0, "mu_star_conf": 0.3}}, "morris")
    (['a', 'c', 'b'], ['a', 'c'])
    """
    if not indices:
        return [], []
    key, conf = ("mu_star", "mu_star_conf") if method == "morris" else ("ST", "ST_conf")
    value = {p: (v[key] if math.isfinite(v[key]) else -math.inf) for p, v in indices.items()}
    ranking = sorted(value, key=lambda p: -value[p])
    top = value[ranking[0]]
    if not top > 0:
        return ranking, []
    return ranking, [p for p in ranking if value[p] >= DOMINANCE * top and value[p] - indices[p][conf] > 0]


def _outputs(study: StudyDocument, unit: np.ndarray, evaluations) -> list[dict[str, Any]]:
    method = study.sensitivity
    assert method is not None
    rows = []
    for metric in study.metrics:
        for name, velocity in study.outputs(metric):
            y = np.array([e.outputs.get(name, math.nan) for e in evaluations], dtype=float)
            if method.method == "morris":
                indices, n_valid, note = _morris(study, unit, y)
            else:
                indices, n_valid, note = _sobol(study, y)
            ranking, dom = dominant(indices, method.method)
            finite = y[np.isfinite(y)]
            rows.append({"name": name, "metric": metric, "velocity": velocity, "n_valid": n_valid,
                         "mean": float(finite.mean()) if finite.size else None,
                         "sd": float(finite.std(ddof=1)) if finite.size > 1 else None,
                         "indices": indices, "ranking": ranking, "dominant": dom, **({"note": note} if note else {})})
    return rows


def _write_samples(path: Path, study: StudyDocument, values: np.ndarray, evaluations) -> None:
    names = list(study.parameters)
    outputs = study.output_names()
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["sample", *names, *outputs])
        for j, (row, ev) in enumerate(zip(values, evaluations, strict=True)):
            writer.writerow([j, *(repr(float(v)) for v in row),
                             *("" if not math.isfinite(ev.outputs.get(o, math.nan)) else repr(ev.outputs[o])
                               for o in outputs)])


def run_sensitivity(spec: SensitivitySpec) -> dict[str, Any]:
    """Sample, run (or resume), analyse and write; return the content of ``sensitivity.json``.

    Raises
    ------
    CircuitError
        The study file (located), its circuit or an overlay is invalid.
    UsageError
        A metric path that is not a number, fewer than one worker.
    MissingDependency
        SALib is not installed (``pip install 'nwn-toolkit[study]'``).
    """
    require("SALib", "study", "nwn sensitivity")
    wall0 = time.perf_counter()
    with lock(spec.out):
        return _run_sensitivity(spec, wall0)


def _run_sensitivity(spec: SensitivitySpec, wall0: float) -> dict[str, Any]:
    """:func:`run_sensitivity` holding the output folder's lock."""
    from nwn.report import html
    from nwn.sensitivity.page import sensitivity_page

    study, ctx, log = open_study(spec, "sensitivity", _HERE, SENSITIVITY)
    unit, values = design(study)
    method = study.sensitivity
    if log:
        log(f"nwn sensitivity: {study.study}, {method.method}, {len(values)} samples of {len(ctx.names)} parameters "
            f"x {len(study.runs)} run(s) -> {spec.out}")
    runs0 = time.perf_counter()
    evaluations = evaluate(ctx, values, spec.out / RUNS_DIR, workers=spec.workers, scheduler=spec.scheduler,
                           batch=spec.batch, progress=spec.progress, log=log)
    runs_wall = time.perf_counter() - runs0
    outputs = _outputs(study, unit, evaluations)
    _write_samples(spec.out / SAMPLES_CSV, study, values, evaluations)
    errors = sorted({e for ev in evaluations for e in ev.errors})
    data = jsonable({
        "schema": SCHEMA, "study": study.study, "file": str(spec.study), "description": study.description,
        "generated": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"), "circuit": str(ctx.circuit),
        "method": method.model_dump(), "dominance": DOMINANCE,
        "parameters": [{"name": k, "low": r.low, "high": r.high, "log": r.log} for k, r in study.parameters.items()],
        "runs": {k: r.model_dump(exclude_defaults=True) for k, r in study.runs.items()},
        "samples": len(values), "outputs": outputs, "errors": errors,
        "files": {"runs": RUNS_DIR, "samples": SAMPLES_CSV, "page": PAGE_NAME},
    })
    data["files"]["plots"] = [p.name for p in _plot(spec.out, data)]
    data["wall_s"] = {"runs": round(runs_wall, 1), "total": round(time.perf_counter() - wall0, 1)}
    write_json_atomic(spec.out / SENSITIVITY_JSON, data)
    html.write_page(spec.out / PAGE_NAME, sensitivity_page(data, spec.out))
    if log:
        log(f"wrote {spec.out / SENSITIVITY_JSON} and {spec.out / PAGE_NAME} in {data['wall_s']['total']:.0f} s")
    return data


def _plot(out: Path, data: dict[str, Any]) -> Sequence[Path]:
    from analysis.plots import save_figure
    from analysis.sensitivity_plot import sensitivity_figure

    return save_figure(sensitivity_figure(data["method"]["method"], data["outputs"], data["study"]), out / PLOT_STEM)
