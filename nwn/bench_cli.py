"""What ``nwn run`` costs besides the simulation: start-up, compilation, run directory, plots.

A short walk is run through the real command in a fresh interpreter, a few times: the first
run may fill the compiled-circuit and numba caches, the others show the steady cost. The
overhead is the wall time of the command minus the loop time the run reports in its manifest.
One more run under ``python -X importtime`` gives the import cost of the heavy packages.
"""

from __future__ import annotations

import json
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["HEAVY_MODULES", "format_cli", "import_times", "measure_cli"]

#: Packages whose import time is reported (cumulative, as ``-X importtime`` prints it).
HEAVY_MODULES = ("nwn_dsl", "simulate", "analysis", "numba", "pybullet", "matplotlib.pyplot", "matplotlib",
                 "scipy.sparse", "networkx", "pydantic", "yaml")
DURATION = 3.0


def _run_command(out: Path, duration: float, extra: list[str] | None = None) -> tuple[float, float, str]:
    """Run ``nwn run`` once; returns (wall s, child CPU s, stderr)."""
    cmd = [sys.executable, *(extra or []), "-m", "nwn", "run", "--duration", f"{duration:g}", "--out", str(out),
           "--quiet", "--force"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"nwn run failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stderr


def import_times(stderr: str) -> dict[str, float]:
    """Cumulative import seconds of :data:`HEAVY_MODULES` from ``-X importtime`` output."""
    found: dict[str, float] = {}
    for line in stderr.splitlines():
        m = re.match(r"import time:\s+\d+\s+\|\s+(\d+)\s+\|\s+(\S+)\s*$", line)
        if m and m.group(2) in HEAVY_MODULES and m.group(2) not in found:
            found[m.group(2)] = int(m.group(1)) * 1e-6
    return found


def measure_cli(duration: float = DURATION, repeats: int = 3) -> dict:
    """Overhead of ``nwn run --duration DURATION`` (wall minus the reported loop time).

    Returns the first (cold) run, the best of the others (warm) and the import times.
    """
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        for _ in range(max(repeats, 2)):
            wall, cpu, _ = _run_command(out, duration)
            loop = json.loads((out / "manifest.json").read_text())["timing"]["total_s"]
            runs.append({"wall_s": wall, "cpu_s": cpu, "loop_s": loop, "overhead_s": wall - loop})
        _, _, stderr = _run_command(out, duration, ["-X", "importtime"])
    warm = min(runs[1:], key=lambda r: r["overhead_s"])
    return {"duration": duration, "cold": runs[0], "warm": warm, "runs": runs, "imports_s": import_times(stderr)}


def format_cli(r: dict) -> str:
    warm, cold = r["warm"], r["cold"]
    imports = ", ".join(f"{k} {v:.2f}" for k, v in sorted(r["imports_s"].items(), key=lambda kv: -kv[1]))
    return (f"nwn run --duration {r['duration']:g}: overhead {warm['overhead_s']:.2f} s warm "
            f"({warm['wall_s']:.2f} s wall, loop {warm['loop_s']:.2f} s, {warm['cpu_s']:.2f} s CPU), "
            f"{cold['overhead_s']:.2f} s cold (target 1 s)\n  imports (s, cumulative): {imports}")
