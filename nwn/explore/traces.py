"""A run's recorded unit traces, by flat unit name, small enough for a page.

A run directory records units in two ways: the circuit's recordings whose signals are unit
lists (``mn: [alpha.pro.mn, ...]`` → ``trace.npz['mn'][t, instance, k]``), and the units of
``nwn run --record`` (``units``/``unit_names``). Signals that are expressions (``swing``) are
not one unit's trace and are left out. Long traces are cut into :data:`MAX_BINS` bins, each
kept as its minimum and maximum, so that bursts and spikes survive the reduction.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np

__all__ = ["MAX_BINS", "unit_traces"]

#: At most this many bins (each a min and a max) per trace.
MAX_BINS = 400


def _numbers(values: np.ndarray) -> list[float | None]:
    """4 significant digits; a value that is not finite is null (JSON has no NaN)."""
    return [float(f"{x:.4g}") if np.isfinite(x) else None for x in values]


def _compact(values: np.ndarray) -> dict:
    """``{"v": [...]}`` for a short trace, else ``{"lo": [...], "hi": [...]}`` per bin."""
    values = np.asarray(values, dtype=np.float64)
    if values.size <= 2 * MAX_BINS:
        return {"v": _numbers(values)}
    edges = np.linspace(0, values.size, MAX_BINS + 1).astype(int)
    return {"lo": _numbers(np.minimum.reduceat(values, edges[:-1])),
            "hi": _numbers(np.maximum.reduceat(values, edges[:-1]))}


def unit_traces(run_dir: str | Path, G: nx.MultiDiGraph) -> dict:
    """``{"run": name, "t0": s, "t1": s, "units": {flat name: compact trace}}`` of a run directory.

    Raises
    ------
    analysis.run_dir.RunDirectoryError
        When the folder is not a complete, readable run directory.
    """
    from analysis import load_run

    run = load_run(run_dir)
    series: dict[str, dict] = {}
    recordings = G.graph.get("recordings") or {}
    for name, spec in (recordings.get("signals") or {}).items():
        arr = run.get(name)
        if "units" not in spec or arr is None or arr.ndim != 3:
            continue
        for i, instance in enumerate(run.legs):
            for k, unit in enumerate(spec["units"]):
                flat = f"{instance}.{unit}"
                if flat in G and i < arr.shape[1] and k < arr.shape[2]:
                    series[flat] = {**_compact(arr[:, i, k]), "source": f"{name}[{instance}, {k}]"}
    values = run.get("units")
    if values is not None:
        for k, unit in enumerate(run.unit_names):
            if unit in G:
                series[unit] = {**_compact(values[:, k]), "source": "recorded units (--record)"}
    t = run.t
    return {"run": Path(run_dir).name, "t0": float(t[0]) if t.size else 0.0,
            "t1": float(t[-1] + run.dt) if t.size else 0.0, "units": series}
