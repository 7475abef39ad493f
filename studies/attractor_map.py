"""Attractor map of the two tetrapod versions: disturbed leg × onset × duration per velocity.

Each run prolongs one swing (slot 1 of circuits/neurowalknet/swing_disturbance.yaml); one
undisturbed run per velocity gives the baseline version. Writes OUT/attractors.json,
OUT/attractors.png/.svg and prints a markdown table (docs/experiments.md quotes it) and the
wall time. Finished run directories are reused, so an interrupted map resumes.

    .venv/bin/python studies/attractor_map.py --out runs/attractors [--workers 2]
        [--velocities 15 20 25] [--legs FL FR ML MR HL HR] [--onsets 8 14] [--durations 1 2 4 7]
        [--duration 60] [--posture start] [-o OVERLAY] [--set NAME=VALUE]
    .venv/bin/python studies/attractor_map.py --combine runs/map15 runs/map2025 --out runs/attractors
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

from analysis.attractor_plot import load_attractor_records, plot_attractor_map
from nwn.figures.attractors import MapSpec, load_map_spec, run_map
from nwn.run.settings import RunSpec, default_circuit, parse_assignments

SYMBOLS = {"kept": "·", "switched": "**S**", "undecided": "?"}


def table(records: list[dict], baseline: dict[str, str]) -> str:
    """Markdown: a row per velocity and leg, a column per duration, the onsets' outcomes in a cell."""
    velocities = sorted({r["velocity"] for r in records})
    durations = sorted({r["duration"] for r in records})
    legs = list(dict.fromkeys(r["leg"] for r in records))
    lines = ["| mV | undisturbed | onsets (s) | leg | " + " | ".join(f"+{d:g} s" for d in durations) + " |",
             "|---|---|---|---|" + "---|" * len(durations)]
    for v in velocities:
        onsets = sorted({r["onset"] for r in records if r["velocity"] == v})
        by_key = {(r["leg"], r["duration"], r["onset"]): r for r in records if r["velocity"] == v}
        for leg in legs:
            cells = []
            for d in durations:
                marks = []
                for o in onsets:
                    r = by_key.get((leg, d, o))
                    marks.append("-" if r is None else "x" if r["held_at"] is None else SYMBOLS[r["outcome"]])
                cells.append(" ".join(marks))
            lines.append(f"| {v:g} | {baseline.get(f'{v:g}', '-')} | {', '.join(f'{o:g}' for o in onsets)} | "
                         f"{leg} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def combine(folders: list[str]) -> dict:
    """Records, baselines, run counts and wall times of several maps, as one."""
    parts = [load_attractor_records(f) for f in folders]
    return {"records": [r for p in parts for r in p["records"]],
            "baseline": {k: v for p in parts for k, v in p["baseline"].items()},
            "leg_order": next((p["leg_order"] for p in parts if p.get("leg_order")), None),
            "n_runs": sum(p["n_runs"] for p in parts), "wall_time_s": [p["wall_time_s"] for p in parts],
            "workers": max(p["workers"] for p in parts)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/attractors", help="folder for the runs and the results")
    ap.add_argument("--velocities", type=float, nargs="+", default=[15.0, 20.0, 25.0])
    ap.add_argument("--legs", nargs="+", default=["FL", "FR", "ML", "MR", "HL", "HR"])
    ap.add_argument("--onsets", type=float, nargs="+", default=[8.0, 14.0], help="onset times of the hold (s)")
    ap.add_argument("--durations", type=float, nargs="+", default=[1.0, 2.0, 4.0, 7.0],
                    help="hold durations (s)")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per run (default 60)")
    ap.add_argument("--cycles", type=float, default=1.5, help="final version over the last CYCLES step periods")
    ap.add_argument("--posture", default="start", help="initial posture (default start, as nwn run)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--physics-dt", type=float, default=None)
    ap.add_argument("-o", "--overlay", action="append", default=[], help="overlay for every run (repeatable)")
    ap.add_argument("--set", action="append", default=[], dest="set_params", metavar="NAME=VALUE")
    ap.add_argument("--workers", type=int, default=1, help="parallel runs (default 1)")
    ap.add_argument("--force", action="store_true", help="re-run finished points")
    ap.add_argument("--combine", nargs="+", metavar="DIR", help="run nothing: draw and tabulate the maps "
                    "stored in these folders together, into --out")
    ns = ap.parse_args(argv)
    if ns.combine:
        result = combine(ns.combine)
        Path(ns.out).mkdir(parents=True, exist_ok=True)
        (Path(ns.out) / "attractors.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
        return report(result, ns.out)
    base = RunSpec(circuit=default_circuit(), overlays=[Path(o) for o in ns.overlay],
                            params=parse_assignments(ns.set_params), posture=ns.posture, seed=ns.seed,
                            physics_dt=ns.physics_dt)
    slot = load_map_spec(default_circuit()).disturbance
    spec = MapSpec(velocities=tuple(ns.velocities), legs=tuple(ns.legs), onsets=tuple(ns.onsets),
                   durations=tuple(ns.durations), base=base, disturbance=slot, run_duration=ns.duration,
                   cycles=ns.cycles)
    return report(run_map(spec, ns.out, workers=ns.workers, force=ns.force), ns.out)


def report(result: dict, out: str) -> int:
    """Draw OUT/attractors.png/.svg, print the table, the outcome counts and the wall time."""
    files = plot_attractor_map(result["records"], Path(out) / "attractors", baseline=result["baseline"],
                               leg_order=result.get("leg_order"))
    print(table(result["records"], result["baseline"]), end="")
    counts = Counter(r["outcome"] for r in result["records"])
    walls = result["wall_time_s"] if isinstance(result["wall_time_s"], list) else [result["wall_time_s"]]
    print(f"\n{result['n_runs']} runs ({dict(counts)}); wall time {' + '.join(f'{w:.0f}' for w in walls)} s "
          f"(per map), {result['workers']} worker(s) each; {', '.join(str(f) for f in files)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
