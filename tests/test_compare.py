"""``nwn compare`` end to end through the CLI: stored runs, fresh small runs, ensembles, bad input."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
WALK_SMALL = REPO / "tests" / "data" / "walk_small"


def nwn(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "nwn", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=600)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """Two short fresh runs (forward and backward walking) plus two ensembles built from them."""
    root = tmp_path_factory.mktemp("compare")
    made = {}
    for name, extra in (("forward", ["--velocity", "40"]), ("backward", ["--experiment", "backward"])):
        out = root / name
        proc = nwn("run", *extra, "--duration", "6", "--out", str(out), "--quiet")
        assert proc.returncode == 0, proc.stderr
        made[name] = out
    for ensemble, members in (("ens_a", ("walk_small", "forward")), ("ens_b", ("forward", "backward"))):
        folder = root / ensemble
        folder.mkdir()
        for member in members:
            shutil.copytree(WALK_SMALL if member == "walk_small" else made[member], folder / member)
        made[ensemble] = folder
    made["root"] = root
    return made


def _rows(result: dict) -> dict[str, dict]:
    return {row["name"]: row for row in result["metrics"]}


def test_two_runs_table_json_and_figure(runs, tmp_path):
    out = tmp_path / "cmp"
    proc = nwn("compare", str(WALK_SMALL), str(runs["backward"]), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    for label in ("FL period (s)", "HR duty", "ML swing (s)", "MR stance (s)", "phase FR/FL", "phase HL/ML",
                  "sequence HL>ML>FL", "sequence FR>MR>HR", "net speed (m/s)", "fell", "gait class"):
        assert label in proc.stdout
    result = json.loads((out / "compare.json").read_text())
    assert result["a"]["kind"] == result["b"]["kind"] == "run"
    rows = _rows(result)
    # the signed speed: forward walking reads positive, backward walking negative
    assert rows["net speed"]["a"]["mean"] > 0 > rows["net speed"]["b"]["mean"]
    diff = rows["net speed"]["difference"]
    assert diff["value"] == pytest.approx(rows["net speed"]["b"]["mean"] - rows["net speed"]["a"]["mean"])
    assert diff["ci"] is None  # one run per side: no interval
    for suffix in ("png", "svg"):
        assert (out / f"compare.{suffix}").stat().st_size > 0
    assert sorted(result["files"]) == ["compare.json", "compare.png", "compare.svg"]


def test_ensembles_mean_sd_and_deterministic_bootstrap(runs, tmp_path):
    first, second = tmp_path / "one", tmp_path / "two"
    for out in (first, second):
        proc = nwn("compare", str(runs["ens_a"]), str(runs["ens_b"]), "--out", str(out), "--bootstrap", "500")
        assert proc.returncode == 0, proc.stderr
    assert "±" in proc.stdout and "ensemble, 2 runs" in proc.stdout
    result = json.loads((first / "compare.json").read_text())
    assert (first / "compare.json").read_text() == (second / "compare.json").read_text()
    speed = _rows(result)["net speed"]
    values = np.array(speed["a"]["values"])
    assert speed["a"]["n"] == 2 and speed["a"]["mean"] == pytest.approx(values.mean())
    assert speed["a"]["sd"] == pytest.approx(values.std(ddof=1))
    lo, hi = speed["difference"]["ci"]
    assert lo <= speed["difference"]["value"] <= hi


def test_run_against_ensemble_is_allowed(runs, tmp_path):
    proc = nwn("compare", str(runs["forward"]), str(runs["ens_b"]), "--out", str(tmp_path / "mixed"))
    assert proc.returncode == 0, proc.stderr
    result = json.loads((tmp_path / "mixed" / "compare.json").read_text())
    assert (result["a"]["kind"], result["b"]["n_runs"]) == ("run", 2)


def _with_fewer_legs(src: Path, dst: Path, keep: int) -> Path:
    """A copy of the run ``src`` with only its first ``keep`` legs (a complete run directory of its own)."""
    from analysis.manifest import Manifest
    from analysis.run_dir import write_run_dir

    with np.load(src / "trace.npz") as data:
        arrays = {k: data[k] for k in data.files}
    n_legs = arrays["legs"].size
    for key, arr in arrays.items():
        if key == "legs":
            arrays[key] = arr[:keep]
        elif arr.ndim >= 2 and arr.shape[1] == n_legs:
            arrays[key] = arr[:, :keep]
    manifest = json.loads((src / "manifest.json").read_text())
    topo = manifest["topology"]
    kept = [str(leg) for leg in arrays["legs"]]
    topo.update(legs=kept, side={k: topo["side"][k] for k in kept}, segment={k: topo["segment"][k] for k in kept},
                plot_order=[leg for leg in topo.get("plot_order", []) if leg in kept])
    topo.pop("relations", None)
    return write_run_dir(dst, Manifest.model_validate(manifest), arrays)


@pytest.mark.parametrize("case", ["missing", "not_a_run", "fewer_legs", "mixed_ensemble"])
def test_bad_inputs_one_line_exit_2(runs, tmp_path, case):
    if case == "missing":
        args, expected = [str(WALK_SMALL), str(tmp_path / "nowhere")], "no such run directory"
    elif case == "not_a_run":
        (tmp_path / "empty" / "sub").mkdir(parents=True)
        args, expected = [str(tmp_path / "empty"), str(WALK_SMALL)], "neither a run directory"
    elif case == "fewer_legs":
        odd = _with_fewer_legs(WALK_SMALL, tmp_path / "four_legs", 4)
        args, expected = [str(WALK_SMALL), str(odd)], "different legs"
    else:
        folder = tmp_path / "mixed"
        shutil.copytree(runs["forward"], folder / "a")
        _with_fewer_legs(WALK_SMALL, folder / "b", 4)
        args, expected = [str(folder), str(WALK_SMALL)], "runs with different legs"
    proc = nwn("compare", *args, "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    assert expected in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "out" / "compare.json").exists()
