"""Every global parameter at 1e308, -1e308, 0 and a denormal, each run for 2 s: how each run ends.

A run ends normally, or stops with a located message (the unit that became non-finite, where
it is declared, the time and the parameters set); anything else is a failure of nwn. Usage:

    .venv/bin/python studies/extreme_params.py [--body hector|frozen] [--duration 2]
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
import warnings
from pathlib import Path

from nwn.run.experiments import experiment_path
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import NwnWarning, RunSpec, default_circuit
from nwn_dsl import CircuitError, compile_circuit

EXTREMES = (1e308, -1e308, 0.0, 5e-324)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--body", default="hector", help="hector (closed loop) or frozen (knebel_all, open loop)")
    parser.add_argument("--duration", type=float, default=2.0)
    ns = parser.parse_args()
    circuit = default_circuit()
    overlays = [experiment_path(circuit, "knebel_all")] if ns.body == "frozen" else []
    params = sorted(compile_circuit(circuit, overlays).params)
    counts: collections.Counter[str] = collections.Counter()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for name in params:
            for value in EXTREMES:
                config = RunSpec(circuit, overlays, {name: value}, duration=ns.duration, body=ns.body)
                out = Path(tmp) / f"{name}={value:g}"
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", (NwnWarning, RuntimeWarning))
                        run_experiment(config, out, quiet=True)
                    counts["finished"] += 1
                except CircuitError as exc:
                    message = str(exc.problems[0])
                    kind = "stopped, located" if "non-finite state of unit" in message and "incomplete" in message \
                        else "refused at validation"
                    counts[kind] += 1
                    print(f"{name}={value:g}: {message}")
                except Exception as exc:  # a crash of nwn: report it, never hide it
                    counts["crashed"] += 1
                    print(f"{name}={value:g}: CRASH {type(exc).__name__}: {exc}")
    total = sum(counts.values())
    print(f"{total} runs of {ns.duration:g} s on {ns.body} ({len(params)} parameters x {len(EXTREMES)} values) in "
          f"{time.perf_counter() - started:.0f} s: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return 1 if counts["crashed"] else 0


if __name__ == "__main__":
    sys.exit(main())
