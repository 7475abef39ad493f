"""``nwn compare A B``: two runs, or two ensembles of runs, side by side.

A side is a run directory (``manifest.json`` + ``trace.npz``) or a sweep folder, i.e. a folder
whose sub-directories are run directories (an ensemble).  Every run is reduced to the metrics
of :mod:`analysis.compare`; an ensemble is described by mean ± sd, and the difference B − A
gets a seeded 95 % bootstrap interval.  The result is a table on stdout, ``DIR/compare.json``
and ``DIR/compare.png`` / ``.svg`` (footfall of A above B, and the differences).
"""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from analysis.atomic import atomic_write_text
from analysis.compare import DEFAULT_BOOTSTRAP, Bootstrap, RunMetrics, describe, difference, run_metrics
from analysis.jsonable import jsonable
from analysis.run_dir import MANIFEST_NAME, TRACE_NAME, Run, RunDirectoryError, load_run
from analysis.window import AnalysisWindowError
from nwn.errors import UsageError
from nwn_dsl.errors import Location, display_path

__all__ = ["SCHEMA", "Side", "compare", "format_table", "load_side"]

SCHEMA = "nwn.compare/1"
COMPARE_JSON = "compare.json"
COMPARE_STEM = "compare"
_HERE = Location("nwn compare")


@dataclass
class Side:
    """One side of a comparison.

    Attributes
    ----------
    path : pathlib.Path
    kind : str
        ``"run"`` or ``"ensemble"`` (a sweep folder).
    runs : list of Run
    metrics : list of RunMetrics
        One per run.
    legs : tuple of str
    """

    path: Path
    kind: str
    runs: list[Run]
    metrics: list[RunMetrics]

    @property
    def legs(self) -> tuple[str, ...]:
        return self.runs[0].legs


def _is_run(path: Path) -> bool:
    return (path / MANIFEST_NAME).is_file() and (path / TRACE_NAME).is_file()


def _load(path: Path) -> Run:
    try:
        run = load_run(path)
    except RunDirectoryError as exc:
        raise UsageError(str(exc), _HERE) from None
    if run.get("swing") is None:
        raise UsageError(f"{display_path(path)}: run has no 'swing' array to compare", _HERE)
    return run


def load_side(path: str | Path, t_start: float | None = None) -> Side:
    """Load a run directory or a sweep folder and compute the metrics of each run.

    Parameters
    ----------
    path : str or pathlib.Path
    t_start : float, optional
        Analysis-window start (s); default: the analysis default.

    Returns
    -------
    Side

    Raises
    ------
    UsageError
        ``path`` is neither a run directory nor a folder of them, or the runs of an ensemble
        have different legs.

    Examples
    --------
    >>> side = load_side("tests/data/walk_small")
    >>> side.kind, len(side.runs), side.legs
    ('run', 1, ('FL', 'FR', 'ML', 'MR', 'HL', 'HR'))
    """
    p = Path(path)
    if not p.is_dir():
        raise UsageError(f"{display_path(p)}: no such run directory or sweep folder", _HERE)
    if _is_run(p):
        runs, kind = [_load(p)], "run"
    else:
        members = sorted(d for d in p.iterdir() if d.is_dir() and _is_run(d))
        if not members:
            raise UsageError(f"{display_path(p)}: neither a run directory (manifest.json + trace.npz) "
                               f"nor a sweep folder of run directories", _HERE)
        runs, kind = [_load(d) for d in members], "ensemble"
        odd = [r for r in runs if r.legs != runs[0].legs]
        if odd:
            raise UsageError(f"{display_path(p)}: runs with different legs ({display_path(odd[0].path)}: "
                             f"{', '.join(odd[0].legs)}; {display_path(runs[0].path)}: {', '.join(runs[0].legs)})",
                             _HERE)
    try:
        metrics = [run_metrics(r, t_start) for r in runs]
    except AnalysisWindowError as exc:
        raise UsageError(f"{display_path(p)}: {exc}", _HERE) from None
    return Side(path=p, kind=kind, runs=runs, metrics=metrics)


def _side_info(side: Side) -> dict[str, Any]:
    return {"path": str(side.path), "kind": side.kind, "n_runs": len(side.runs),
            "runs": [str(r.path) for r in side.runs], "legs": list(side.legs)}


