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
from .runs import RunOutcome, execute, plan_runs, run_dir

__all__ = ["FAMILIES", "FIGURES_JSON", "build_figures", "select_figures"]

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


def _previous(path: Path, quick: bool) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if data.get("schema") != SCHEMA or bool(data.get("quick")) != quick:
        return {}
    return dict(data.get("figures") or {})


def build_figures(out: Path, only: Sequence[str] | None = None, workers: int | None = None, quick: bool = False,
                  circuit: Path | None = None, quiet: bool = False) -> dict[str, Any]:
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
    """
    from nwn.run.settings import default_circuit

    wall0 = time.perf_counter()
    circuit = circuit or default_circuit()
    catalog = load_catalog(catalog_path(circuit))
    for fig_id, entry in catalog.figures.items():
        if entry.family not in FAMILIES:
            raise UsageError(f"figure {fig_id}: unknown family '{entry.family}'; families: "
                               f"{', '.join(FAMILIES)}", _HERE)
    ids = select_figures(catalog, only)
    out.mkdir(parents=True, exist_ok=True)
    plans = plan_runs(catalog, circuit, ids, quick)
    _say(quiet, f"nwn figures: {len(ids)} figure(s), {len(plans)} run(s){' (quick)' if quick else ''} -> {out}")
    runs_wall0 = time.perf_counter()
    outcomes = execute(plans, out, workers, quiet)
    runs_wall = time.perf_counter() - runs_wall0
    figures = _previous(out / FIGURES_JSON, quick)
    for fig_id in ids:
        entry = catalog.figures[fig_id]
        ctx = FigureContext(fig_id, entry, catalog, out, quick, outcomes)
        result = FAMILIES[entry.family](ctx)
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
        "command": "nwn figures" + (f" --only {','.join(ids)}" if only else "") + (" --quick" if quick else ""),
        "wall_s": {"runs": round(runs_wall, 1), "total": round(time.perf_counter() - wall0, 1)},
        "run_status": {k: o.status for k, o in sorted(outcomes.items())},
        "figures": ordered,
    }
    (out / FIGURES_JSON).write_text(json.dumps(data, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    write_gallery(out, data)
    _say(quiet, f"wrote {out / FIGURES_JSON} and {out / 'index.html'} in {data['wall_s']['total']:.0f} s")
    return data


def _rounded(measured: dict[str, Any]) -> dict[str, Any]:
    from .base import rounded

    return rounded(measured)


def _say(quiet: bool, text: str) -> None:
    if not quiet:
        print(text, file=sys.stderr)
