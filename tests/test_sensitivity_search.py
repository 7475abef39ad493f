"""``nwn sensitivity`` and ``nwn search`` on a cheap frozen experiment with known answers, and resumed after a kill.

The experiment is KnAll on the frozen body, 20 s analysed from the start: the ipsilateral
beta coupling R5iD drives the depressor period (5.05 s at 0.1, 5.28 s at 0.2, 6.2 s at 0.3),
while ``prolong1_by`` (the hold of a swing prolongation whose leg is 0: none) has no path to
it. So a sensitivity analysis must rank R5iD first and give prolong1_by an index within its
interval of zero, and a search for the period that R5iD = 0.2 produced must find R5iD = 0.2
within :data:`TOLERANCE`. The resume tests kill real ``nwn`` processes (SIGKILL) half-way and
run the same command again.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

pytest.importorskip("SALib", reason="the study extra is not installed: pip install 'nwn-toolkit[study]'")
pytest.importorskip("optuna", reason="the study extra is not installed: pip install 'nwn-toolkit[study]'")

from nwn_testing import error_line  # noqa: E402
from test_report import assert_self_contained, load  # noqa: E402

import nwn  # noqa: E402
from nwn_dsl import compile_circuit  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CIRCUIT = ROOT / "circuits" / "neurowalknet" / "hexapod.yaml"
KNEBEL_ALL = ROOT / "circuits" / "neurowalknet" / "experiments" / "knebel_all.yaml"
#: How close the search must come to the R5iD that produced its target (a tenth of the range).
TOLERANCE = 0.015
TRUE_R5ID = 0.2

RUN = "  kn: {experiment: knebel_all, duration: 20, t_start: 0}\n"
METRIC = "  period: {run: kn, path: deafferented.legs.FL.depressor.period_mean}\n"
SENSITIVITY = ("nwn_study: 1\nstudy: known_answer\ndescription: R5iD drives the KnAll period; prolong1_by does "
               "not.\nruns:\n" + RUN + "parameters:\n  R5iD: {low: 0.1, high: 0.3}\n  prolong1_by: {low: 0, high: 5}\n"
               "metrics:\n" + METRIC + "sensitivity: {method: %s, seed: 0}\n")
SEARCH = ("nwn_study: 1\nstudy: recover\ndescription: find the R5iD that produced the period.\nruns:\n" + RUN +
          "parameters:\n  R5iD: {low: 0.1, high: 0.25}\nmetrics:\n" + METRIC +
          "search:\n  trials: %d\n  batch: %d\n  seed: 0\n  objective:\n    - {metric: period, target: %r}\n")


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def _command(*args) -> list[str]:
    return [sys.executable, "-m", "nwn", *map(str, args)]


def _killed_when(args: list[str], ready, timeout: float = 600) -> None:
    """Start ``nwn ARGS`` in its own process group and SIGKILL the group once ``ready()`` is true."""
    with tempfile.TemporaryFile("w+") as log:
        proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=log, text=True, start_new_session=True)
        deadline = time.monotonic() + timeout
        try:
            while not ready():
                if proc.poll() is not None:
                    log.seek(0)
                    raise AssertionError(f"finished before it could be killed: {log.read()[-2000:]}")
                assert time.monotonic() < deadline, "never got far enough to be killed"
                time.sleep(0.2)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=60)


def _complete_runs(folder: Path) -> int:
    """Published run directories (a run is written in a hidden folder and renamed when complete)."""
    if not folder.is_dir():
        return 0
    return sum(1 for p in folder.glob("*/manifest.json") if not p.parent.name.startswith("."))


@pytest.fixture(scope="module")
def root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("studies")


@pytest.fixture(scope="module")
def morris(root):
    study = _write(root, "morris.yaml", SENSITIVITY % "morris")
    return study, nwn.sensitivity(study, out=root / "morris", workers=1)


# ----------------------------------------------------------------------------- sensitivity


def test_morris_ranks_the_driver_first_and_the_unconnected_parameter_at_zero(morris):
    _, result = morris
    (period,) = result.outputs
    assert period["ranking"] == ["R5iD", "prolong1_by"] and period["dominant"] == ["R5iD"]
    driver, null = period["indices"]["R5iD"], period["indices"]["prolong1_by"]
    assert driver["mu_star"] - driver["mu_star_conf"] > 0  # its interval excludes zero
    assert abs(null["mu_star"]) <= null["mu_star_conf"] + 1e-12  # zero within its interval
    assert result.dominant() == {"period": ["R5iD"]}
    frame = result.to_dataframe()
    assert list(frame["parameter"]) == ["R5iD", "prolong1_by"] and bool(frame["dominant"].iloc[0])
    assert len(result.samples()) == 12 and (result.path / "sensitivity.png").is_file()


def test_sobol_gives_the_unconnected_parameter_no_total_effect(root):
    study = _write(root, "sobol.yaml", (SENSITIVITY % "sobol").replace("seed: 0}", "seed: 0, samples: 4}"))
    result = nwn.sensitivity(study, out=root / "sobol", workers=1)
    (period,) = result.outputs
    assert period["ranking"][0] == "R5iD" and result.data["samples"] == 16
    null = period["indices"]["prolong1_by"]
    assert abs(null["ST"]) <= null["ST_conf"] + 1e-12 and abs(null["S1"]) <= null["S1_conf"] + 1e-12


def test_sensitivity_resumes_after_a_kill(root, morris):
    study, complete = morris
    out = root / "morris_killed"
    runs = out / "runs" / "kn"
    args = _command("sensitivity", study, "--out", out, "--workers", "1", "--no-batch")
    _killed_when(args, lambda: _complete_runs(runs) >= 3)
    kept = _complete_runs(runs)
    assert 3 <= kept < 12
    proc = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert f"12 runs, {kept} kept, {12 - kept} to run" in proc.stderr
    again = json.loads((out / "sensitivity.json").read_text())
    assert again["outputs"] == complete.data["outputs"]  # bit-identical runs, identical indices


def test_the_points_run_on_a_dask_cluster_with_the_same_result(root, morris):
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed (pip install '.[dask]')")
    study, local = morris
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        remote = nwn.sensitivity(study, out=root / "morris_dask", scheduler=cluster.scheduler_address)
    assert remote.outputs == local.outputs


# ----------------------------------------------------------------------------- search


@pytest.fixture(scope="module")
def target(root) -> float:
    run = nwn.run(experiment="knebel_all", duration=20, t_start=0, params={"R5iD": TRUE_R5ID}, out=root / "target",
                  progress=False)
    return float(run.summary["deafferented"]["legs"]["FL"]["depressor"]["period_mean"])


def test_a_search_recovers_the_value_that_produced_its_target(root, target):
    study = _write(root, "recover.yaml", SEARCH % (16, 8, target))
    result = nwn.search(study, out=root / "search", workers=1)
    assert result.data["complete"] == 16
    assert abs(result.best["params"]["R5iD"] - TRUE_R5ID) <= TOLERANCE, result.best
    assert result.best["value"] <= 0.05
    assert len(result.to_dataframe()) == 16 and set(result.to_dataframe()["state"]) == {"COMPLETE"}
    compiled = compile_circuit(CIRCUIT, [KNEBEL_ALL, result.overlay])  # the overlay nwn run -o takes
    assert compiled.params["R5iD"] == pytest.approx(result.best["params"]["R5iD"])
    again = nwn.search(study, out=root / "search", workers=1)  # the budget is spent: nothing more runs
    assert again.data["told_by_this_call"] == 0 and again.best == result.best


def test_a_killed_search_resumes_and_finishes_its_running_trials(root, target):
    import optuna

    # runs six times longer than the other tests', so the second batch stays in flight for seconds
    study = _write(root, "resume.yaml", SEARCH.replace("duration: 20", "duration: 120") % (8, 4, target))
    out = root / "search_killed"
    storage = f"sqlite:///{out / 'study.db'}"

    def states() -> list[str]:
        try:
            return [t.state.name for t in optuna.load_study(study_name="recover", storage=storage).trials]
        except (KeyError, ValueError, RuntimeError, optuna.exceptions.OptunaError, Exception):
            return []

    def second_batch_started() -> bool:
        if _complete_runs(out / "trials" / "00004" / "kn") < 1:  # the cheap test first
            return False
        found = states()
        return found.count("COMPLETE") == 4 and found.count("RUNNING") == 4

    args = _command("search", study, "--out", out, "--workers", "1", "--no-batch")
    _killed_when(args, second_batch_started)
    assert states().count("RUNNING") == 4
    proc = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "finishing 4 trial(s) left running by a stopped process (batch 00004)" in proc.stderr
    assert " kept, " in proc.stderr and "4 runs, 0 kept" not in proc.stderr
    assert states() == ["COMPLETE"] * 8
    assert (out / "best.yaml").is_file() and (out / "history.png").is_file()


def test_the_study_pages_render_in_headless_chromium(root, morris, tmp_path):
    for page in (root / "morris" / "index.html", root / "search" / "index.html"):
        if not page.is_file():
            pytest.skip(f"{page} was not written (its test did not run)")
        text = assert_self_contained(page)
        assert "R5iD" in text
        pixels, console, dom = load(page, tmp_path / f"{page.parent.name}.png")
        assert console == [] and 'data-nwn-rendered="1"' in dom and pixels.std() > 0.05


def test_a_study_without_a_search_block_is_one_located_line(root):
    study = _write(root, "no_search.yaml", SENSITIVITY % "morris")
    proc = subprocess.run(_command("search", study, "--out", root / "x"), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and f"{study}:1:1" in proc.stderr and "no 'search:' block" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_a_users_folder_is_refused_and_kept(root, tmp_path):
    study = _write(root, "refused.yaml", SENSITIVITY % "morris")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    for command in ("sensitivity", "search"):
        proc = subprocess.run(_command(command, study, "--out", mine), capture_output=True, text=True, timeout=300)
        line = error_line(proc, "is not a")
        assert "mine" in line and "notes.txt" in line
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"] and (mine / "notes.txt").read_text() == "keep"
