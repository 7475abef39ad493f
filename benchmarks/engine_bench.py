"""Speed benchmark (same as ``nwn bench``): the engine table (fast against naive, single copy with
and without generated kernels, batches of 16 and 64, threaded), the closed loop at 2 and 1 ms,
and the CLI overhead of a 3 s run. ``--engine`` for the engine table only, ``--json`` for
machine-readable output. Run: ``python benchmarks/engine_bench.py [--engine] [--json]``."""

import sys

from nwn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
