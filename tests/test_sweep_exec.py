"""``nwn sweep`` execution: batched = one by one, pool = local = Dask, resume after a kill, dry run.

Every comparison is of the bytes of ``trace.npz`` and of the summaries (without their path), so
"identical" means bit-identical.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nwn.cli import main
from nwn.run.manifest import command_line

REPO = Path(__file__).resolve().parents[1]
#: A small frozen-body sweep: three velocities of the deafferented experiment, 3 s each.
FROZEN = ["sweep", "--experiment", "knebel_meta", "--velocity", "0,20,40", "--duration", "3", "--quiet"]


def _runs(folder: Path) -> dict[str, tuple[bytes, dict]]:
    """Trace bytes and summary (without its path) of every run directory in ``folder``."""
    runs = {}
    for d in sorted(folder.iterdir()):
        if d.is_dir() and (d / "manifest.json").exists():
            summary = json.loads((d / "summary.json").read_text())
            summary["run"].pop("path")
            runs[d.name] = ((d / "trace.npz").read_bytes(), summary)
    return runs


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[bytes, dict]]:
    """The sweep run point by point in this process."""
    out = tmp_path_factory.mktemp("ref") / "sw"
    assert main([*FROZEN, "--out", str(out), "--workers", "1", "--no-batch"]) == 0
    return _runs(out)


def test_batched_run_equals_one_by_one(tmp_path: Path, reference, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sw"
    assert main([*FROZEN, "--out", str(out), "--workers", "1"]) == 0
    assert "(3 in engine batches)" in capsys.readouterr().err
    runs = _runs(out)
    assert list(runs) == ["00_v=0", "01_v=20", "02_v=40"]
    assert runs == reference
    traces = [np.load(out / name / "trace.npz")["mn"] for name in runs]
    assert not np.array_equal(traces[0], traces[2])  # the copies really differ


def test_process_pool_equals_local(tmp_path: Path, reference) -> None:
    out = tmp_path / "sw"
    assert main([*FROZEN, "--out", str(out), "--workers", "2", "--no-batch"]) == 0
    assert _runs(out) == reference
    manifest = json.loads((out / "01_v=20" / "manifest.json").read_text())
    assert manifest["sweep"]["values"] == {"velocity": 20.0}
    assert manifest["command_line"] == command_line()  # the client's command, not the worker's


def test_dask_cluster_equals_local(tmp_path: Path, reference) -> None:
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed (pip install '.[dask]')")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        out = tmp_path / "sw"
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        assert main([*FROZEN, "--out", str(out), "--scheduler", cluster.scheduler_address]) == 0
    assert _runs(out) == reference


def test_unreachable_scheduler_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed", reason="the dask extra is not installed (pip install '.[dask]')")
    assert main([*FROZEN, "--out", str(tmp_path / "sw"), "--scheduler", "tcp://127.0.0.1:9"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot connect" in err[0]


def test_resume_keeps_matching_runs_and_redoes_changed_ones(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sw"
    args = [*FROZEN, "--out", str(out), "--workers", "1"]
    assert main(args) == 0
    first = {d.name: (d / "manifest.json").stat().st_mtime_ns for d in out.iterdir() if d.is_dir()}
    manifest = out / "02_v=40" / "manifest.json"
    data = json.loads(manifest.read_text())
    data["sweep"]["point_hash"] = "0" * 64  # as if its configuration had changed
    manifest.write_text(json.dumps(data))
    (out / "01_v=20" / "summary.json").unlink()  # incomplete
    capsys.readouterr()
    assert main(args) == 0
    assert "1 kept, 2 to run" in capsys.readouterr().err
    assert (out / "00_v=0" / "manifest.json").stat().st_mtime_ns == first["00_v=0"]
    assert json.loads(manifest.read_text())["sweep"]["point_hash"] != "0" * 64
    assert main([*args, "--force"]) == 0
    assert "0 kept, 3 to run" in capsys.readouterr().err


#: ``nwn sweep`` whose client stops for good half-way through writing its second run directory
#: (its trace written, its manifest not), after printing a marker: the test kills it there, so
#: where the kill lands does not depend on timing.
_PAUSING_SWEEP = """
import importlib, sys, time
from nwn.cli import main
store = importlib.import_module("nwn.sweep.store")  # nwn.sweep is the function nwn.sweep
real, calls = store.write_files, []
def pausing(folder, files):
    calls.append(folder)
    if len(calls) == 2:
        (folder / "trace.npz").write_bytes(files["trace.npz"])
        print("paused in", folder.name, flush=True)
        time.sleep(3600)
    real(folder, files)
