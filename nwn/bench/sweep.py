"""Sweep throughput (``nwn bench --sweep``): runs per minute with 1 and 2 workers, batched or not.

Two measurements, each through the real command line (``python -m nwn sweep`` in a subprocess,
so start-up, compilation, analysis and writing are included):

- walks: four PyBullet walks (a velocity axis) with ``--workers 1`` and ``--workers 2``;
- frozen: a 16-value velocity sweep of the circuit on the frozen body (joints held), batched
  and with ``--no-batch`` (one worker each).

Every sweep's run directories are compared byte for byte (``trace.npz``): the speed-up must not
change a single bit. The machine's load average is reported with the numbers, because a shared
machine makes absolute times noisy; the ratios within one measurement are what counts. The CPU
time of each sweep (its pool workers included) is reported too: where the scheduler shares the
CPU between sessions (Linux autogroups), more workers in one session get no more CPU on a
machine that other sessions keep busy, and the CPU time shows what parallel workers cost.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["format_sweep_results", "run_sweep_benchmark"]

#: Velocities (mV) of the walking sweep and of the frozen sweep (16 values in the circuit's range).
WALK_VELOCITIES = (50, 40, 30, 20)
FROZEN_VELOCITIES = tuple(range(0, 48, 3))


def _cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _sweep(out: Path, args: list[str]) -> tuple[float, float]:
    """Wall time and CPU time (with the pool workers) of one ``nwn sweep`` into ``out`` (s)."""
    cmd = [sys.executable, "-m", "nwn", "sweep", *args, "--out", str(out), "--quiet"]
    start, cpu = time.perf_counter(), _cpu()
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {proc.stderr.strip().splitlines()[-1:]}")
    return wall, _cpu() - cpu


def _traces(folder: Path) -> dict[str, bytes]:
    return {d.name: (d / "trace.npz").read_bytes() for d in sorted(folder.iterdir()) if (d / "trace.npz").is_file()}


def _pair(tmp: Path, name: str, common: list[str], a: list[str], b: list[str], runs: int, repeats: int) -> dict:
    """Time sweeps ``a`` and ``b`` in the order a b b a ... (linear drift of the load cancels in the sums)."""
    order = [label for k in range(repeats) for label in (("a", "b") if k % 2 == 0 else ("b", "a"))]
    walls: dict[str, list[float]] = {"a": [], "b": []}
    cpus: dict[str, list[float]] = {"a": [], "b": []}
    for k, label in enumerate(order):
        wall, cpu = _sweep(tmp / f"{name}-{label}-{k}", [*common, *(a if label == "a" else b)])
        walls[label].append(wall)
        cpus[label].append(cpu)
    folders = sorted(tmp.glob(f"{name}-*"))
    identical = all(_traces(f) == _traces(folders[0]) for f in folders[1:])
    wall_a, wall_b = sum(walls["a"]) / repeats, sum(walls["b"]) / repeats
    return {"runs": runs, "args": common, "a": a, "b": b, "walls_a_s": walls["a"], "walls_b_s": walls["b"],
            "cpu_a_s": cpus["a"], "cpu_b_s": cpus["b"],
            "runs_per_min_a": runs / wall_a * 60, "runs_per_min_b": runs / wall_b * 60,
            "speedup": wall_a / wall_b, "traces_identical": identical}


def run_sweep_benchmark(walk_duration: float = 30.0, frozen_duration: float = 30.0, repeats: int = 2) -> dict:
    """Sweep throughput: both measurements of the module docstring, and the load average before and after.

    Each sweep of a pair runs ``repeats`` times, alternating; the speed-up is the ratio of the
    mean walls.

    Parameters
    ----------
    walk_duration, frozen_duration : float, optional
        Simulated seconds per run.
    repeats : int, optional

    Returns
    -------
    dict
    """
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="nwn-bench-sweep-") as tmp:
        folder = Path(tmp)
        walks = _pair(folder, "walks",
                      ["--velocity", ",".join(map(str, WALK_VELOCITIES)), "--duration", f"{walk_duration:g}"],
                      ["--workers", "1"], ["--workers", "2"], len(WALK_VELOCITIES), repeats)
        frozen = _pair(folder, "frozen",
                       ["--body", "frozen", "--velocity", ",".join(map(str, FROZEN_VELOCITIES)),
                        "--duration", f"{frozen_duration:g}", "--workers", "1"],
                       ["--no-batch"], [], len(FROZEN_VELOCITIES), repeats)
    return {"cores": os.cpu_count(), "load_average_before": load0, "load_average_after": os.getloadavg(),
            "walks_1_vs_2_workers": walks, "frozen_unbatched_vs_batched": frozen}


def format_sweep_results(results: dict) -> str:
    """A short text report of :func:`run_sweep_benchmark`.

    Parameters
    ----------
    results : dict

    Returns
    -------
    str
    """
    walks, frozen = results["walks_1_vs_2_workers"], results["frozen_unbatched_vs_batched"]
    load = ", ".join(f"{x:.1f}" for x in results["load_average_before"])
    return "\n".join([
        f"sweep throughput ({results['cores']} cores, load average {load} before)",
        f"  {walks['runs']} walks: 1 worker {walks['runs_per_min_a']:.1f} runs/min, 2 workers "
        f"{walks['runs_per_min_b']:.1f} runs/min: x{walks['speedup']:.2f}; traces identical: "
        f"{walks['traces_identical']}",
        f"  {frozen['runs']} frozen points: --no-batch {frozen['runs_per_min_a']:.1f} runs/min, batched "
        f"{frozen['runs_per_min_b']:.1f} runs/min: x{frozen['speedup']:.2f}; traces identical: "
        f"{frozen['traces_identical']}",
    ])
