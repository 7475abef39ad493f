"""``nwn hypothesis``: every figure of the catalogue for the base circuit and under a hypothesis, compared.

The hypothesis (one overlay file, and more applied after it) goes on top of each figure run's
own experiment, with the run's settings pinned (:func:`nwn.figures.runs.plan_runs`). The base
runs are exactly those of ``nwn figures`` (same folder layout and reuse rules), so a base
folder made by ``nwn figures --out DIR`` is reused as it is, and ``nwn figures --out
OUT/base`` reuses this command's base runs. Both sides and their replicates (``seeds``: the
walking runs again from random start postures) run in one call of the sweep executor.

Writes ``OUT/base/`` and ``OUT/hypothesis/`` (each a complete ``nwn figures`` folder: runs,
plots, figures.json, index.html; replicates under ``seeds/``), ``OUT/<figure>_effects.png`` /
``.svg``, ``OUT/hypothesis.json`` and ``OUT/index.html``.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from analysis.compare import Bootstrap
from analysis.jsonable import jsonable
from analysis.outputs import FIGURES, HYPOTHESIS, check_target, claim, lock
from nwn.errors import UsageError
from nwn.figures.base import FigureContext, rounded
from nwn.figures.build import (
    build_figure,
    check_runs,
    command_text,
    load_checked_catalog,
    publish_figures,
    select_figures,
)
from nwn.figures.catalog import Catalog
from nwn.figures.runs import RunOutcome, execute, jobs_for, plan_runs, replicate_dir, replicate_plans, run_dir
from nwn.sweep.store import write_json_atomic
from nwn_dsl.errors import CircuitError, Location

from .effects import SIDES, claim_effects, metric_effects

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["HYPOTHESIS_JSON", "SCHEMA", "HypothesisSpec", "run_hypothesis"]

SCHEMA = "nwn.hypothesis/1"
HYPOTHESIS_JSON = "hypothesis.json"
PAGE_NAME = "index.html"
#: The circuit explorer of the base circuit with the hypothesis applied (its changes marked).
EXPLORER_NAME = "circuit.html"
#: Sub-folders of OUT for the two sides (each an ``nwn figures`` folder).
SIDE_DIRS = {"base": "base", "hypothesis": "hypothesis"}
_HERE = Location("nwn hypothesis")


@dataclass(frozen=True)
class HypothesisSpec:
    """What ``nwn hypothesis`` is asked to do.

    Attributes
    ----------
    overlays : tuple of Path
        The hypothesis: its overlay file, then any further overlays applied after it.
    out : Path
        The output folder.
    circuit : Path or None
        The circuit (default: the packaged neuroWalknet hexapod, whose folder holds figures.yaml).
    only : tuple of str or None
        Figure ids (default: every figure of the catalogue).
    seeds : int
        Random start postures per walking run, for both sides (0: the figures' own runs only).
    workers, scheduler
        Worker processes (default: the cores), or a Dask scheduler ``tcp://HOST:PORT``.
    base : Path or None
        An ``nwn figures`` folder for the base runs (default ``OUT/base``); its matching runs are reused.
    quick : bool
        Short runs for a smoke test (every claim marked quick).
    bootstrap : Bootstrap
        Resamples, seed and level of the intervals.
    progress : bool
        A progress bar and a line per run and figure on stderr.
    """

    overlays: tuple[Path, ...]
    out: Path
    circuit: Path | None = None
    only: tuple[str, ...] | None = None
    seeds: int = 0
    workers: int | None = None
    scheduler: str | None = None
    base: Path | None = None
    quick: bool = False
    bootstrap: Bootstrap = Bootstrap()
    progress: bool = True

    def folder(self, side: str) -> Path:
        """The ``nwn figures`` folder of one side."""
        if side == "base" and self.base is not None:
            return self.base
        return self.out / SIDE_DIRS[side]


def _check(spec: HypothesisSpec) -> None:
    if not spec.overlays:
        raise UsageError("a hypothesis needs an overlay file", _HERE)
    for path in spec.overlays:
        if not Path(path).is_file():
            raise CircuitError("file not found (an overlay file does not exist here)", Location(str(path)))
    if spec.seeds < 0:
        raise UsageError(f"--seeds must be 0 or more, got {spec.seeds}", _HERE)
    if spec.workers is not None and spec.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {spec.workers}", _HERE)
    if spec.bootstrap.n < 100:
        raise UsageError(f"the bootstrap needs at least 100 resamples, got {spec.bootstrap.n}", _HERE)


def _say(spec: HypothesisSpec, text: str) -> None:
    if spec.progress:
        print(text, file=sys.stderr)


def _split(outcomes: dict[str, RunOutcome], side: str) -> dict[str, RunOutcome]:
    """The outcomes of one side, keyed ``fig/run`` (and ``fig/run#seed=k``)."""
    prefix = f"{side}:"
    return {k[len(prefix):]: o for k, o in outcomes.items() if k.startswith(prefix)}


def _replicate_view(outcomes: dict[str, RunOutcome], seed: int) -> dict[str, RunOutcome]:
    """The outcomes as a replicate build sees them: the replicate's where there is one."""
    mark = f"#seed={seed}"
    view = {k: o for k, o in outcomes.items() if "#" not in k}
    view.update({k[: -len(mark)]: o for k, o in outcomes.items() if k.endswith(mark)})
    return view


def _replicate_locator(out: Path, outcomes: dict[str, RunOutcome], seed: int):
    def locate(owner: str, name: str) -> Path:
        if f"{owner}/{name}#seed={seed}" in outcomes:
            return replicate_dir(out, owner, name, seed)
        return run_dir(out, owner, name)

    return locate


def _has_replicates(catalog: Catalog, fig_id: str, outcomes: dict[str, RunOutcome], seeds: Sequence[int]) -> bool:
    """Whether any run of the figure has replicates (a walking run)."""
    if not seeds:
        return False
    for ref in catalog.figures[fig_id].runs:
        owner, entry = catalog.run(fig_id, ref.name)
        if f"{owner}/{entry.name}#seed={seeds[0]}" in outcomes:
            return True
    return False


def _builds(spec: HypothesisSpec, catalog: Catalog, ids: Sequence[str], published: dict[str, dict],
            outcomes: dict[str, dict[str, RunOutcome]], seeds: Sequence[int]) -> tuple[dict, dict, dict]:
    """Per figure and side: the claim lists and measured records of its builds; the seeds each figure used."""
    claims: dict[str, dict[str, list]] = {}
    measured: dict[str, dict[str, list]] = {}
    used: dict[str, list[int]] = {}
    for fig_id in ids:
        claims[fig_id], measured[fig_id] = {}, {}
        replicated = all(_has_replicates(catalog, fig_id, outcomes[side], seeds) for side in SIDES)
        used[fig_id] = list(seeds) if replicated else []
        for side in SIDES:
            own = published[side]["figures"][fig_id]
            claims[fig_id][side], measured[fig_id][side] = [own["claims"]], [own["measured"]]
            for seed in used[fig_id]:
                out = spec.folder(side)
                ctx = FigureContext(fig_id, catalog.figures[fig_id], catalog, out, spec.quick,
                                    _replicate_view(outcomes[side], seed),
                                    locate=_replicate_locator(out, outcomes[side], seed), draw=False)
                result = build_figure(ctx)
                claims[fig_id][side].append([c.to_dict() for c in result.claims])
                measured[fig_id][side].append(rounded(result.measured, 6))
        _say(spec, f"{fig_id}: compared over {1 + len(used[fig_id])} build(s) per side")
    return claims, measured, used


def _effect_plots(spec: HypothesisSpec, ids: Sequence[str], metrics: list[dict]) -> dict[str, list[str]]:
    from analysis.effect_plot import write_effect_figure

    files = {}
    for fig_id in ids:
        rows = [m for m in metrics if m["figure"] == fig_id]
        title = f"{fig_id}: hypothesis − base"
        written = write_effect_figure(rows, title, spec.out / f"{fig_id}_effects")
        files[fig_id] = [p.name for p in written]
    return files


def _summary(claims: list[dict]) -> dict[str, Any]:
    return {"claims": len(claims), "changed": sum(c["changed"] for c in claims),
            "base_held": sum(bool(c["base"]["holds"]) for c in claims),
            "hypothesis_held": sum(bool(c["hypothesis"]["holds"]) for c in claims),
            "broken": [f"{c['figure']}: {c['claim']}" for c in claims if c["changed"] and c["base"]["holds"]],
            "gained": [f"{c['figure']}: {c['claim']}" for c in claims if c["changed"] and c["hypothesis"]["holds"]]}


def _command(spec: HypothesisSpec, ids: Sequence[str]) -> str:
    parts = ["nwn hypothesis", str(spec.overlays[0]), *(f"-o {o}" for o in spec.overlays[1:])]
    if spec.only:
        parts.append(f"--only {','.join(ids)}")
    if spec.seeds:
        parts.append(f"--seeds {spec.seeds}")
    if spec.quick:
        parts.append("--quick")
    return " ".join(parts + [f"--out {spec.out}"])


def run_hypothesis(spec: HypothesisSpec) -> dict[str, Any]:
    """Run (or reuse) both sides, compare them and write hypothesis.json and index.html.

    Returns
    -------
    dict
        The content of ``hypothesis.json``.

    Raises
    ------
    UsageError
        An unknown figure id, negative seeds, fewer than one worker.
    CircuitError
        The circuit, the hypothesis or the catalogue is invalid.
    analysis.outputs.OutputError
        The output folder, or the base folder, is not one nwn may write.
    """
    _check(spec)
    wall0 = time.perf_counter()
    with contextlib.ExitStack() as held:
        held.enter_context(lock(spec.out))
        check_target(spec.out, HYPOTHESIS)
        for side in SIDES:
            if spec.folder(side).resolve().parent != spec.out.resolve():
                held.enter_context(lock(spec.folder(side)))
            check_target(spec.folder(side), FIGURES)
        return _run_hypothesis(spec, wall0)


def _run_hypothesis(spec: HypothesisSpec, wall0: float) -> dict[str, Any]:
    """:func:`run_hypothesis` holding the locks of its folders."""
    from nwn.run.settings import default_circuit
    from nwn_dsl.diff import diff_files

    from .page import write_page

    circuit = spec.circuit or default_circuit()
    overlays = [Path(o) for o in spec.overlays]
    base_graph, graph, changes = diff_files(circuit, overlays)  # the diff and the explorer share the graphs
    catalog = load_checked_catalog(circuit)
    ids = select_figures(catalog, list(spec.only) if spec.only else None)
    seeds = list(range(spec.seeds))
    plans = {"base": plan_runs(catalog, circuit, ids, spec.quick),
             "hypothesis": plan_runs(catalog, circuit, ids, spec.quick, overlays)}
    jobs = []
    claim(spec.out, HYPOTHESIS)
    for side in SIDES:
        side_jobs = jobs_for(plans[side] + replicate_plans(plans[side], seeds), spec.folder(side), f"{side}:")
        check_runs(spec.folder(side), side_jobs)
        claim(spec.folder(side), FIGURES)
        jobs += side_jobs
    _say(spec, f"nwn hypothesis: {len(ids)} figure(s), {len(jobs)} run(s) ({len(seeds)} random starts per walking "
               f"run and side) -> {spec.out}")
    runs0 = time.perf_counter()
    outcomes = execute(jobs, spec.workers, not spec.progress, scheduler=spec.scheduler)
    runs_wall = time.perf_counter() - runs0
    sides = {side: _split(outcomes, side) for side in SIDES}
    published = {}
    for side in SIDES:
        own = {k: o for k, o in sides[side].items() if "#" not in k}
        side_overlays = overlays if side == "hypothesis" else []
        published[side] = publish_figures(spec.folder(side), catalog, ids, own, quick=spec.quick, circuit=circuit,
                                          command=command_text(ids, bool(spec.only), spec.quick, side_overlays),
                                          overlays=side_overlays, runs_wall=runs_wall, quiet=not spec.progress)
    claim_builds, measured_builds, used = _builds(spec, catalog, ids, published, sides, seeds)
    claims = claim_effects(claim_builds, spec.bootstrap, seeds)
    for row in claims:
        if not used[row["figure"]]:
            row.pop("replicates", None)
    metrics = metric_effects(measured_builds, spec.bootstrap)
    data = jsonable({
        "schema": SCHEMA,
        "generated": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "command": _command(spec, ids),
        "circuit": str(circuit),
        "overlays": [str(o) for o in overlays],
        "figures": ids,
        "quick": spec.quick,
        "seeds": {fig_id: used[fig_id] for fig_id in ids},
        "bootstrap": {"n": spec.bootstrap.n, "seed": spec.bootstrap.seed, "level": spec.bootstrap.level},
        "folders": {side: _relative(spec.folder(side), spec.out) for side in SIDES},
        "summary": _summary(claims),
        "claims": claims,
        "metrics": metrics,
        "diff": {"summary": changes.summary(), **changes.to_dict()},
        "run_status": {k: o.status for k, o in sorted(outcomes.items())},
    })
    data["files"] = _effect_plots(spec, ids, metrics)
    data["explorer"] = _explorer(spec, base_graph, graph, circuit, overlays)
    data["wall_s"] = {"runs": round(runs_wall, 1), "total": round(time.perf_counter() - wall0, 1)}
    write_json_atomic(spec.out / HYPOTHESIS_JSON, data)
    write_page(spec.out / PAGE_NAME, data, {side: spec.folder(side) for side in SIDES}, catalog)
    _say(spec, f"wrote {spec.out / HYPOTHESIS_JSON} and {spec.out / PAGE_NAME} in {data['wall_s']['total']:.0f} s")
    return data


def _explorer(spec: HypothesisSpec, base_graph: nx.MultiDiGraph, graph: nx.MultiDiGraph, circuit: Path,
              overlays: Sequence[Path]) -> str | None:
    """Write the circuit explorer with the hypothesis marked; its file name, or None when it cannot be."""
    from nwn.explore import write_explorer_of_graphs

    try:
        write_explorer_of_graphs(spec.out / EXPLORER_NAME, base_graph, graph, circuit=circuit, overlays=overlays)
    except CircuitError as exc:
        _say(spec, f"the circuit explorer was not written: {exc.problems[0]}")
        return None
    return EXPLORER_NAME


def _relative(path: Path, root: Path) -> str:
    try:
        return str(path.resolve().relative_to(root.resolve()))
    except ValueError:
        return str(path)
