"""Run summary: choose the applicable metrics, write summary.json and (when asked) plots.

Sections are included by what the trace actually contains, so the same entry
point serves walking and deafferented runs:

* ``gait`` whenever ``swing`` has any swing sample,
* ``body`` when the body moved or touched the ground (not a frozen run),
* ``deafferented`` whenever ``mn`` is recorded.
"""

from __future__ import annotations

import sys
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

from .body import DEFAULT_FALL_CRITERIA, FallCriteria, body_metrics
from .deafferented import (
    DEFAULT_IN_PHASE_TOLERANCE,
    DEFAULT_THRESHOLD,
    deafferented_metrics,
)
from .gait import DEFAULT_GAIT_TOLERANCES, GaitTolerances, gait_metrics, swing_onsets
from .jsonable import jsonable
from .run_dir import SUMMARY_NAME, Run, encode_json, load_run, record_files
from .sequence import ipsilateral_chains, ipsilateral_sequence
from .tetrapod_version import tetrapod_pairings, version_report
from .window import analysis_window

__all__ = ["FOOTFALL_STEM", "MOTOR_BURSTS_STEM", "SCHEMA", "analyze", "analyze_run", "summarize", "write_summary"]

#: Version tag of the summary.json layout.
SCHEMA = "nwn.analysis.summary/1"
#: Stems of the plots written by :func:`analyze`.
FOOTFALL_STEM = "footfall"
MOTOR_BURSTS_STEM = "motor_bursts"


def _run_info(run: Run) -> dict[str, Any]:
    info: dict[str, Any] = {
        "path": str(run.path),
        "n_samples": run.n_samples,
        "dt": run.dt,
        "duration": run.duration,
        "legs": list(run.legs),
    }
    info["seed"] = run.manifest.seed
    info["circuit_hash"] = run.manifest.circuit_hash
    return info


def summarize(
    run: Run,
    *,
    t_start: float | None = None,
    gait_tolerances: GaitTolerances = DEFAULT_GAIT_TOLERANCES,
    fall_criteria: FallCriteria = DEFAULT_FALL_CRITERIA,
    mn_threshold: float = DEFAULT_THRESHOLD,
    in_phase_tolerance: float = DEFAULT_IN_PHASE_TOLERANCE,
) -> dict[str, Any]:
    """The summary of one run over its analysis window (the content of summary.json).

    Sections are included by what the trace holds: ``gait`` when ``swing`` has a swing sample
    (with ``tetrapod_version`` and ``ipsilateral_sequence``), ``body`` when the body moved or
    touched the ground, ``deafferented`` when ``mn`` is recorded. docs/analysis.md describes
    every field.

    Parameters
    ----------
    run : Run
        A loaded (or in-memory, :func:`analysis.run_dir.make_run`) run.
    t_start : float, optional
        Analysis-window start, absolute s (default: :func:`analysis.window.default_t_start`).
    gait_tolerances : GaitTolerances, optional
    fall_criteria : FallCriteria, optional
    mn_threshold : float, optional
        Motor-neuron activity threshold (mV) of the burst metrics.
    in_phase_tolerance : float, optional
        Phase tolerance (cycles) of the deafferented "all in phase" flag.

    Returns
    -------
    dict
        ``schema``, ``kind`` (``walking``, ``deafferented`` or ``unknown``), ``run``, ``window``
        and the sections above; JSON-ready (NaN is None).

    Raises
    ------
    AnalysisWindowError
        ``t_start`` leaves fewer than two samples.

    Examples
    --------
    >>> from analysis.run_dir import load_run
    >>> summary = summarize(load_run("tests/data/walk_small"))
    >>> sections = sorted(k for k in summary if k in ("gait", "body", "deafferented"))
    >>> summary["kind"], summary["window"]["t_start"], sections
    ('walking', 0.76, ['body', 'deafferented', 'gait'])
    """
    win = analysis_window(run.t, t_start)
    sl = win.slice
    t = run.t[sl]
    swing = run.get("swing")
    mn = run.get("mn")
    pos = run.get("body_pos")
    walking = run.has_body_motion and pos is not None
    out: dict[str, Any] = {
        "schema": SCHEMA,
        "kind": "walking" if walking else ("deafferented" if mn is not None else "unknown"),
        "run": _run_info(run),
        "window": {"t_start": win.t_start, "t_end": win.t_end, "n_samples": win.stop - win.start},
    }
    if swing is not None and swing.any():
        out["gait"] = gait_metrics(swing[sl], t, run.topology, gait_tolerances)
        out["gait"]["tetrapod_version"] = version_report(
            swing, run.t, run.legs, tetrapod_pairings(run.topology), window=sl,
            min_synchrony=gait_tolerances.min_group_synchrony)
        out["gait"]["ipsilateral_sequence"] = ipsilateral_sequence(
            swing_onsets(swing[sl], t), run.legs, ipsilateral_chains(run.topology)
        )
    if walking:
        rpy = run.get("body_rpy")
        body = body_metrics(t, pos[sl], None if rpy is None else rpy[sl], fall_criteria)
        out["body"] = {**body.to_dict(), "fall_criteria": asdict(fall_criteria)}
    if mn is not None:
        report = deafferented_metrics(mn[sl], t, run.topology, threshold=mn_threshold)
        out["deafferented"] = report.to_dict(in_phase_tolerance)
    return jsonable(out)


