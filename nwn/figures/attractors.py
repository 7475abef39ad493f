"""Attractor map of the tetrapod versions: which swing prolongations switch the walk's version.

Each point of the map is one run with one slot of the circuit's swing prolongation set (its
global parameters, named by the ``disturbance:`` block of ``attractor_map.yaml``; the mechanism
is ``circuits/neurowalknet/swing_disturbance.yaml``): the first swing of one leg after an onset
time is held for a duration. Per velocity one undisturbed run gives the baseline version;
a disturbed run whose last cycles walk in the other named version *switched* it. The
records go to ``attractors.json``; :func:`analysis.attractor_plot.plot_attractor_map` draws
them. ``studies/attractor_map.py`` is the command line.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from nwn.errors import UsageError
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import RunSpec
from nwn_dsl.errors import Location

__all__ = [
    "ATTRACTOR_MAP",
    "Disturbance",
    "MapFile",
    "MapSpec",
    "load_map_spec",
    "outcome",
    "run_map",
    "run_map_of_circuit",
]

#: The map's grid, beside the circuit file.
ATTRACTOR_MAP = "attractor_map.yaml"

RESULTS_NAME = "attractors.json"
SCHEMA = "nwn.figures.attractors/1"
_HERE = Location("attractor map")


class Disturbance(BaseModel):
    """The circuit's names for one swing-prolongation slot (``disturbance:`` of ``attractor_map.yaml``).

    Attributes
    ----------
    leg_param, after_param, by_param : str
        The global parameters that choose the leg (by its number), the onset time and the hold (s).
    leg_number : str
        The instance parameter that numbers the legs.
    onset_unit : str
        The unit of each leg that latches when the hold began (0: never).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    leg_param: str
    after_param: str
    by_param: str
    leg_number: str
    onset_unit: str

    def params(self, leg_number: int, after: float, by: float) -> dict[str, float]:
        """The global parameters that hold the first swing of leg ``leg_number`` after ``after`` s for ``by`` s.

        Examples
        --------
        >>> slot = Disturbance(leg_param="p_leg", after_param="p_after", by_param="p_by", leg_number="n",
        ...                    onset_unit="p.onset")
        >>> slot.params(3, 8, 1)
        {'p_leg': 3.0, 'p_after': 8.0, 'p_by': 1.0}
        """
        return {self.leg_param: float(leg_number), self.after_param: float(after), self.by_param: float(by)}

    def leg_numbers(self, compiled) -> dict[str, int]:
        """Leg name → its number in the compiled circuit (how the slot selects a leg)."""
        table = compiled.instance_params
        numbers = {leg: int(p[self.leg_number]) for leg, p in table.items() if self.leg_number in p}
        if not numbers:
            raise UsageError(f"the circuit has no instance parameter '{self.leg_number}'", _HERE)
        return numbers


@dataclass(frozen=True)
class MapSpec:
    """The grid of one attractor map: velocities × legs × onsets × durations, and how each run is made.

    Attributes
    ----------
    velocities, legs, onsets, durations : tuple
        The grid's axes (mV, disturbed legs, s, s).
    base : RunSpec
        The undisturbed run.
    disturbance : Disturbance
        The prolongation slot the runs set (``attractor_map.yaml``'s ``disturbance``).
    run_duration : float
    cycles : float
        Step cycles over which the final version is read.
    """

    velocities: tuple[float, ...]
    legs: tuple[str, ...]
    onsets: tuple[float, ...]
    durations: tuple[float, ...]
    base: RunSpec
    disturbance: Disturbance
    run_duration: float = 60.0
    cycles: float = 1.5

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"velocities": list(self.velocities), "legs": list(self.legs),
                               "onsets": list(self.onsets), "durations": list(self.durations),
                               "run_duration": self.run_duration, "cycles": self.cycles,
                               "prolongation": self.disturbance.model_dump()}
        out["base"] = {"circuit": str(self.base.circuit), "overlays": [str(o) for o in self.base.overlays],
                       "params": dict(self.base.params), "body": self.base.body, "posture": self.base.posture,
                       "seed": self.base.seed, "physics_dt": self.base.physics_dt}
        return out


