"""What ``nwn run`` costs besides the simulation: start-up, compilation, run directory, plots.

A short walk is run through the real command in a fresh interpreter, a few times: the first
run may fill the compiled-circuit, numba and bytecode caches, the others show the steady cost
(the child runs with Python's default bytecode caching even where ``PYTHONDONTWRITEBYTECODE``
is set, as an installed package has its ``.pyc`` files). Two figures are reported, both from
the best warm run:

* **overhead**: the wall time of the command minus the loop time the run reports in its
  manifest (``timing.total_s``). This is what the target of issue 11 names (imports,
  compilation or the compiled-circuit cache, building the body, the run directory, plots). The
  loop time includes loading the cached numba kernels on their first call, so that part is
  counted as simulation here.
* **fixed cost**: the intercept of wall time against simulated time,
  ``2 * wall(D) - wall(2 D)``: everything that does not grow with the duration, kernel loading
  included. It is the difference of two noisy walls, so read it as a range of ±0.1 s or so;
  the same intercept of the child's CPU time is less disturbed by other processes on the machine.

``nwn run`` draws no plots unless asked (``--plots``); one more warm run with ``--plots``
shows what they cost, and one under ``python -X importtime`` gives the import cost of the
heavy packages (a package that is absent from the list was not imported).
"""

from __future__ import annotations

import json
import os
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
                 "scipy.sparse", "scipy.optimize", "networkx", "pydantic", "yaml")
DURATION = 3.0


def _run_command(out: Path, duration: float, extra: list[str] | None = None,
                 args: list[str] | None = None) -> tuple[float, float, str]:
    """Run ``nwn run`` once; returns (wall s, child CPU s, stderr)."""
    cmd = [sys.executable, *(extra or []), "-m", "nwn", "run", "--duration", f"{duration:g}", "--out", str(out),
           "--quiet", "--force", *(args or [])]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"nwn run failed ({proc.returncode}): {proc.stderr.strip()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stderr


def import_times(stderr: str) -> dict[str, float]:
    """Cumulative import seconds of :data:`HEAVY_MODULES` from ``python -X importtime`` output.

    Parameters
    ----------
    stderr : str

    Returns
    -------
    dict of str to float

    Examples
    --------
    >>> import_times("import time:       120 |     250000 | numba")
    {'numba': 0.25}
    """
    found: dict[str, float] = {}
    for line in stderr.splitlines():
        m = re.match(r"import time:\s+\d+\s+\|\s+(\d+)\s+\|\s+(\S+)\s*$", line)
        if m and m.group(2) in HEAVY_MODULES and m.group(2) not in found:
            found[m.group(2)] = int(m.group(1)) * 1e-6
    return found


def _timed_run(out: Path, duration: float, args: list[str] | None = None) -> dict[str, float]:
    wall, cpu, _ = _run_command(out, duration, args=args)
    loop = json.loads((out / "manifest.json").read_text())["timing"]["total_s"]
    return {"wall_s": wall, "cpu_s": cpu, "loop_s": loop, "overhead_s": wall - loop}


def measure_cli(duration: float = DURATION, repeats: int = 3) -> dict:
    """Overhead and fixed cost of ``nwn run --duration DURATION`` (see the module docstring).

    Parameters
    ----------
    duration : float, optional
    repeats : int, optional

    Returns
    -------
    dict
        The first (cold) run, the best of the others (warm), the best run of twice the duration,
        the fixed cost (intercept), the best run with ``--plots`` and the import times.
    """
    runs, longer = [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        for _ in range(max(repeats, 2)):
            runs.append(_timed_run(out, duration))
        for _ in range(max(repeats - 1, 1)):
            longer.append(_timed_run(out, 2 * duration))
        plotted = _timed_run(out, duration, ["--plots"])
        _, _, stderr = _run_command(out, duration, ["-X", "importtime"])
    warm = min(runs[1:], key=lambda r: r["overhead_s"])
    best_long = min(longer, key=lambda r: r["wall_s"])
    best_wall = min(r["wall_s"] for r in runs[1:])
    best_cpu = min(r["cpu_s"] for r in runs[1:])
    return {"duration": duration, "cold": runs[0], "warm": warm, "runs": runs, "double": best_long,
            "fixed_s": 2 * best_wall - best_long["wall_s"],
            "fixed_cpu_s": 2 * best_cpu - min(r["cpu_s"] for r in longer), "plots": plotted,
            "plots_extra_s": plotted["overhead_s"] - warm["overhead_s"], "imports_s": import_times(stderr)}


def format_cli(r: dict) -> str:
    """:func:`measure_cli`'s result as text.

    Parameters
    ----------
    r : dict

    Returns
    -------
    str
    """
    warm, cold = r["warm"], r["cold"]
    imports = ", ".join(f"{k} {v:.2f}" for k, v in sorted(r["imports_s"].items(), key=lambda kv: -kv[1]))
    lines = [f"nwn run --duration {r['duration']:g}: overhead (wall - reported loop time) {warm['overhead_s']:.2f} s "
             f"warm ({warm['wall_s']:.2f} s wall, loop {warm['loop_s']:.2f} s, {warm['cpu_s']:.2f} s CPU), "
             f"{cold['overhead_s']:.2f} s cold (target 1 s)"]
    if "fixed_s" in r:
        lines.append(f"  fixed cost (2 wall({r['duration']:g} s) - wall({2 * r['duration']:g} s), kernel loading "
                     f"included): {r['fixed_s']:.2f} s wall, {r['fixed_cpu_s']:.2f} s CPU; --plots adds "
                     f"{r['plots_extra_s']:.2f} s")
    lines.append(f"  imports (s, cumulative): {imports}")
    return "\n".join(lines)
