"""``nwn search``: a setting of a study's parameters, inside their ranges, that minimises its objective (Optuna).

The study file (:mod:`nwn.study.document`) names the runs, the parameter ranges, the metrics
and the ``search:`` block: the objective's terms (:mod:`nwn.study.objective`), the trial
budget and how many trials are asked for at once (``batch``). Each batch is evaluated on the
sweep executor (:mod:`nwn.study.evaluate`: worker processes or a Dask cluster, frozen-body
trials in one engine batch) in ``DIR/trials/<first trial>/``.

The Optuna study lives in ``DIR/study.db`` (SQLite). Rerunning the command resumes it: the
trials already told are kept; trials left running by a process of this host that no longer
runs (a kill) are finished first, in their own batch folder, whose complete runs are kept.
Several processes may run the same command on one folder at once: they share the database
(Optuna's constant-liar TPE keeps them from proposing the same points). The budget counts
every trial of the study.

Writes ``DIR/best.yaml`` (an overlay of the best setting, for ``nwn run -o`` or ``nwn figures
-o``), ``DIR/search.json``, ``DIR/history.png``/``.svg`` and ``DIR/index.html``.
"""

from __future__ import annotations

import datetime as dt
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from analysis.jsonable import jsonable
from analysis.outputs import SEARCH, atomic_write_text
from nwn.errors import UsageError, require
from nwn.study.document import StudyDocument, parameter_label
from nwn.study.evaluate import StudyContext, evaluate
from nwn.study.objective import objective
from nwn.study.spec import StudySpec, open_study
from nwn.sweep.store import write_json_atomic
from nwn_dsl.errors import Location

from .owner import alive, owner_token

__all__ = ["DB_NAME", "OVERLAY_NAME", "SCHEMA", "SEARCH_JSON", "SearchSpec", "best_overlay", "run_search"]

SCHEMA = "nwn.search/1"
DB_NAME = "study.db"
TRIALS_DIR = "trials"
OVERLAY_NAME = "best.yaml"
SEARCH_JSON = "search.json"
PAGE_NAME = "index.html"
HISTORY_STEM = "history"
#: Seconds a process waits for the SQLite database while another one writes.
DB_TIMEOUT = 60
_OWNER = "owner"
_BATCH = "batch"
_SETUP = "nwn_setup"
_HERE = Location("nwn search")


@dataclass(frozen=True)
class SearchSpec(StudySpec):
    """What ``nwn search`` is asked to do (:class:`~nwn.study.spec.StudySpec`; the study file needs a
    ``search:`` block; the output folder holds the study database).

    Attributes
    ----------
    trials : int or None
        The trial budget (default: the study's).
    """

    trials: int | None = None


def _setup(study: StudyDocument) -> dict[str, Any]:
    """What must not change between the calls that share one database."""
    assert study.search is not None
    return {"parameters": {k: v.model_dump() for k, v in study.parameters.items()},
            "objective": [t.model_dump() for t in study.search.objective], "runs": {k: r.model_dump() for k, r in
                                                                                 study.runs.items()},
            "metrics": {k: m.model_dump() for k, m in study.metrics.items()}}


def _open(spec: SearchSpec, study: StudyDocument):
    """The Optuna study in ``DIR/study.db`` (created, or loaded when it is this study's)."""
    optuna = require("optuna", "study", "nwn search")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    settings = study.search
    storage = optuna.storages.RDBStorage(f"sqlite:///{(spec.out / DB_NAME).resolve()}",
                                         engine_kwargs={"connect_args": {"timeout": DB_TIMEOUT}})
    told, running = _counts(storage, study.study)
    # a resumed search (or a second process on the same database) draws from a stream of its own
    seed = settings.seed + told + 7919 * running
    sampler = optuna.samplers.TPESampler(seed=seed, constant_liar=True, n_startup_trials=min(10, settings.trials)) \
        if settings.sampler == "tpe" else optuna.samplers.RandomSampler(seed=seed)
    handle = optuna.create_study(study_name=study.study, storage=storage, sampler=sampler, direction="minimize",
                                 load_if_exists=True)
    setup = json.loads(json.dumps(_setup(study)))
    found = handle.user_attrs.get(_SETUP)
    if found is None:
        handle.set_user_attr(_SETUP, setup)
    elif found != setup:
        raise UsageError(f"{spec.out} holds a search of study '{study.study}' with other parameters, runs, metrics "
                         "or objective; give another --out (or remove the folder) to start a new search", _HERE)
    return handle


def _counts(storage, name: str) -> tuple[int, int]:
    """Finished and running trials of the study so far ((0, 0) for a new one)."""
    try:
        study_id = storage.get_study_id_from_name(name)
    except KeyError:
        return 0, 0
    trials = storage.get_all_trials(study_id, deepcopy=False)
    finished = sum(t.state.is_finished() for t in trials)
    return finished, len(trials) - finished


def _distributions(study: StudyDocument) -> dict[str, Any]:
    from optuna.distributions import FloatDistribution

    return {label: FloatDistribution(r.low, r.high, log=r.log) for label, r in study.parameters.items()}