def write_summary(summary: dict[str, Any], run_dir: str | Path) -> Path:
    """Write ``summary.json`` of a complete run atomically (strict JSON: no NaN) and record it in the manifest.

    Parameters
    ----------
    summary : dict
        As :func:`summarize` returns it.
    run_dir : str or pathlib.Path
        The run directory.

    Returns
    -------
    pathlib.Path
        The summary file.

    Raises
    ------
    RunDirectoryError
        ``run_dir`` is not a complete run directory.
    """
    record_files(run_dir, {SUMMARY_NAME: encode_json(summary)})
    return Path(run_dir) / SUMMARY_NAME


def analyze_run(run: Run, folder: str | Path | None = None, *, t_start: float | None = None,
                plots: bool = False) -> dict[str, Any]:
    """The summary of ``run``; with ``plots`` also its footfall and burst plots, written into ``folder``.

    Parameters
    ----------
    run:
        The run (loaded, or still in memory: :func:`analysis.run_dir.make_run`).
    folder:
        Where the plots go (default: the run's own folder).
    t_start:
        Analysis-window start in s; None is the default window (as for :func:`summarize`).
    plots:
        Draw the plots. Only then is matplotlib imported: a run or a sweep point that asks for
        no picture pays nothing for them.

    Returns
    -------
    dict
        The summary, with ``files`` listing the plot files written and ``summary.json`` (which
        the caller writes, last, so that its presence means the plots are complete).
        Plots show the whole run with a dashed line at the analysis-window start.
    """
    summary = summarize(run, t_start=t_start)
    written: list[Path] = []
    if plots:
        from .plots import footfall, motor_bursts

        where = Path(folder) if folder is not None else run.path
        mark = summary["window"]["t_start"]
        if run.get("swing") is not None:
            written += footfall(run, where / FOOTFALL_STEM, t_mark=mark)
        if run.get("mn") is not None:
            written += motor_bursts(run, where / MOTOR_BURSTS_STEM, t_mark=mark)
    summary["files"] = [p.name for p in written] + [SUMMARY_NAME]
    return summary


def analyze(
    path: str | Path, *, t_start: float | None = None, quiet: bool = False, plots: bool = True
) -> dict[str, Any]:
    """Summarise the run in ``path``, write its plots and summary.json there, and return the summary (``nwn analyze``).

    The new files are recorded in the manifest (size and SHA-256), written through temporary
    files, the manifest last.

    Parameters
    ----------
    path : str or pathlib.Path
        A complete run directory.
    t_start : float, optional
        Analysis-window start (s); default: the window the run was made with (the manifest's
        ``analysis.t_start``, from the experiment's ``run:`` block), else
        :func:`analysis.window.default_t_start`.
    quiet : bool, optional
        Do not list the written files on stderr.
    plots : bool, optional
        Also draw ``footfall.png``/``.svg`` and ``motor_bursts.png``/``.svg``.

    Returns
    -------
    dict
        The summary, its ``files`` naming what was written.

    Raises
    ------
    RunDirectoryError
        Not a complete run directory (a file missing or changed).
    AnalysisWindowError
        ``t_start`` leaves fewer than two samples.
    """
    run = load_run(path)
    if t_start is None:
        t_start = run.manifest.analysis.t_start
    with tempfile.TemporaryDirectory(prefix=".nwn-analyze-", dir=run.path) as scratch:
        summary = analyze_run(run, scratch, t_start=t_start, plots=plots)
        files = {name: (Path(scratch) / name).read_bytes() for name in summary["files"] if name != SUMMARY_NAME}
    record_files(run.path, {**files, SUMMARY_NAME: encode_json(summary)}, run.manifest)
    written = [run.path / name for name in summary["files"]]
    if not quiet:
        print(f"analysis: wrote {', '.join(str(p) for p in written)}", file=sys.stderr)
    return summary
