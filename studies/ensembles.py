"""Robustness to the start configuration: ensembles of random start postures per condition.

The paper claims the walking patterns do not depend on the start configuration.  For each
condition this script runs ``nwn run --posture random --seed K`` for K = 0..N-1 (under
``nice``, two at a time), then tabulates per condition the gait classes, the ipsilateral swing
sequences, falls, the signed net speed and the phase-locking time
(:func:`analysis.convergence.convergence_time`, in cycles of the first leg of the trace).
Each condition folder is a sweep-like folder
of run directories, so two of them can be compared with ``nwn compare``.  Existing runs are
kept (delete a run directory to redo it), so an interrupted study resumes.

    .venv/bin/python studies/ensembles.py --out runs/ensembles [--seeds 16] [--only forward30 ...]

docs/experiments.md ("Hypotheses: start configurations and inverted backward rules") quotes
its output.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from analysis.compare import run_metrics
from analysis.convergence import convergence_time
from analysis.run_dir import load_run
from nwn_dsl.library import library_path

INVERTED = library_path("neurowalknet/hypotheses/backward_inverted_rules.yaml")
#: Condition name → (nwn run arguments, simulated seconds).
CONDITIONS: dict[str, tuple[list[str], float]] = {
    "forward50": (["--velocity", "50"], 40.0),
    "forward30": (["--velocity", "30"], 40.0),
    "forward15": (["--velocity", "15"], 60.0),
    "backward30": (["--experiment", "backward", "--velocity", "30"], 50.0),
    "backward30_inverted": (["--experiment", "backward", "--velocity", "30", "-o", str(INVERTED)], 50.0),
}
#: Reference cycles that define a run's final pattern: slow walks (a 14 s period at 15 mV)
#: make only four or five steps in a run of the length used here.
FINAL_CYCLES = 2


def run_one(name: str, seed: int, out: Path, nwn: str) -> tuple[str, int, float]:
    """One ``nwn run`` of condition ``name`` from random posture ``seed``; returns the wall time."""
    args, duration = CONDITIONS[name]
    target = out / name / f"seed{seed:02d}"
    if (target / "summary.json").is_file():
        return name, seed, 0.0
    cmd = ["nice", "-n", "10", nwn, "run", *args, "--posture", "random", "--seed", str(seed),
           "--duration", f"{duration:g}", "--out", str(target), "--quiet", "--force"]
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return name, seed, time.perf_counter() - start


def _sequence_label(gait: dict) -> str:
    """``HMF`` / ``FMH`` when every side has that dominant order (chains run posterior to
    anterior), ``undecided`` when no side has one (e.g. a tripod), else ``mixed``."""
    orders = set()
    for seq in (gait.get("ipsilateral_sequence") or {}).values():
        dominant = seq.get("dominant")
        orders.add(None if dominant is None else "HMF" if dominant == ">".join(seq["chain"]) else "FMH")
    if orders == {None}:
        return "undecided"
    return orders.pop() if len(orders) == 1 else "mixed"


def contralateral_label(phase: float | None) -> str:
    """Front-leg pair: ``anti`` (FR/FL within 0.1 of 0.5), ``in`` (within 0.1 of 0), else
    which side leads (the mirror-image versions of a pattern)."""
    if phase is None or not np.isfinite(phase):
        return "none"
    if abs(phase - 0.5) <= 0.1:
        return "anti"
    if min(phase, 1.0 - phase) <= 0.1:
        return "in"
    return "left leads" if phase < 0.5 else "right leads"


def run_row(path: Path) -> dict:
    """Pattern, fall, speed and phase-locking time of one run directory."""
    summary = json.loads((path / "summary.json").read_text())
    run = load_run(path)
    gait = summary.get("gait") or {}
    conv = convergence_time(run.get("swing"), run.t, run.legs, run.legs[0], min_final_cycles=FINAL_CYCLES)
    metrics = run_metrics(run).values
    first, second = run.topology.contralateral_pairs()[0]  # the front pair tells mirror images apart
    contra = metrics.get(f"phase {second}/{first}")
    return {
        "run": path.name,
        "gait_class": gait.get("gait_class", "none"),
        "sequence": _sequence_label(gait),
        "fell": bool((summary.get("body") or {}).get("fell")),
        "speed": metrics["net speed"],
        "contralateral_phase": contra,
        "contralateral": contralateral_label(contra),
        "convergence_time": conv["time"],
    }


def aggregate(folder: Path) -> dict:
    """Counts and statistics of one condition folder."""
    rows = [run_row(p) for p in sorted(folder.iterdir()) if (p / "summary.json").is_file()]
    times = [r["convergence_time"] for r in rows if r["convergence_time"] is not None]
    speeds = np.array([r["speed"] for r in rows], dtype=float)
    return {
        "condition": folder.name,
        "n": len(rows),
        "fell": sum(r["fell"] for r in rows),
        "gait_class": dict(Counter(r["gait_class"] for r in rows).most_common()),
        "sequence": dict(Counter(r["sequence"] for r in rows).most_common()),
        "contralateral": dict(Counter(r["contralateral"] for r in rows).most_common()),
        "converged": len(times),
        "convergence_time": {"median": float(np.median(times)), "min": float(min(times)), "max": float(max(times))}
        if times else None,
        "speed": {"mean": float(np.nanmean(speeds)), "sd": float(np.nanstd(speeds, ddof=1))} if len(rows) > 1 else None,
        "runs": rows,
    }


def _counts(counts: dict, n: int) -> str:
    return ", ".join(f"{k} {v}/{n}" for k, v in counts.items())


def markdown(results: list[dict]) -> str:
    """The study as a markdown table, one row per condition."""
    lines = ["| condition | runs | gait class | ipsilateral sequence | FR/FL phase | fell | phase-locked | "
             "locking time s, median [min–max] | net speed m/s, mean ± sd |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        ct = r["convergence_time"]
        time_text = f"{ct['median']:.1f} [{ct['min']:.1f}–{ct['max']:.1f}]" if ct else "-"
        speed = r["speed"]
        speed_text = f"{speed['mean']:+.3f} ± {speed['sd']:.3f}" if speed else "-"
        lines.append(f"| {r['condition']} | {r['n']} | {_counts(r['gait_class'], r['n'])} | "
                     f"{_counts(r['sequence'], r['n'])} | {_counts(r['contralateral'], r['n'])} | "
                     f"{r['fell']}/{r['n']} | {r['converged']}/{r['n']} | "
                     f"{time_text} | {speed_text} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("runs/ensembles"), help="root folder (one folder per condition)")
    p.add_argument("--seeds", type=int, default=16, help="random start postures per condition (default 16)")
    p.add_argument("--only", nargs="+", choices=sorted(CONDITIONS), help="run only these conditions")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--report-only", action="store_true", help="tabulate the existing runs, run nothing")
    ns = p.parse_args(argv)
    names = ns.only or list(CONDITIONS)
    nwn = str(Path(sys.executable).with_name("nwn"))
    if not ns.report_only:
        jobs = [(name, seed) for name in names for seed in range(ns.seeds)]
        with ThreadPoolExecutor(max_workers=ns.jobs) as pool:
            futures = [pool.submit(run_one, name, seed, ns.out, nwn) for name, seed in jobs]
            for done, fut in enumerate(as_completed(futures), 1):
                name, seed, wall = fut.result()
                print(f"[{done}/{len(jobs)}] {name} seed {seed}: {wall:.0f} s", flush=True)
    results = [aggregate(ns.out / name) for name in names if (ns.out / name).is_dir()]
    (ns.out / "ensembles.json").write_text(json.dumps(results, indent=2) + "\n")
    table = markdown(results)
    (ns.out / "ensembles.md").write_text(table + "\n")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
