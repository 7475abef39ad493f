"""``nwn figures`` end to end: choose figures, run (or reuse) their runs, draw, check, publish.

Writes ``DIR/<id>.png|svg`` per figure, ``DIR/figures.json`` (per figure: runs, measured
numbers, claims) and ``DIR/index.html`` (the gallery). With ``only`` the other figures' entries
of an existing ``figures.json`` of the same mode (quick or full) are kept.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from analysis.bounded import JsonFileError, read_json
from analysis.outputs import FIGURES, RUN, atomic_write_text, check_target, child, claim, lock
from nwn.errors import NwnWarning, UsageError
from nwn_dsl.errors import Location

from . import curve, lag, mirror, motor, walking
from .base import FigureContext, FigureResult
from .catalog import Catalog, catalog_path, load_catalog
from .gallery import write_gallery
from .runs import RunJob, RunOutcome, execute, jobs_for, plan_runs, run_dir

__all__ = ["FAMILIES", "FIGURES_JSON", "build_figure", "build_figures", "command_text", "load_checked_catalog",
           "publish_figures", "select_figures"]

FIGURES_JSON = "figures.json"
SCHEMA = "nwn.figures/1"
_HERE = Location("nwn figures")

#: The code of each catalogue ``family``.
FAMILIES: dict[str, Callable[[FigureContext], FigureResult]] = {
    "walking": walking.build,
    "mirror": mirror.build,
    "lag": lag.build,
    "turning": curve.build,
    "deafferented": motor.build_deafferented,
    "one_leg_walking": motor.build_borgmann,
    "standing_legs": motor.build_saxler,
}


def select_figures(catalog: Catalog, only: Sequence[str] | None) -> list[str]:
    """The figure ids to build, in catalogue order.

    Parameters
    ----------
    catalog : Catalog
    only : sequence of str or None
        None: every figure.

    Returns
    -------
    list of str

    Raises
    ------
    UsageError
        Unknown ids: one error listing the known ones.
    """
    known = list(catalog.figures)
    if not only:
        return known
    unknown = [f for f in only if f not in catalog.figures]
    if unknown:
        raise UsageError(f"unknown figure(s) {', '.join(unknown)}; figures: {', '.join(known)}", _HERE)
    return [f for f in known if f in set(only)]


def _run_record(ctx: FigureContext, outcomes: dict[str, RunOutcome]) -> list[dict[str, Any]]:
    records = []
    for ref in ctx.entry.runs:
        owner, entry = ctx.catalog.run(ctx.fig_id, ref.name)
        key = f"{owner}/{entry.name}"
        outcome = outcomes.get(key)
        records.append({
            "name": ref.name, "run": key, "path": str(run_dir(ctx.out, owner, entry.name).relative_to(ctx.out)),
            "experiment": entry.experiment, "velocity": entry.velocity, "body": entry.body,
            "status": outcome.status if outcome else "unknown",
            **({"problem": outcome.message} if outcome and outcome.message else {}),
        })
    return records


class _KeptClaim(BaseModel):
    """A claim of an earlier ``figures.json``, as the gallery needs it."""

    model_config = ConfigDict(extra="allow")
    claim: str
    holds: bool
    paper: Any = None
    measured: Any = None
    tolerance: Any = None
    note: str = ""
    quick: bool = False


class _KeptRun(BaseModel):
    model_config = ConfigDict(extra="allow")
    run: str
    status: str


class _KeptFigure(BaseModel):
    """A figure entry of an earlier ``figures.json`` kept beside the ones built now (``--only``)."""

    model_config = ConfigDict(extra="allow")
    title: str
    caption: str
    family: str
    files: list[str]
    runs: list[_KeptRun]
    measured: dict[str, Any]
    claims: list[_KeptClaim]
    notes: str | None = None


def _previous(path: Path, quick: bool, overlays: Sequence[str]) -> dict[str, Any]:
    """The figure entries of an earlier ``figures.json`` of the same mode and overlays that have
    the expected shape (the file is read with the run-directory limits; an entry of another
    shape is dropped with a warning, so the gallery is built only from well-formed entries)."""
    try:
        data = read_json(path)
    except (OSError, JsonFileError):
        return {}
    if not isinstance(data, dict) or data.get("schema") != SCHEMA or bool(data.get("quick")) != quick \
            or not isinstance(data.get("figures"), dict) or list(data.get("overlays") or []) != list(overlays):
        return {}
    kept = {}
    for fig_id, entry in data["figures"].items():
        try:
            _KeptFigure.model_validate(entry)
        except ValidationError:
            warnings.warn(f"{path}: the entry of '{fig_id}' is not a figure record; it is left out",
                          NwnWarning, stacklevel=2)
            continue
        kept[fig_id] = entry
    return kept


def check_runs(out: Path, jobs: Sequence[RunJob]) -> None:
    """Every run directory the jobs write is a real folder below ``out`` and not a user's.

    Parameters
    ----------
    out : pathlib.Path
        The figures folder.
    jobs : sequence of RunJob

    Raises
    ------
    analysis.outputs.OutputError
        A link on the way, or a folder at a run's place that nwn did not write.
    """
    for job in jobs:
        target = child(out, *job.target.relative_to(out).parts, create=False)
        if os.path.lexists(target):
            check_target(target, RUN, force=True)


def build_figure(ctx: FigureContext) -> FigureResult:
    """Draw (unless ``ctx.draw`` is off), measure and check one figure with its family's code.

    Parameters
    ----------
    ctx : FigureContext

    Returns
    -------
    FigureResult
    """
    return FAMILIES[ctx.entry.family](ctx)


def load_checked_catalog(circuit: Path) -> Catalog:
    """The circuit's figure catalogue, every figure's family known.

    Parameters
    ----------
    circuit : pathlib.Path
        Its folder holds ``figures.yaml``.

    Returns
    -------
    Catalog

    Raises
    ------
    UsageError
        A figure of an unknown family.
    CircuitError
        An invalid catalogue.
    """
    catalog = load_catalog(catalog_path(circuit))
    for fig_id, entry in catalog.figures.items():
        if entry.family not in FAMILIES:
            raise UsageError(f"figure {fig_id}: unknown family '{entry.family}'; families: "
                             f"{', '.join(FAMILIES)}", _HERE)
    return catalog


def command_text(ids: Sequence[str], only: bool, quick: bool, overlays: Sequence[Path]) -> str:
    """The ``nwn figures`` command that builds these figures.

    Parameters
    ----------
    ids : sequence of str
    only : bool
        Whether the figures were chosen (``--only``).
    quick : bool
    overlays : sequence of pathlib.Path

    Returns
    -------
    str

    Examples
    --------
    >>> command_text(["fig7"], True, False, [Path("hyp.yaml")])
    'nwn figures -o hyp.yaml --only fig7'
    """
    return ("nwn figures" + "".join(f" -o {o}" for o in overlays) + (f" --only {','.join(ids)}" if only else "")
            + (" --quick" if quick else ""))


def publish_figures(out: Path, catalog: Catalog, ids: Sequence[str], outcomes: dict[str, RunOutcome], *,
                    quick: bool, circuit: Path, command: str, overlays: Sequence[Path] = (),
                    runs_wall: float = 0.0, started: float | None = None, quiet: bool = False) -> dict[str, Any]:
    """Draw and check the figures ``ids`` from the runs in ``out``; write figures.json and the gallery.

    Parameters
    ----------
    out : pathlib.Path
        The figures folder (the caller holds its lock).
    catalog : Catalog
    ids : sequence of str
    outcomes : dict of str to RunOutcome
        Keyed by ``<owner figure>/<run>``.
    quick : bool
    circuit : pathlib.Path
    command : str
        The command recorded in figures.json.
    overlays : sequence of pathlib.Path, optional
        The hypothesis's overlays (recorded; earlier entries of other overlays are not kept).
    runs_wall : float, optional
        The time the runs took (s).
    started : float, optional
        The ``time.perf_counter()`` of the start (for the total).
    quiet : bool, optional

    Returns
    -------
    dict
        The figures.json content.
    """
    t0 = time.perf_counter()
    overlay_names = [str(o) for o in overlays]
    figures = _previous(out / FIGURES_JSON, quick, overlay_names)
    for fig_id in ids:
        entry = catalog.figures[fig_id]
        ctx = FigureContext(fig_id, entry, catalog, out, quick, outcomes)
        result = build_figure(ctx)
        held = sum(c.holds for c in result.claims)
        _say(quiet, f"{fig_id}: {', '.join(result.files) or 'no plot'}; claims {held}/{len(result.claims)} hold")
        figures[fig_id] = {
            "title": entry.title, "caption": entry.caption, "family": entry.family,
            "files": result.files, "runs": _run_record(ctx, outcomes), "measured": _rounded(result.measured),
            "claims": [c.to_dict() for c in result.claims],
            **({"notes": entry.notes} if entry.notes else {}),
        }
    ordered = {k: figures[k] for k in catalog.figures if k in figures}
    data = {
        "schema": SCHEMA,
        "quick": quick,
        "generated": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "circuit": str(circuit),
        "overlays": overlay_names,
        "command": command,
        "wall_s": {"runs": round(runs_wall, 1),
                   "total": round(time.perf_counter() - (started if started is not None else t0), 1)},
        "run_status": {k: o.status for k, o in sorted(outcomes.items())},
        "figures": ordered,
    }
    atomic_write_text(out / FIGURES_JSON, json.dumps(data, indent=2, allow_nan=False) + "\n")
    write_gallery(out, data)
    return data


def build_figures(out: Path, only: Sequence[str] | None = None, workers: int | None = None, quick: bool = False,
                  circuit: Path | None = None, quiet: bool = False, overlays: Sequence[Path] = (),
                  scheduler: str | None = None) -> dict[str, Any]:
    """Run (or reuse) the chosen figures' runs, draw them, check their claims, write figures.json and the gallery.

    Parameters
    ----------
    out : pathlib.Path
    only : sequence of str, optional
    workers : int, optional
    quick : bool, optional
        Runs of at most ``quick_duration`` s; every claim marked quick.
    circuit : pathlib.Path, optional
        Its folder holds ``figures.yaml`` (default: the packaged hexapod).
    quiet : bool, optional
    overlays : sequence of pathlib.Path, optional
        Applied on top of every figure's experiment (each run keeps its figure's settings).
    scheduler : str, optional
        A Dask scheduler address: the runs run on its cluster instead of ``workers`` processes.

    Returns
    -------
    dict
        The figures.json content.

    Raises
    ------
    UsageError
        Unknown figure ids.
    CircuitError
        An invalid catalogue.
    analysis.outputs.OutputError
        ``out`` is not a figures folder, or a run's place holds what nwn did not write.
    """
    from nwn.run.settings import default_circuit

    wall0 = time.perf_counter()
    circuit = circuit or default_circuit()
    catalog = load_checked_catalog(circuit)
    ids = select_figures(catalog, only)
    with lock(out):
        check_target(out, FIGURES)
        plans = plan_runs(catalog, circuit, ids, quick, overlays)
        jobs = jobs_for(plans, out)
        check_runs(out, jobs)
        claim(out, FIGURES)
        on = f" with {', '.join(Path(o).name for o in overlays)}" if overlays else ""
        _say(quiet, f"nwn figures: {len(ids)} figure(s), {len(plans)} run(s){on}{' (quick)' if quick else ''} "
                    f"-> {out}")
        runs_wall0 = time.perf_counter()
        outcomes = execute(jobs, workers, quiet, scheduler=scheduler)
        runs_wall = time.perf_counter() - runs_wall0
        data = publish_figures(out, catalog, ids, outcomes, quick=quick, circuit=circuit,
                               command=command_text(ids, bool(only), quick, overlays), overlays=overlays,
                               runs_wall=runs_wall, started=wall0, quiet=quiet)
    _say(quiet, f"wrote {out / FIGURES_JSON} and {out / 'index.html'} in {data['wall_s']['total']:.0f} s")
    return data


def _rounded(measured: dict[str, Any]) -> dict[str, Any]:
    from .base import rounded

    return rounded(measured)


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr)
