"""``nwn figures`` end to end: choose figures, run (or reuse) their runs, draw, check, publish.

Writes ``DIR/<id>.png|svg`` per figure, ``DIR/figures.json`` (per figure: runs, measured
numbers, claims) and ``DIR/index.html`` (the gallery). With ``only`` the other figures' entries
of an existing ``figures.json`` of the same mode (quick or full) are kept.
"""

from __future__ import annotations

import datetime as dt
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from nwn.errors import UsageError
from nwn_dsl.errors import Location

from . import curve, lag, mirror, motor, walking
from .base import FigureContext, FigureResult
from .catalog import Catalog, catalog_path, load_catalog
from .gallery import write_gallery
from .runs import RunOutcome, execute, jobs_for, plan_runs, run_dir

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
    """The figure ids to build, in catalogue order; unknown ids are one error listing the known."""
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


def _previous(path: Path, quick: bool, overlays: Sequence[str]) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if data.get("schema") != SCHEMA or bool(data.get("quick")) != quick or list(data.get("overlays") or []) != \
            list(overlays):
        return {}
    return dict(data.get("figures") or {})


def build_figure(ctx: FigureContext) -> FigureResult:
    """Draw (unless ``ctx.draw`` is off), measure and check one figure with its family's code."""
    return FAMILIES[ctx.entry.family](ctx)


def load_checked_catalog(circuit: Path) -> Catalog:
    """The circuit's figure catalogue, every figure's family known."""
    catalog = load_catalog(catalog_path(circuit))
    for fig_id, entry in catalog.figures.items():
        if entry.family not in FAMILIES:
            raise UsageError(f"figure {fig_id}: unknown family '{entry.family}'; families: "
                             f"{', '.join(FAMILIES)}", _HERE)
    return catalog


def command_text(ids: Sequence[str], only: bool, quick: bool, overlays: Sequence[Path]) -> str:
    """The ``nwn figures`` command that builds these figures."""
    return ("nwn figures" + "".join(f" -o {o}" for o in overlays) + (f" --only {','.join(ids)}" if only else "")
            + (" --quick" if quick else ""))


def publish_figures(out: Path, catalog: Catalog, ids: Sequence[str], outcomes: dict[str, RunOutcome], *,
                    quick: bool, circuit: Path, command: str, overlays: Sequence[Path] = (),
                    runs_wall: float = 0.0, started: float | None = None, quiet: bool = False) -> dict[str, Any]:
    """Draw and check the figures ``ids`` from the runs in ``out``; write figures.json and the gallery.

    ``outcomes`` are keyed by ``<owner figure>/<run>``; ``runs_wall`` is the time the runs took
    and ``started`` the ``time.perf_counter()`` of the start (for the total). Returns the
    figures.json content.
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
    (out / FIGURES_JSON).write_text(json.dumps(data, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    write_gallery(out, data)
    return data


def build_figures(out: Path, only: Sequence[str] | None = None, workers: int | None = None, quick: bool = False,
                  circuit: Path | None = None, quiet: bool = False, overlays: Sequence[Path] = (),
                  scheduler: str | None = None) -> dict[str, Any]:
    """Build the chosen figures into ``out``; return the figures.json content.

    ``overlays`` are applied on top of every figure's experiment (each run keeps its figure's
    settings); ``scheduler`` runs the runs on a Dask cluster instead of ``workers`` processes.
    """
    from nwn.run.settings import default_circuit

    wall0 = time.perf_counter()
    circuit = circuit or default_circuit()
    catalog = load_checked_catalog(circuit)
    ids = select_figures(catalog, only)
    out.mkdir(parents=True, exist_ok=True)
    plans = plan_runs(catalog, circuit, ids, quick, overlays)
    on = f" with {', '.join(Path(o).name for o in overlays)}" if overlays else ""
    _say(quiet, f"nwn figures: {len(ids)} figure(s), {len(plans)} run(s){on}{' (quick)' if quick else ''} -> {out}")
    runs_wall0 = time.perf_counter()
    outcomes = execute(jobs_for(plans, out), workers, quiet, scheduler=scheduler)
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
