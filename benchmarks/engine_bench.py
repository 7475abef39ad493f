"""Engine benchmark (same as ``nwn bench``): per-step time of the fast engine, single copy
and batches of 16 and 64, against the naive dense-numpy engine, after checking that both
give bit-identical states. Run: ``python benchmarks/engine_bench.py [--json]``."""

import sys

from nwn.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