def compare(a: Side, b: Side, bootstrap: Bootstrap = DEFAULT_BOOTSTRAP) -> dict[str, Any]:
    """The comparison of two sides as a JSON-ready dict (compare.json).

    Parameters
    ----------
    a, b : Side
    bootstrap : Bootstrap, optional
        Resamples, seed and level of the intervals of B − A (ensembles only).

    Returns
    -------
    dict
        ``schema``, ``a``, ``b``, ``bootstrap`` and ``metrics``: per metric A, B and B − A with its
        interval; circular means and differences for phases.

    Raises
    ------
    UsageError
        The sides have different legs.

    Examples
    --------
    >>> side = load_side("tests/data/walk_small")
    >>> result = compare(side, side)
    >>> {m["difference"]["value"] for m in result["metrics"] if m["name"] == "net speed"}
    {0.0}
    """
    if a.legs != b.legs:
        raise UsageError(f"the two sides have different legs: A {', '.join(a.legs)}; B {', '.join(b.legs)}", _HERE)
    names = [m.name for m in a.metrics[0].metrics]
    kinds = {m.name: m for m in a.metrics[0].metrics}
    rows = []
    for i, name in enumerate(names):
        metric = kinds[name]
        va = [rm.values.get(name, math.nan) for rm in a.metrics]
        vb = [rm.values.get(name, math.nan) for rm in b.metrics]
        rows.append({
            "name": name, "unit": metric.unit, "circular": metric.circular,
            "a": {**describe(va, metric.circular), "values": va},
            "b": {**describe(vb, metric.circular), "values": vb},
            "difference": difference(va, vb, metric.circular, bootstrap, stream=i),
        })
    classes = {key: dict(sorted(Counter(rm.gait_class for rm in side.metrics).items()))
               for key, side in (("a", a), ("b", b))}
    return jsonable({
        "schema": SCHEMA,
        "a": _side_info(a),
        "b": _side_info(b),
        "bootstrap": asdict(bootstrap),
        "difference": "B - A",
        "gait_class": classes,
        "metrics": rows,
    })


def _value_text(stats: dict[str, Any], n_runs: int, unit: str) -> str:
    mean = stats.get("mean")
    if mean is None:
        return "-"
    digits = ".3f" if unit != "m/s" else ".4f"
    if n_runs == 1:
        return format(mean, digits)
    return f"{mean:{digits}} ± {stats['sd']:{digits}} ({stats['n']})"


def _diff_text(diff: dict[str, Any], unit: str) -> str:
    value = diff.get("value")
    if value is None:
        return "-"
    digits = "+.3f" if unit != "m/s" else "+.4f"
    ci = diff.get("ci")
    return f"{value:{digits}}" + (f" [{ci[0]:{digits}}, {ci[1]:{digits}}]" if ci else "")


def _class_text(counts: dict[str, int]) -> str:
    total = sum(counts.values())
    if total == 1:
        return next(iter(counts))
    return ", ".join(f"{k} {v}/{total}" for k, v in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def format_table(result: dict[str, Any]) -> str:
    """The comparison as a fixed-width table: metric, A, B, B − A [95 % interval].

    Parameters
    ----------
    result : dict
        :func:`compare`'s result.

    Returns
    -------
    str
    """
    a, b = result["a"], result["b"]
    level = round(100 * result["bootstrap"]["level"])
    lines = [f"A: {a['path']} ({a['kind']}, {a['n_runs']} run{'s' * (a['n_runs'] != 1)})",
             f"B: {b['path']} ({b['kind']}, {b['n_runs']} run{'s' * (b['n_runs'] != 1)})"]
    header = ("metric", "A", "B", f"B - A [{level}% CI]")
    body = []
    for row in result["metrics"]:
        label = f"{row['name']} ({row['unit']})" if row["unit"] else row["name"]
        if row["name"] == "fell" and a["n_runs"] == b["n_runs"] == 1:
            cells = ["yes" if row[k]["mean"] else "no" if row[k]["mean"] is not None else "-" for k in ("a", "b")]
        else:
            cells = [_value_text(row[k], result[k]["n_runs"], row["unit"]) for k in ("a", "b")]
        body.append((label, *cells, _diff_text(row["difference"], row["unit"])))
    ga, gb = (result["gait_class"][k] for k in ("a", "b"))
    body.append(("gait class", _class_text(ga), _class_text(gb), "same" if ga == gb else "differs"))
    widths = [max(len(r[i]) for r in [header, *body]) for i in range(4)]
    for r in [header, *body]:
        lines.append("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths,
                                                                                                   strict=True))))
    lines.append("phases are circular (0..1); their difference is wrapped to -0.5..0.5")
    return "\n".join(lines)


def write_outputs(result: dict[str, Any], a: Side, b: Side, out: Path) -> list[Path]:
    """Write compare.json and compare.png / .svg into ``out``; return the paths."""
    from analysis.compare_plot import write_compare_figure

    out.mkdir(parents=True, exist_ok=True)
    written = write_compare_figure(a.runs[0], b.runs[0], display_path(a.runs[0].path), display_path(b.runs[0].path),
                                   result["metrics"], out / COMPARE_STEM)
    result["files"] = [p.name for p in written] + [COMPARE_JSON]
    text = json.dumps(result, indent=2, allow_nan=False) + "\n"
    written.append(atomic_write_text(out / COMPARE_JSON, text))
    return written
