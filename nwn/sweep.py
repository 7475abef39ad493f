"""``nwn sweep``: one experiment over a list (or grid) of parameter values, tabulated.

A hypothesis is usually "what if this gain were different": the sweep runs the experiment once
per value, keeps every run directory (so each row can be re-analysed and plotted), and writes
``results.csv`` / ``results.md`` with the per-leg burst periods and phases of each run.

``--param NAME=V1,V2,...`` sweeps a global parameter (passed like ``--set``);
``--param NAME[FL,FR]=V1,...`` sets an instance parameter for the chosen legs (the other legs
keep their value), through a small overlay written into ``DIR/overlays/``. Several ``--param``
options form a grid, or are varied together with ``--zip``.
"""

from __future__ import annotations

import argparse
import itertools
import re
import shlex
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import yaml

from analysis.run_dir import check_target
from nwn_dsl.errors import CircuitError, Location, suggest

from .cli.common import config_from_args
from .experiment import ExperimentConfig, resolve_run, run_experiment
from .manifest import command_line
from .sweep_table import markdown, summary_row, write_csv

_HERE = Location("nwn sweep")
_PARAM = re.compile(r"^\s*(?P<name>[A-Za-z_][\w.]*)\s*(?:\[(?P<legs>[^\]]*)\])?\s*=(?P<values>.*)$")
RESULTS_CSV = "results.csv"
RESULTS_MD = "results.md"
OVERLAY_DIR = "overlays"


@dataclass(frozen=True)
class SweepParam:
    """One swept parameter: a global one (``legs`` empty) or an instance column for ``legs``."""

    name: str
    legs: tuple[str, ...]
    values: tuple[float, ...]

    @property
    def label(self) -> str:
        return f"{self.name}[{','.join(self.legs)}]" if self.legs else self.name

    @property
    def slug(self) -> str:
        """The label as a file-name part."""
        return f"{self.name}.{'-'.join(self.legs)}" if self.legs else self.name


def parse_param(text: str) -> SweepParam:
    """``NAME=0,0.1`` (a global param) or ``NAME[FL,FR]=0,1`` (an instance param of those legs).

    Raises CircuitError on bad input.
    """
    m = _PARAM.match(text)
    if not m:
        raise CircuitError(f"--param expects NAME=V1,V2,... or NAME[LEG,...]=V1,..., got '{text}'", _HERE)
    legs = tuple(leg.strip() for leg in (m["legs"] or "").split(",") if leg.strip())
    if m["legs"] is not None and not legs:
        raise CircuitError(f"--param {m['name']}: empty leg list in '{text}'", _HERE)
    items = [v.strip() for v in m["values"].split(",")]
    if not items or any(not v for v in items):
        raise CircuitError(f"--param {m['name']}: empty value in '{m['values']}'", _HERE)
    try:
        values = tuple(float(v) for v in items)
    except ValueError:
        bad = next(v for v in items if not _is_number(v))
        raise CircuitError(f"--param {m['name']}: '{bad}' is not a number", _HERE) from None
    if len(set(values)) != len(values):
        raise CircuitError(f"--param {m['name']}: repeated value in '{m['values']}'", _HERE)
    return SweepParam(m["name"], legs, values)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def check_params(params: list[SweepParam], compiled) -> None:
    """Every swept name must exist (global, or instance parameter with known legs); all problems at once."""
    problems: list[str] = []
    instance_params = compiled.graph.graph.get("instance_params", {})
    instances = list(instance_params)
    columns = set(next(iter(instance_params.values()), {}))
    for p in params:
        if not p.legs and p.name not in compiled.params:
            hint = " (an instance parameter: give the legs, NAME[FL,FR]=...)" if p.name in columns else \
                suggest(p.name, compiled.params)
            problems.append(f"--param: unknown global parameter '{p.name}'{hint}")
        if p.legs:
            if p.name not in columns:
                problems.append(f"--param: unknown instance parameter '{p.name}'{suggest(p.name, columns)}")
            unknown = [leg for leg in p.legs if leg not in instances]
            if unknown:
                problems.append(f"--param {p.name}: unknown leg(s) {', '.join(unknown)}; legs: {', '.join(instances)}")
    if len({p.label for p in params}) != len(params):
        problems.append("--param: the same parameter is swept twice")
    if problems:
        raise CircuitError("; ".join(problems), _HERE)


