"""What a run pays for besides simulating: no plots unless asked, no schema on a cache hit,
and run files made in memory that equal what the analysis reads back from disk."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis.run_dir import encode_npz
from analysis.summary import analyze
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import RunSpec, default_circuit
from nwn_dsl.cache import compile_cached, enabled

REPO = Path(__file__).resolve().parent.parent


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=300)


def test_run_without_plots_writes_and_imports_no_plotting(tmp_path) -> None:
    out = tmp_path / "run"
    compile_cached(default_circuit())  # the run below is a cache hit
    proc = _python("import sys\nfrom nwn.cli.main import main\n"
                   f"rc = main(['run', '--body', 'frozen', '--duration', '1', '--out', {str(out)!r}, '--quiet'])\n"
                   "print('matplotlib' in sys.modules, 'nwn_dsl.model' in sys.modules, rc)")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == f"False {not enabled()} 0"
    assert "--plots" in proc.stdout
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "summary.json", "trace.npz"]
    assert json.loads((out / "summary.json").read_text())["files"] == ["summary.json"]


@pytest.mark.skipif(not enabled(), reason="the compiled-circuit cache is turned off (NWN_NO_CACHE)")
def test_cache_hit_builds_no_schema_and_loads_the_graph_on_first_use() -> None:
    circuit = default_circuit()
    compiled = compile_cached(circuit)
    heavy = ("nwn_dsl.api", "nwn_dsl.model", "nwn_dsl.checks", "networkx")
    proc = _python("import sys\nfrom nwn_dsl.cache import compile_cached\n"
                   f"c = compile_cached({str(circuit)!r})\n"
                   f"print(c.content_hash(), [m for m in {heavy!r} if m in sys.modules])\n"
                   "print(c.graph.number_of_nodes(), sorted(c.graph.graph['instances']), 'networkx' in sys.modules)")
    assert proc.returncode == 0, proc.stderr
    first, second = proc.stdout.splitlines()
    assert first == f"{compiled.content_hash()} []"
    assert second == f"{compiled.graph.number_of_nodes()} {sorted(compiled.graph.graph['instances'])} True"


def test_summary_made_in_memory_equals_the_one_read_from_the_files(tmp_path) -> None:
    config = RunSpec(circuit=default_circuit(), duration=2.0, body="frozen", record=["FL.state.swing"])
    run = run_experiment(config, tmp_path / "run", quiet=True)
    path, summary = run.path, run.summary
    written = (path / "summary.json").read_bytes()
    assert json.loads(written) == summary and summary["run"]["path"] == str(path)
    analyze(path, quiet=True, plots=False)
    assert (path / "summary.json").read_bytes() == written


def test_trace_bytes_are_deterministic_and_numpy_reads_them() -> None:
    arrays = {"t": np.arange(500) * 0.01, "legs": np.array(["FL", "FR"]), "swing": np.zeros((500, 2), bool),
              "mn": np.linspace(0, 1, 500 * 2 * 3).reshape(500, 2, 3)}
    data = encode_npz(arrays)
    assert encode_npz({k: v.copy() for k, v in arrays.items()}) == data
    with np.load(io.BytesIO(data), allow_pickle=False) as npz:
        assert npz.files == list(arrays)
        for name, value in arrays.items():
            np.testing.assert_array_equal(npz[name], value)
            assert npz[name].dtype == value.dtype



def test_the_generated_urdf_is_cached_and_equals_a_fresh_one(tmp_path, monkeypatch) -> None:
    from simulate.bodies.description import load_body_description
    from simulate.bodies.urdf import _rotation, urdf_and_orientation, urdf_string

    monkeypatch.setenv("NWN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("NWN_NO_CACHE", raising=False)
    description = load_body_description()
    first = urdf_and_orientation(description, "start")
    assert len(list((tmp_path / "cache" / "urdf").glob("*.json"))) == 1
    assert first == urdf_and_orientation(description, "start")  # read back from the entry
    assert first[0] == urdf_string(description, "start")
    assert first[1] == list(_rotation(description.main_body.frame.rotation).as_quat())
    assert urdf_and_orientation(description, "default")[0] == urdf_string(description, "default")
    code = ("import sys, os\n"
            f"os.environ['NWN_CACHE_DIR'] = {str(tmp_path / 'cache')!r}\n"
            "from simulate.bodies.description import load_body_description\n"
            "from simulate.bodies.urdf import urdf_and_orientation\n"
            "urdf_and_orientation(load_body_description(), 'start')\n"
            "print('scipy.spatial' in sys.modules)")
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split()[-1] == "False"  # a cache hit needs no rotations
