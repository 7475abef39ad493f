"""Measurements behind docs/body.md's curve-walking and treadmill tables, from run directories.

    # curve walking (Fig 6): steps and periods per leg, first 90 degrees, radius of the COM path
    nwn run --experiment curve --duration 100 --posture default --out runs/curve
    .venv/bin/python studies/body_experiments.py curve runs/curve

    # treadmill / force platforms (Figs 9, 10): onsets, periods and phases of leg pairs
    nwn run --experiment borgmann --body hector --posture default --velocity 30 --duration 80 --out runs/bo
    .venv/bin/python studies/body_experiments.py pairs runs/bo ML:FL HL:FL FR:FL MR:ML HR:HL --threshold 0

A leg that steps on the body is timed by its stance onsets (the beginning of retraction); one
that does not, by the onsets of its retractor motor-neuron bursts above ``--threshold`` mV
(float32, as the analysis compares). Phase of X:Y is where X's onsets fall in Y's cycles.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

#: Index of the retractor in the recorded motor-neuron channels (hexapod.yaml recordings).
RETRACTOR = 1


def onsets(flags: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Times where a boolean series switches on."""
    flags = np.asarray(flags, dtype=bool)
    return t[1:][flags[1:] & ~flags[:-1]]


def phase_of(events: np.ndarray, reference: np.ndarray) -> tuple[float, float, int]:
    """Circular mean phase of ``events`` in the cycles of ``reference``, its concentration and count."""
    k = np.searchsorted(reference, events) - 1
    inside = (k >= 0) & (k < len(reference) - 1)
    if not inside.any():
        return float("nan"), 0.0, 0
    k = k[inside]
    phases = (events[inside] - reference[k]) / (reference[k + 1] - reference[k])
    mean = np.exp(2j * np.pi * phases).mean()
    return float(np.angle(mean) / (2 * np.pi) % 1.0), float(abs(mean)), int(inside.sum())


def curve(run: Path, t_start: float, body_length: float) -> None:
    """Print swings per leg (all / after ``t_start``), periods, the first 90 degrees and the radius."""
    z = np.load(run / "trace.npz")
    t, swing = z["t"], z["swing"]
    for k, leg in enumerate(z["legs"]):
        starts = onsets(swing[:, k], t)
        late = starts[starts > t_start]
        period = np.diff(late).mean() if len(late) > 1 else float("nan")
        print(f"{leg}: {len(starts)} swings, {len(late)} after {t_start:g} s, period {period:.2f} s")
    heading = np.unwrap(z["body_rpy"][:, 2]) - z["body_rpy"][0, 2]
    turned = np.abs(heading) >= np.pi / 2
    first = f"{t[np.argmax(turned)]:.1f} s" if turned.any() else "never"
    late = t > t_start
    x, y = z["body_pos"][late, 0], z["body_pos"][late, 1]
    cx, cy, c = np.linalg.lstsq(np.c_[2 * x, 2 * y, np.ones_like(x)], x**2 + y**2, rcond=None)[0]
    radius = float(np.sqrt(c + cx**2 + cy**2))
    rate = np.degrees(heading[-1] - heading[late][0]) / (t[-1] - t[late][0])
    print(f"first 90 deg: {first}; radius {radius:.2f} m ({radius / body_length:.2f} x {body_length:g} m); "
          f"yaw rate {rate:.2f} deg/s")


def pairs(run: Path, t_start: float, threshold: float, wanted: list[str]) -> None:
    """Print per leg its onsets and period, then the phase of every ``X:Y`` pair."""
    z = np.load(run / "trace.npz")
    late = z["t"] >= t_start
    t, swing, mn = z["t"][late], z["swing"][late], z["mn"][late]
    events: dict[str, np.ndarray] = {}
    for k, leg in enumerate(str(name) for name in z["legs"]):
        stance = onsets(~swing[:, k], t)
        if len(stance) >= 2:
            events[leg], kind = stance, "stance onsets"
        else:
            events[leg] = onsets(mn[:, k, RETRACTOR].astype(np.float32) > threshold, t)
            kind = f"retractor bursts > {threshold:g} mV"
        period = np.diff(events[leg]).mean() if len(events[leg]) > 1 else float("nan")
        print(f"{leg}: {len(events[leg])} {kind}, period {period:.2f} s")
    for pair in wanted:
        leg, ref = pair.split(":")
        phase, concentration, n = phase_of(events[leg], events[ref])
        print(f"{leg} vs {ref}: phase {phase:.2f} (R {concentration:.2f}, n {n})")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    c = sub.add_parser("curve", help="curve-walking measures of a run directory")
    c.add_argument("run", type=Path)
    c.add_argument("--t-start", type=float, default=20.0)
    c.add_argument("--body-length", type=float, default=0.94, help="m (default: Hector's main-body box)")
    q = sub.add_parser("pairs", help="onsets, periods and pair phases of a run directory")
    q.add_argument("run", type=Path)
    q.add_argument("pairs", nargs="*", metavar="X:Y")
    q.add_argument("--t-start", type=float, default=20.0)
    q.add_argument("--threshold", type=float, default=7.0, help="retractor MN threshold, mV (default 7)")
    ns = ap.parse_args(argv)
    if ns.what == "curve":
        curve(ns.run, ns.t_start, ns.body_length)
    else:
        pairs(ns.run, ns.t_start, ns.threshold, ns.pairs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