store.write_files = pausing
sys.exit(main(sys.argv[1:]))
"""


def test_killed_sweep_resumes(tmp_path: Path) -> None:
    """SIGKILL a real sweep while it writes its second run, then run the same command again."""
    out = tmp_path / "sw"
    sweep = ["sweep", "--experiment", "knebel_meta", "--velocity", "0,10,20,30", "--duration", "3",
             "--out", str(out), "--workers", "1", "--no-batch", "--quiet"]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.Popen([sys.executable, "-c", _PAUSING_SWEEP, *sweep], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True, env=env)
    try:
        lines = iter(proc.stdout.readline, "")  # blocks until the marker, or ends if the sweep exits
        marker = next((line for line in lines if line.startswith("paused in")), "")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        proc.stdout.close()
    assert marker.startswith("paused in .01_v=10.tmp-"), "the sweep ended before writing its second run"
    assert sorted(d.name for d in out.glob("0*")) == ["00_v=0"]  # the half-written one is hidden
    (half,) = out.glob(".01_v=10.tmp-*")
    assert {p.name for p in half.iterdir()} == {"trace.npz"}
    assert {"manifest.json", "trace.npz", "summary.json"} <= {p.name for p in (out / "00_v=0").iterdir()}
    stamp = (out / "00_v=0" / "trace.npz").stat().st_mtime_ns
    resumed = subprocess.run([sys.executable, "-m", "nwn", *sweep], cwd=REPO, capture_output=True, text=True,
                             timeout=300, env=env)
    assert resumed.returncode == 0, resumed.stderr
    assert "1 kept, 3 to run" in resumed.stderr
    assert sorted(d.name for d in out.glob("0*")) == ["00_v=0", "01_v=10", "02_v=20", "03_v=30"]
    assert (out / "00_v=0" / "trace.npz").stat().st_mtime_ns == stamp
    assert not list(out.glob(".*tmp-*"))
    assert len((out / "results.csv").read_text().strip().splitlines()) == 5


def test_dry_run_lists_points_and_writes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sw"
    assert main(["sweep", "--experiment", "knebel_meta", "--seeds", "1,5", "--param", "pilo[FL]=0,1",
                 "--duration", "3", "--out", str(out), "--dry-run"]) == 0
    text = capsys.readouterr().out
    for name in ("00_pilo.FL=0_seed=1", "01_pilo.FL=0_seed=5", "02_pilo.FL=1_seed=1", "03_pilo.FL=1_seed=5"):
        assert name in text
    assert "4 points, 0 kept, 4 to run" in text
    assert not out.exists()


def test_seed_and_overlay_set_axes_reach_the_manifest(tmp_path: Path) -> None:
    overlay = tmp_path / "slow.yaml"
    overlay.write_text("nwn: 1\noverlay: slow\ndescription: test overlay\nparams: {R5chD: 0.25}\n")
    out = tmp_path / "sw"
    assert main(["sweep", "--experiment", "knebel_meta", "--seeds", "3-4", "--overlay-set", f"none,{overlay}",
                 "--duration", "2", "--out", str(out), "--quiet", "--workers", "1"]) == 0
    names = sorted(d.name for d in out.glob("0*"))
    assert names == ["00_ov=none_seed=3", "01_ov=none_seed=4", "02_ov=slow_seed=3", "03_ov=slow_seed=4"]
    manifest = json.loads((out / names[3] / "manifest.json").read_text())
    assert manifest["seed"] == 4
    assert manifest["circuit"]["overlays"][-1]["path"] == str(overlay)
    assert manifest["params"]["R5chD"] == 0.25
    assert json.loads((out / "sweep.json").read_text())["axes"] == ["overlay", "seed"]


@pytest.mark.parametrize("args, message", [
    ([], "nothing to sweep"),
    (["--seeds", "2-1"], "empty range"),
    (["--overlay-set", "missing.yaml"], "does not exist"),
    (["--seeds", "0", "--workers", "0"], "--workers must be at least 1"),
])
def test_sweep_axis_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str],
                                        message: str) -> None:
    assert main(["sweep", "--experiment", "knebel_meta", "--out", str(tmp_path / "x"), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not (tmp_path / "x").exists()


def test_random_postures_over_seeds_batch_identically(tmp_path: Path) -> None:
    """``--posture random --seeds``: an ensemble of frozen start postures, batched = one by one."""
    args = ["sweep", "--experiment", "knebel_meta", "--posture", "random", "--seeds", "0-2", "--duration", "2",
            "--quiet", "--workers", "1"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b"), "--no-batch"]) == 0
    a, b = _runs(tmp_path / "a"), _runs(tmp_path / "b")
    assert a == b
    assert list(a) == ["00_seed=0", "01_seed=1", "02_seed=2"]
    angles = [json.loads((tmp_path / "a" / name / "manifest.json").read_text())["body"]["posture_angles"]
              for name in a]
    assert angles[0] != angles[1]


def test_plots_on_request_and_window_change_resummarizes_kept_runs(tmp_path: Path) -> None:
    out = tmp_path / "sw"
    args = ["sweep", "--experiment", "knebel_meta", "--seeds", "0", "--duration", "3", "--quiet", "--out", str(out)]
    assert main(args) == 0
    assert sorted(p.name for p in (out / "00_seed=0").iterdir()) == ["manifest.json", "summary.json", "trace.npz"]
    assert main([*args, "--t-start", "1.5", "--plots"]) == 0
    summary = json.loads((out / "00_seed=0" / "summary.json").read_text())
    assert summary["window"]["t_start"] == pytest.approx(1.5, abs=0.011)
    assert (out / "00_seed=0" / "motor_bursts.png").is_file()


def test_parameter_points_batch_identically(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Global and per-leg parameters that only reach per-copy numbers share a batch; ``run``
    changes synaptic weights, so the worker splits the points into one batch per value."""
    args = ["sweep", "--experiment", "knebel_meta", "--velocity", "25", "--param", "R5chD=0.1,0.65",
            "--param", "run=0,1", "--param", "pep[FL,HR]=6,9", "--duration", "3", "--quiet", "--workers", "1"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert ", 8 in engine batches" in capsys.readouterr().out  # what the workers did, not the plan
    assert main([*args, "--out", str(tmp_path / "b"), "--no-batch"]) == 0
    assert "in engine batches" not in capsys.readouterr().out
    a, b = _runs(tmp_path / "a"), _runs(tmp_path / "b")
    assert a == b and len(a) == 8
    mn = {name: np.load(tmp_path / "a" / name / "trace.npz")["mn"] for name in a}
    assert not np.array_equal(mn["00_R5chD=0.1_run=0_pep.FL-HR=6"], mn["04_R5chD=0.65_run=0_pep.FL-HR=6"])
