"""Attractor map of the two tetrapod versions: disturbed leg × onset × duration per velocity.

Each run prolongs one swing (slot 1 of circuits/neurowalknet/swing_disturbance.yaml); one
undisturbed run per velocity gives the baseline version. Writes OUT/attractors.json,
OUT/attractors.png/.svg and prints a markdown table (docs/experiments.md quotes it) and the
wall time. Finished run directories are reused, so an interrupted map resumes.

    .venv/bin/python benchmarks/attractor_map.py --out runs/attractors [--workers 2]
        [--velocities 15 20 25] [--legs FL FR ML MR HL HR] [--onsets 8 14] [--durations 1 2 4 7]
        [--duration 60] [--posture start] [-o OVERLAY] [--set NAME=VALUE]
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.attractor_plot import plot_attractor_map  # noqa: E402
from nwn.attractors import MapSpec, run_map  # noqa: E402
from nwn.cli.common import default_circuit, parse_assignments  # noqa: E402
from nwn.experiment import ExperimentConfig  # noqa: E402


def table(result: dict) -> str:
    """Markdown: per velocity and leg, the outcome of each (duration, onset)."""
    spec = result["spec"]
    cols = [(d, o) for d in spec["durations"] for o in spec["onsets"]]
    short = {"kept": "·", "switched": "**S**", "undecided": "?"}
    lines = ["| mV | undisturbed | leg | " + " | ".join(f"{d:g} s @{o:g}" for d, o in cols) + " |",
             "|---|---|---|" + "---|" * len(cols)]
    by_key = {(r["velocity"], r["leg"], r["duration"], r["onset"]): r for r in result["records"]}
    for v in spec["velocities"]:
        for leg in spec["legs"]:
            cells = []
            for d, o in cols:
                r = by_key.get((v, leg, d, o))
                cell = "-" if r is None else short.get(r["outcome"], r["outcome"])
                if r is not None and r["held_at"] is None:
                    cell = "x"
                cells.append(cell)
            lines.append(f"| {v:g} | {result['baseline'].get(f'{v:g}', '-')} | {leg} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/attractors", help="folder for the runs and the results")
    ap.add_argument("--velocities", type=float, nargs="+", default=[15.0, 20.0, 25.0])
    ap.add_argument("--legs", nargs="+", default=["FL", "FR", "ML", "MR", "HL", "HR"])
    ap.add_argument("--onsets", type=float, nargs="+", default=[8.0, 14.0], help="prolong{k}_after values (s)")
    ap.add_argument("--durations", type=float, nargs="+", default=[1.0, 2.0, 4.0, 7.0],
                    help="prolong{k}_by values (s)")
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per run (default 60)")
    ap.add_argument("--cycles", type=float, default=1.5, help="final version over the last CYCLES step periods")
    ap.add_argument("--posture", default="start", help="initial posture (default start, as nwn run)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--physics-dt", type=float, default=None)
    ap.add_argument("-o", "--overlay", action="append", default=[], help="overlay for every run (repeatable)")
    ap.add_argument("--set", action="append", default=[], dest="set_params", metavar="NAME=VALUE")
    ap.add_argument("--workers", type=int, default=1, help="parallel runs (default 1)")
    ap.add_argument("--force", action="store_true", help="re-run finished points")
    ns = ap.parse_args(argv)
    base = ExperimentConfig(circuit=default_circuit(), overlays=[Path(o) for o in ns.overlay],
                            params=parse_assignments(ns.set_params), posture=ns.posture, seed=ns.seed,
                            physics_dt=ns.physics_dt)
    spec = MapSpec(velocities=tuple(ns.velocities), legs=tuple(ns.legs), onsets=tuple(ns.onsets),
                   durations=tuple(ns.durations), base=base, run_duration=ns.duration, cycles=ns.cycles)
    result = run_map(spec, ns.out, workers=ns.workers, force=ns.force)
    files = plot_attractor_map(result["records"], Path(ns.out) / "attractors", baseline=result["baseline"])
    print(table(result), end="")
    counts = Counter(r["outcome"] for r in result["records"])
    print(f"\n{result['n_runs']} runs ({dict(counts)}) in {result['wall_time_s']:.0f} s wall with "
          f"{ns.workers} worker(s); {', '.join(str(f) for f in files)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