def _stale(handle) -> dict[str, list]:
    """Running trials whose owner, a process of this host, is gone: batch id → trials (by number)."""
    from optuna.trial import TrialState

    found: dict[str, list] = {}
    for trial in handle.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        owner = trial.user_attrs.get(_OWNER)
        if owner is not None and alive(owner) is False:
            found.setdefault(str(trial.user_attrs.get(_BATCH, f"{trial.number:05d}")), []).append(trial)
    return {k: sorted(v, key=lambda t: t.number) for k, v in found.items()}


def _finite(outputs: dict[str, float]) -> dict[str, float | None]:
    return {k: (v if math.isfinite(v) else None) for k, v in outputs.items()}


def _live(handle, trial):
    """A trial of the study as an :class:`optuna.trial.Trial` (whose attributes can be set), also from a
    frozen record read back from the database (a trial another process asked for)."""
    from optuna.trial import FrozenTrial, Trial

    return Trial(handle, trial._trial_id) if isinstance(trial, FrozenTrial) else trial


def _tell(handle, ctx: StudyContext, trials: Sequence, folder: Path, spec: SearchSpec, log) -> None:
    """Evaluate a batch of trials (their parameters in study order) and tell each its objective."""
    from optuna.trial import TrialState

    names = ctx.names
    samples = [[float(t.params[label]) for label in names] for t in trials]
    evaluations = evaluate(ctx, samples, folder, workers=spec.workers, scheduler=spec.scheduler, batch=spec.batch,
                           progress=spec.progress, log=log)
    for trial, ev in zip(trials, evaluations, strict=True):
        value, parts = objective(ctx.study, ev.outputs, ev.claims)
        attrs = {"outputs": _finite(ev.outputs), "terms": parts, "errors": ev.errors,
                 "claims": {run: [{"claim": c["claim"], "holds": bool(c["holds"])} for c in claims]
                            for run, claims in ev.claims.items()}}
        live = _live(handle, trial)
        for key, item in jsonable(attrs).items():
            live.set_user_attr(key, item)
        if math.isfinite(value):
            handle.tell(trial.number, value, skip_if_finished=True)
        else:
            handle.tell(trial.number, state=TrialState.FAIL, skip_if_finished=True)


def _in_budget(handle) -> int:
    """Trials that count against the budget: every trial but those about to be redone (their owner is gone)."""
    return len(handle.get_trials(deepcopy=False))


def _search(handle, ctx: StudyContext, spec: SearchSpec, budget: int, log) -> int:
    """Finish stale trials, then ask and tell batches until the budget is spent; trials told by this call."""
    settings = ctx.study.search
    distributions = _distributions(ctx.study)
    token = owner_token()
    told = 0
    for batch_id, trials in _stale(handle).items():
        if log:
            log(f"search: finishing {len(trials)} trial(s) left running by a stopped process (batch {batch_id})")
        for trial in trials:
            _live(handle, trial).set_user_attr(_OWNER, token)
        _tell(handle, ctx, trials, spec.out / TRIALS_DIR / batch_id, spec, log)
        told += len(trials)
    while (remaining := budget - _in_budget(handle)) > 0:
        trials = []
        for _ in range(min(settings.batch, remaining)):
            trial = handle.ask(distributions)
            trials.append(trial)
        batch_id = f"{trials[0].number:05d}"
        for trial in trials:
            trial.set_user_attr(_OWNER, token)
            trial.set_user_attr(_BATCH, batch_id)
        if log:
            log(f"search: trials {trials[0].number}-{trials[-1].number} of {budget} (batch {batch_id})")
        _tell(handle, ctx, trials, spec.out / TRIALS_DIR / batch_id, spec, log)
        told += len(trials)
    return told


def _trial_record(trial) -> dict[str, Any]:
    return {"number": trial.number, "state": trial.state.name, "value": trial.value,
            "params": dict(trial.params), "batch": trial.user_attrs.get(_BATCH),
            **{k: trial.user_attrs.get(k) for k in ("terms", "outputs", "errors", "claims")}}


def best_overlay(ctx: StudyContext, params: dict[str, float], note: str) -> dict[str, Any]:
    """The overlay that sets ``params``: global ones under ``params``, per-leg ones as instance columns.

    An instance column lists every leg: the searched legs take the found values, the others the
    values of the study's first run's circuit (with its experiment), as the trials ran them.

    Parameters
    ----------
    ctx : StudyContext
        The study (its first run's circuit gives the instance table).
    params : dict of str to float
        Parameter label (``NAME`` or ``NAME[LEG,...]``) → value.
    note : str
        The overlay's ``description``.

    Returns
    -------
    dict
        The overlay document: ``nwn``, ``overlay`` (``<study>_best``), ``description``, then
        ``params`` (globals) and ``instances.params`` (columns, in the circuit's leg order) when
        there are any.

    Raises
    ------
    CircuitError, UsageError
        The first run's configuration no longer resolves.
    """
    from nwn.run.orchestrate import resolve_run

    first = next(iter(ctx.specs.values()), None)
    config = first if first is not None else next(iter(ctx.figures.values()))[1][0].config
    table = resolve_run(config)[0].instance_params
    legs = list(table)
    globals_: dict[str, float] = {}
    columns: dict[str, list[float]] = {}
    for label, value in params.items():
        name, chosen = parameter_label(label)
        if not chosen:
            globals_[name] = float(value)
            continue
        column = columns.setdefault(name, [float(table[leg][name]) for leg in legs])
        for leg in chosen:
            column[legs.index(leg)] = float(value)
    overlay: dict[str, Any] = {"nwn": 1, "overlay": f"{ctx.study.study}_best", "description": note}
    if globals_:
        overlay["params"] = globals_
    if columns:
        overlay["instances"] = {"params": columns}
    return overlay


