"""The derandomized round of the run-directory fuzzer (``tests/nwn_fuzz_runs.py``; the long
round with fresh seeds is ``make fuzz-long``): mutated manifests, summaries, traces and results
tables give exit 0 or exit 2 from every reader, never exit 3 or an exception, each within 30 s."""

from __future__ import annotations

import random
import shutil

import pytest
from nwn_fuzz_runs import READERS, make_sample, mutate_case, run_case
from nwn_testing import PROBE_TIMEOUT

#: Cases per reader in ``make test`` (each reader: analyze, report, compare, reuse checks).
CASES = {"analyze": 12, "analyze_json": 6, "report_run": 3, "report_sweep": 3, "compare_runs": 6,
         "compare_ensemble": 3, "reuse": 12}


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return make_sample(tmp_path_factory.mktemp("fuzz_runs") / "sample")


@pytest.mark.parametrize("reader", list(READERS))
def test_mutated_run_directories_are_read_or_refused(sample, tmp_path, reader):
    outcomes = []
    for i in range(CASES[reader]):
        work = tmp_path / f"case{i}"
        work.mkdir()
        case = mutate_case(sample, work, random.Random(f"make-test:{reader}:{i}"), reader)
        outcome = run_case(case, work, PROBE_TIMEOUT)
        assert outcome.kind != "crash", f"case {i} ({', '.join(case.operators)}): {outcome.detail}"
        outcomes.append(outcome.kind)
        shutil.rmtree(work)
    if reader != "reuse" and len(outcomes) >= 6:
        assert "refused" in outcomes, "no mutation was refused: the round tests nothing"