def grid(params: list[SweepParam], zipped: bool) -> list[tuple[float, ...]]:
    """The points of the sweep: the cartesian product, or the values side by side with ``zipped``."""
    if zipped:
        lengths = {len(p.values) for p in params}
        if len(lengths) != 1:
            raise CircuitError("--zip: every --param needs the same number of values", _HERE)
        return list(zip(*(p.values for p in params)))
    return list(itertools.product(*(p.values for p in params)))


def point_name(index: int, params: list[SweepParam], point: tuple[float, ...]) -> str:
    """Run-directory name of one point, e.g. ``03_R5ch=0.3``."""
    return f"{index:02d}_" + "_".join(f"{p.slug}={v:g}" for p, v in zip(params, point))


def instance_overlay(params: list[SweepParam], point: tuple[float, ...], compiled, name: str) -> dict | None:
    """The overlay that sets the point's instance parameters (None if all swept params are global)."""
    columns: dict[str, list[float]] = {}
    table = compiled.graph.graph.get("instance_params", {})
    for p, value in zip(params, point):
        if not p.legs:
            continue
        column = columns.setdefault(p.name, [float(table[leg][p.name]) for leg in table])
        for leg in p.legs:
            column[list(table).index(leg)] = float(value)
    if not columns:
        return None
    return {"nwn": 1, "overlay": name, "description": "written by nwn sweep for one point of the sweep",
            "instances": {"params": columns}}


def point_config(base: ExperimentConfig, params: list[SweepParam], point: tuple[float, ...], compiled,
                 name: str, out: Path) -> ExperimentConfig:
    """``base`` with the point's global values added to its parameters and its instance overlay appended."""
    values = dict(base.params)
    values.update({p.name: float(v) for p, v in zip(params, point) if not p.legs})
    overlays = list(base.overlays)
    overlay = instance_overlay(params, point, compiled, name)
    if overlay is not None:
        folder = out / OVERLAY_DIR
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{name}.yaml"
        path.write_text(yaml.safe_dump(overlay, sort_keys=False), encoding="utf-8")
        overlays.append(path)
    return replace(base, params=values, overlays=overlays)


def _base_config(ns: argparse.Namespace) -> ExperimentConfig:
    try:
        return config_from_args(ns)
    except CircuitError as exc:
        raise CircuitError("; ".join(p.message for p in exc.problems), _HERE) from None


def _run_point(config: ExperimentConfig, path: Path, ns: argparse.Namespace) -> dict[str, Any]:
    try:
        _, _, summary = run_experiment(config, path, force=ns.force, quiet=True)
    except FloatingPointError as exc:
        raise CircuitError(f"{path.name}: {exc}", _HERE) from None
    return summary


def run_sweep(ns: argparse.Namespace) -> int:
    """Run every point, write the run directories and the results table; print the table."""
    params = [parse_param(text) for text in ns.param]
    base = _base_config(ns)
    compiled, settings = resolve_run(base)
    check_params(params, compiled)
    points = grid(params, ns.zip)
    out = Path(ns.out)
    names = [point_name(i, params, point) for i, point in enumerate(points)]
    for name in names:
        check_target(out / name, ns.force)
    for table in (RESULTS_CSV, RESULTS_MD):
        if (out / table).exists() and not ns.force:
            raise CircuitError(f"{out / table} already exists (use --force to replace it)", _HERE)
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    for name, point in _progress(list(zip(names, points)), ns.quiet):
        config = point_config(base, params, point, compiled, name, out)
        summary = _run_point(config, out / name, ns)
        row: dict[str, Any] = {"run": name, **{p.label: v for p, v in zip(params, point)}}
        rows.append({**row, **summary_row(summary, ns.metric)})
    write_csv(rows, out / RESULTS_CSV)
    table = markdown(rows)
    header = (f"# nwn sweep: {ns.experiment or 'no experiment'}\n\n"
              f"Command: `{shlex.join(command_line())}`\n\n"
              f"Circuit {base.circuit}; overlays: {', '.join(str(o) for o in base.overlays) or 'none'}; "
              f"{settings.duration:g} s per run, body {settings.body}. Periods (s) and phases (cycles, relative to FL, "
              f"and right relative to left per segment) of the depressor bursts (MN > 0).\n\n")
    (out / RESULTS_MD).write_text(header + table, encoding="utf-8")
    if not ns.quiet:
        print(table, end="")
    print(f"sweep: {len(rows)} runs in {out}; table: {out / RESULTS_CSV}, {out / RESULTS_MD}")
    return 0


def _progress(items: list, quiet: bool):
    if quiet:
        return items
    from tqdm import tqdm

    return tqdm(items, unit="run", desc="sweep", leave=False)