def _apply_hint(ctx: StudyContext, overlay: Path) -> str:
    """How to run the best setting, for the note and the page."""
    for name, run in ctx.study.runs.items():
        if run.figure is not None:
            # the run's own overlays come first, as in the study
            extra = "".join(f" -o {o.resolve()}" for o in ctx.overlays(name))
            return f"nwn figures{extra} -o {overlay} --only {run.figure}"
        experiment = f" --experiment {run.experiment}" if run.experiment else ""
        extra = "".join(f" -o {o}" for o in ctx.specs[name].overlays[1 if run.experiment else 0:])
        return f"nwn run{experiment}{extra} -o {overlay}"
    return f"nwn run -o {overlay}"


def run_search(spec: SearchSpec) -> dict[str, Any]:
    """Run (or resume) the search and write its outputs; return the content of ``search.json``.

    Raises
    ------
    CircuitError
        The study file (located), its circuit or an overlay is invalid.
    UsageError
        A budget below one, fewer than one worker, a folder holding another study's search,
        a claim term that matches no claim.
    MissingDependency
        Optuna is not installed (``pip install 'nwn-toolkit[study]'``).
    """
    from optuna.trial import TrialState

    from nwn.report import html
    from nwn.search.page import search_page

    require("optuna", "study", "nwn search")
    wall0 = time.perf_counter()
    if spec.trials is not None and spec.trials < 1:
        raise UsageError(f"--trials must be at least 1, got {spec.trials}", _HERE)
    study, ctx, log = open_study(spec, "search", _HERE, SEARCH)
    budget = spec.trials if spec.trials is not None else study.search.trials
    handle = _open(spec, study)
    if log:
        log(f"nwn search: {study.study}, budget {budget} trials ({len(handle.trials)} in {spec.out / DB_NAME})")
    told = _search(handle, ctx, spec, budget, log)
    trials = [_trial_record(t) for t in handle.get_trials(deepcopy=False)]
    complete = [t for t in handle.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))]
    best = min(complete, key=lambda t: (t.value, t.number)) if complete else None
    files = {"database": DB_NAME, "trials": TRIALS_DIR, "page": PAGE_NAME}
    data: dict[str, Any] = {
        "schema": SCHEMA, "study": study.study, "file": str(spec.study), "description": study.description,
        "generated": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"), "circuit": str(ctx.circuit),
        "parameters": [{"name": k, "low": r.low, "high": r.high, "log": r.log} for k, r in study.parameters.items()],
        "objective": [{"term": t.label, "weight": t.weight} for t in study.search.objective],
        "sampler": study.search.sampler, "budget": budget, "batch": study.search.batch,
        "complete": len(complete), "failed": sum(t["state"] == "FAIL" for t in trials),
        "unfinished": sum(t["state"] == "RUNNING" for t in trials), "told_by_this_call": told,
        "trials": trials, "best": _trial_record(best) if best is not None else None, "files": files,
    }
    if best is not None:
        note = (f"The best setting found by nwn search for study {study.study} ({spec.study}): trial {best.number} "
                f"of {len(trials)}, objective {best.value:.6g} ({'; '.join(t.label for t in study.search.objective)})."
                " Apply after the study's experiment.")
        overlay = best_overlay(ctx, dict(best.params), note)
        atomic_write_text(spec.out / OVERLAY_NAME, yaml.safe_dump(overlay, sort_keys=False, allow_unicode=True))
        files["overlay"] = OVERLAY_NAME
        data["apply"] = _apply_hint(ctx, spec.out / OVERLAY_NAME)
    files["plots"] = [p.name for p in _plot(spec.out, data)]
    data["wall_s"] = {"total": round(time.perf_counter() - wall0, 1)}
    data = jsonable(data)
    write_json_atomic(spec.out / SEARCH_JSON, data)
    html.write_page(spec.out / PAGE_NAME, search_page(data, spec.out))
    if log:
        log(f"wrote {spec.out / SEARCH_JSON} and {spec.out / PAGE_NAME} in {data['wall_s']['total']:.0f} s")
    return data


def _plot(out: Path, data: dict[str, Any]) -> list[Path]:
    from analysis.plots import save_figure
    from analysis.search_plot import history_figure

    return save_figure(history_figure(data["trials"], [p["name"] for p in data["parameters"]], data["study"]),
                       out / HISTORY_STEM)