class MapFile(BaseModel):
    """``attractor_map.yaml``: the grid of the map and how long each run is; validated strictly.

    Attributes
    ----------
    velocities, legs, onsets, durations : list
    run_duration, cycles : float
    posture : str
    disturbance : Disturbance
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    velocities: list[float] = Field(min_length=1)
    legs: list[str] = Field(min_length=1)
    onsets: list[float] = Field(min_length=1)
    durations: list[float] = Field(min_length=1)
    run_duration: float = Field(gt=0)
    cycles: float = Field(gt=0)
    posture: str
    disturbance: Disturbance


def load_map_spec(circuit: Path) -> MapSpec:
    """The map of ``attractor_map.yaml`` beside ``circuit``.

    Raises
    ------
    CircuitError
        The file is missing or invalid (every problem located).
    """
    from nwn_dsl.documents import load_document

    grid = load_document(circuit.parent / ATTRACTOR_MAP, MapFile, "attractor map grid")
    return MapSpec(velocities=tuple(grid.velocities), legs=tuple(grid.legs), onsets=tuple(grid.onsets),
                   durations=tuple(grid.durations), base=RunSpec(circuit=circuit, posture=grid.posture),
                   disturbance=grid.disturbance, run_duration=grid.run_duration, cycles=grid.cycles)


def run_map_of_circuit(circuit: Path, out: Path, workers: int | None = None) -> tuple[dict[str, Any], list[Path]]:
    """Run (or reuse) the attractor map of a circuit and draw it (``nwn figures --attractors``).

    Parameters
    ----------
    circuit : pathlib.Path
        Its folder holds ``attractor_map.yaml``.
    out : pathlib.Path
        Runs go under ``out/runs/attractors``; ``out/attractors.png``/``.svg`` are drawn.
    workers : int, optional

    Returns
    -------
    (dict, list of pathlib.Path)
        The map's records and the drawn files.

    Raises
    ------
    CircuitError
        ``attractor_map.yaml`` is missing or invalid.
    """
    import os

    from analysis.attractor_plot import plot_attractor_map

    result = run_map(load_map_spec(circuit), out / "runs" / "attractors", workers=workers or os.cpu_count() or 1)
    files = plot_attractor_map(result["records"], out / "attractors", baseline=result["baseline"],
                               leg_order=result.get("leg_order"))
    return result, files


def outcome(final: str, baseline: str, names: Sequence[str]) -> str:
    """What a disturbance did to the tetrapod version.

    Parameters
    ----------
    final : str
        The version at the end of the disturbed run.
    baseline : str
        The undisturbed run's version.
    names : sequence of str
        The two versions' names.

    Returns
    -------
    str
        ``"kept"`` (same version as undisturbed), ``"switched"`` (the other one) or ``"undecided"``.

    Examples
    --------
    >>> outcome("D3+D4", "D1+D2", ["D1+D2", "D3+D4"]), outcome("both", "D1+D2", ["D1+D2", "D3+D4"])
    ('switched', 'undecided')
    """
    if final == baseline:
        return "kept"
    if final in names and baseline in names:
        return "switched"
    return "undecided"


def _point_dir(out: Path, velocity: float, leg: str | None, after: float, by: float) -> Path:
    name = "undisturbed" if leg is None else f"{leg}_after{after:g}_by{by:g}"
    return out / "runs" / f"{velocity:g}mV" / name


def _versions(run_path: Path, cycles: float) -> dict[str, Any]:
    from analysis.run_dir import load_run
    from analysis.tetrapod_version import tetrapod_pairings, version_report

    run = load_run(run_path)
    report = version_report(run.get("swing"), run.t, run.legs, tetrapod_pairings(run.topology), cycles=cycles)
    held = None
    units = run.get("units")
    if units is not None and run.unit_names:
        values = units[-1]
        onsets = [float(v) for v in values if v > 0]
        held = onsets[0] if onsets else None
    return {"final": report["final"], "switches": report["switches"], "held_at": held,
            "names": list(report["pairs"])}


def _complete(path: Path) -> bool:
    """A run directory that is there and verifies against its manifest (summary included)."""
    from analysis.manifest import Manifest
    from analysis.run_dir import SUMMARY_NAME, RunDirectoryError, read_manifest

    try:
        manifest = read_manifest(path)
    except RunDirectoryError:
        return False
    return isinstance(manifest, Manifest) and SUMMARY_NAME in manifest.files


def _run_one(job: tuple[RunSpec, str, float, bool]) -> tuple[str, dict[str, Any], float]:
    config, path, cycles, force = job
    start = time.perf_counter()
    target = Path(path)
    if force or not _complete(target):
        run_experiment(config, target, force=True, quiet=True)
    return path, _versions(target, cycles), time.perf_counter() - start


def _jobs(spec: MapSpec, out: Path, numbers: dict[str, int], force: bool) -> list[tuple[dict[str, Any], tuple]]:
    from simulate.runner import Schedule

    jobs = []
    for velocity in spec.velocities:
        base = replace(spec.base, velocity=Schedule.parse(velocity), duration=spec.run_duration)
        path = _point_dir(out, velocity, None, 0, 0)
        jobs.append(({"velocity": velocity, "leg": None, "onset": None, "duration": 0.0},
                     (base, str(path), spec.cycles, force)))
        for leg in spec.legs:
            unit = f"{leg}.{spec.disturbance.onset_unit}"
            for after in spec.onsets:
                for by in spec.durations:
                    params = {**base.params, **spec.disturbance.params(numbers[leg], after, by)}
                    config = replace(base, params=params, record=[*base.record, unit])
                    path = _point_dir(out, velocity, leg, after, by)
                    jobs.append(({"velocity": velocity, "leg": leg, "onset": after, "duration": by},
                                 (config, str(path), spec.cycles, force)))
    return jobs


def run_map(spec: MapSpec, out: str | Path, workers: int = 1, force: bool = False,
            progress: bool = True) -> dict[str, Any]:
    """Run (or reuse) every point of ``spec`` under ``out/runs/`` and write ``out/attractors.json``.

    Parameters
    ----------
    spec
        The grid and the base configuration (circuit, overlays, body, posture).
    out
        Folder for the run directories and the results.
    workers
        Parallel processes (each run is one process's work; results do not depend on it).
    force
        Re-run points whose run directory is already complete (default: reuse them).
    progress
        Show a progress bar.

    Returns
    -------
    dict
        The content of ``attractors.json``: the spec, the per-velocity baseline, the legs in
        footfall order (``leg_order``, from the runs' topology), one record
        per disturbed run (``velocity, leg, onset, duration, held_at, final, outcome, run``)
        and the wall time.
    """
    from nwn_dsl import compile_circuit

    out = Path(out)
    compiled = compile_circuit(spec.base.circuit, [str(o) for o in spec.base.overlays], spec.base.params or None)
    numbers = spec.disturbance.leg_numbers(compiled)
    unknown = [leg for leg in spec.legs if leg not in numbers]
    if unknown:
        raise UsageError(f"unknown leg(s) {', '.join(unknown)}; legs: {', '.join(numbers)}", _HERE)
    jobs = _jobs(spec, out, numbers, force)
    started = time.perf_counter()
    results: dict[str, tuple[dict[str, Any], float]] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), unit="run", desc="attractor map", leave=False)
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for path, versions, seconds in pool.map(_run_one, [job for _, job in jobs]):
                results[path] = (versions, seconds)
                if bar is not None:
                    bar.update()
    else:
        for _, job in jobs:
            path, versions, seconds = _run_one(job)
            results[path] = (versions, seconds)
            if bar is not None:
                bar.update()
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - started
    baseline: dict[str, str] = {}
    records: list[dict[str, Any]] = []
    for point, job in jobs:
        versions, seconds = results[job[1]]
        if point["leg"] is None:
            baseline[f"{point['velocity']:g}"] = versions["final"]
    for point, job in jobs:
        versions, seconds = results[job[1]]
        if point["leg"] is None:
            continue
        base_version = baseline[f"{point['velocity']:g}"]
        records.append({**point, "held_at": versions["held_at"], "final": versions["final"],
                        "baseline": base_version, "outcome": outcome(versions["final"], base_version,
                                                                     versions["names"]),
                        "switches": versions["switches"], "run": str(Path(job[1]).relative_to(out)),
                        "seconds": round(seconds, 2)})
    from analysis.run_dir import load_run

    first = next(job for point, job in jobs if point["leg"] is None)
    leg_order = load_run(first[1]).topology.plot_order()
    result = {"schema": SCHEMA, "spec": spec.to_dict(), "baseline": baseline, "leg_order": leg_order,
              "records": records,
              "n_runs": len(jobs), "workers": workers, "wall_time_s": round(wall, 1)}
    out.mkdir(parents=True, exist_ok=True)
    (out / RESULTS_NAME).write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return result
