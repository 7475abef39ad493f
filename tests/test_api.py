"""The Python API (``import nwn``): the same operations as the command line, returning records."""

from __future__ import annotations

import gc
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import nwn

REPO = Path(__file__).resolve().parents[1]
STORED = REPO / "tests" / "data" / "walk_small"


@pytest.fixture(scope="module")
def walk(tmp_path_factory) -> nwn.Run:
    return nwn.run(velocity=30, duration=2, posture="default", out=tmp_path_factory.mktemp("api") / "walk",
                   progress=False)


def test_import_is_light_and_binds_the_functions() -> None:
    probe = ("import sys, nwn\n"
             "print(sorted(m for m in ('numpy', 'pydantic', 'numba', 'pybullet', 'matplotlib') if m in sys.modules))\n"
             "print(all(callable(getattr(nwn, name)) for name in ('run', 'sweep', 'report', 'figures', 'compare')))\n"
             "import nwn.run.settings, nwn.sweep.core, nwn.report.pages, nwn.figures.build\n"
             "print(callable(nwn.run) and callable(nwn.sweep) and callable(nwn.report) and callable(nwn.figures))")
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split("\n")[:3] == ["[]", "True", "True"], proc.stdout


def test_version_on_the_command_line_and_in_python() -> None:
    proc = subprocess.run([sys.executable, "-m", "nwn", "--version"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == f"nwn {nwn.__version__}"
    from importlib.metadata import version

    assert version("nwn-toolkit") == nwn.__version__


def test_a_run_record(walk) -> None:
    assert walk.path.is_dir() and walk.manifest.duration == 2.0 and walk.manifest.settings["posture"].value == "default"
    trace = walk.trace
    assert trace["swing"].dims == ("time", "leg") and trace["mn"].dims == ("time", "leg", "channel")
    assert trace["joint_pos"].dims == ("time", "leg", "joint") and trace.sizes["time"] == 200
    assert list(trace["leg"].values) == list(walk.manifest.topology.legs)
    assert list(trace["joint"].values) == list(walk.manifest.topology.joint_names)
    np.testing.assert_array_equal(trace["swing"].sel(leg="FL").values, walk.data.get("swing")[:, 0])
    frame = walk.to_dataframe()
    assert list(frame.index) == list(walk.manifest.topology.legs) and {"side", "segment", "n_steps"} <= set(frame)
    assert "circuit hash" in walk._repr_html_() and walk.manifest.circuit_hash in walk._repr_html_()


def test_plot_footfall_draws_on_the_given_axes(walk) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert walk.plot_footfall(ax=ax) is ax
    assert [t.get_text() for t in ax.get_yticklabels()] == walk.data.topology.plot_order()


def test_a_run_without_out_keeps_its_temporary_folder_while_the_record_lives() -> None:
    run = nwn.run(body="frozen", duration=0.5, progress=False)
    folder = run.path
    assert (folder / "trace.npz").is_file()
    del run
    gc.collect()
    assert not folder.exists()


def test_load_run_refuses_a_changed_trace_and_an_old_manifest(tmp_path) -> None:
    changed = tmp_path / "changed"
    shutil.copytree(STORED, changed)
    data = bytearray((changed / "trace.npz").read_bytes())
    data[-40] ^= 0xFF
    (changed / "trace.npz").write_bytes(bytes(data))
    with pytest.raises(nwn.UsageError, match="trace.npz is not the file the run wrote"):
        nwn.load_run(changed)
    old = tmp_path / "old"
    shutil.copytree(STORED, old)
    manifest = json.loads((old / "manifest.json").read_text())
    (old / "manifest.json").write_text(json.dumps({**manifest, "schema": "nwn.run.manifest/2"}))
    with pytest.raises(nwn.UsageError, match="written by nwn 0.2"):
        nwn.load_run(old)


def test_bad_arguments_raise_usage_errors_with_the_fix() -> None:
    with pytest.raises(nwn.UsageError, match="--duration must be a positive number"):
        nwn.run(duration=-1)
    with pytest.raises(nwn.UsageError, match=r"unknown experiment 'backwards' \(did you mean 'backward'\?\)"):
        nwn.run(experiment="backwards")
    with pytest.raises(nwn.UsageError, match="nothing to sweep"):
        nwn.sweep(out="unused")
    with pytest.raises(nwn.CircuitError, match="file not found"):
        nwn.run("no_such_circuit.yaml")
    assert issubclass(nwn.UsageError, nwn.CircuitError)


def test_a_sweep_record_resumes_and_tabulates(tmp_path) -> None:
    kwargs = dict(experiment="knebel_all", velocity=[10, 30], params={"R5c": [0.1, 0.3]}, duration=1, workers=1,
                  out=tmp_path / "grid", progress=False)
    first = nwn.sweep(**kwargs)
    assert first.simulated == 4 and first.kept == 0 and not first.errors
    frame = first.to_dataframe()
    assert list(frame["velocity"]) == [10.0, 10.0, 30.0, 30.0] and list(frame["R5c"]) == [0.1, 0.3, 0.1, 0.3]
    assert [run.manifest.sweep.point_hash for run in first.runs] == [r.manifest.sweep.point_hash for r in first.runs]
    again = nwn.sweep(**kwargs)
    assert again.simulated == 0 and again.kept == 4
    loaded = nwn.load_sweep(tmp_path / "grid")
    assert [row["run"] for row in loaded.rows] == list(frame.index)


def test_compare_diff_and_report(walk, tmp_path) -> None:
    comparison = nwn.compare(walk, STORED, bootstrap=200, out=tmp_path / "cmp")
    table = comparison.to_dataframe()
    assert {"a_mean", "b_mean", "difference", "ci_low", "ci_high"} <= set(table.columns)
    assert (tmp_path / "cmp" / "compare.json").is_file() and "B - A" in comparison.table()
    from nwn_dsl.library import library_path

    changes = nwn.diff(overlays=[library_path("neurowalknet/experiments/backward.yaml")])
    assert changes and "params" in changes.counts()
    page = nwn.report(walk, tmp_path / "page.html")
    assert page == tmp_path / "page.html" and "<html" in page.read_text()


def test_figure_set_claims_are_records(tmp_path) -> None:
    data = {"figures": {"fig3": {"claims": [{"claim": "50 mV: tripod gait", "paper": "tripod", "measured": "tripod",
                                              "tolerance": None, "holds": True, "quick": False}]}}}
    figures = nwn.FigureSet(tmp_path, data)
    claim = figures.claims[0]
    assert (claim.figure, claim.claim, claim.holds) == ("fig3", "50 mV: tripod gait", True)
    assert figures.held == 1 and list(figures.to_dataframe()["figure"]) == ["fig3"]
    with pytest.raises(AttributeError):
        claim.holds = False
