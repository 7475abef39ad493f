"""Bounded everything: counts from flags and files are checked before anything is allocated, and
input at fault is exit 2 with one line naming it, within seconds (each probe: 30 s at most).

The examples of issue 21: ``--duration 1e12``, ``--physics-dt 1e-12``, ``--seeds 0-1000000000
--dry-run``, ``compare --bootstrap 1e15``, ``bench --duration nan``, ``--sweep-repeats 0``,
``--ticks 0``, deeply nested or wrongly typed ``manifest.json``/``summary.json``, a non-UTF-8 or
oversized ``results.csv``, an ``INCOMPLETE`` marker, a FIFO or device named by a manifest, and a
forged trace header.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from nwn_testing import PROBE_TIMEOUT, error_line, nwn

from analysis.bounded import MAX_TABLE_BYTES
from nwn.limits import MAX_SWEEP_POINTS, MAX_TICKS

FROZEN = ["--experiment", "knebel_all", "--quiet"]


@pytest.fixture(scope="module")
def sample(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bounds")
    run, sweep = root / "run", root / "sweep"
    assert nwn("run", *FROZEN, "--duration", "2", "--out", run, timeout=180).returncode == 0
    assert nwn("sweep", *FROZEN, "--param", "R5ch=0,1", "--duration", "1", "--out", sweep,
               timeout=180).returncode == 0
    return {"run": run, "sweep": sweep}


@pytest.mark.parametrize("args, fragments", [
    (["run", "--duration", "1e12"], ["--duration 1e+12 s", f"limit of {MAX_TICKS} ticks"]),
    (["run", "--duration", "nan"], ["--duration must be a positive number"]),
    (["run", "--physics-dt", "1e-12", "--duration", "1"], ["--physics-dt 1e-12 s", "limit of 1000"]),
    (["run", "--seed", "-1"], ["--seed -1"]),
    (["sweep", *FROZEN, "--seeds", "0-1000000000", "--dry-run"], ["--seeds 0-1000000000", str(MAX_SWEEP_POINTS)]),
    (["sweep", *FROZEN, "--seeds", "0-400", "--param", "R5ch=" + ",".join(map(str, range(300))), "--dry-run"],
     ["sweep of 120300 points", str(MAX_SWEEP_POINTS)]),
    (["sweep", *FROZEN, "--seeds", "0-3", "--duration", "1e9", "--dry-run"], ["--duration 1e+09 s"]),
    (["sweep", *FROZEN, "--seeds", "0-3", "--workers", "100000", "--dry-run"], ["--workers 100000"]),
    (["bench", "--duration", "nan", "--closed-loop"], ["--duration must be a positive number", "nan"]),
    (["bench", "--sweep", "--sweep-repeats", "0"], ["--sweep-repeats 0"]),
    (["bench", "--ticks", "0", "--engine"], ["--ticks 0"]),
    (["bench", "--ticks", "100000000000", "--engine"], ["--ticks 100000000000", "limit"]),
    (["bench", "--sweep", "--sweep-duration", "inf"], ["--sweep-duration"]),
])
def test_counts_beyond_their_limits_are_one_line(tmp_path, args, fragments):
    error_line(nwn(*args, "--out", tmp_path / "out") if args[0] in ("run", "sweep") else nwn(*args), *fragments)
    assert not (tmp_path / "out").exists()


def test_a_bootstrap_beyond_its_limit_is_one_line(sample):
    error_line(nwn("compare", sample["run"], sample["run"], "--bootstrap", str(10 ** 15)), "--bootstrap", "limit")
    error_line(nwn("compare", sample["run"], sample["run"], "--bootstrap", "1e15"), "--bootstrap")


def test_a_duration_from_a_run_block_beyond_the_limit_names_the_file(tmp_path):
    overlay = tmp_path / "long.yaml"
    overlay.write_text("nwn: 1\noverlay: long\nrun:\n  body: frozen\n  duration: 50000\n")
    line = error_line(nwn("run", "-o", overlay, "--out", tmp_path / "out", "--quiet"), "duration 50000 s")
    assert "long.yaml" in line


def _nest(depth: int) -> str:
    return "[" * depth + "]" * depth


def _retyped(**fields) -> callable:
    """The run's own manifest with ``fields`` replaced by values of the wrong type."""
    def change(manifest: dict) -> str:
        return json.dumps({**manifest, **fields})
    return change


BAD_MANIFESTS = {
    "nested": (_nest(100_000), "nested deeper"),
    "nested under a key": ('{"a": ' + _nest(70) + "}", "nested deeper than 64"),
    "topology a number": (_retyped(topology=5), "topology"),
    "legs a string": (_retyped(topology={"legs": "FL"}), "topology"),
    "duration a string": (_retyped(duration="x"), "duration"),
    "circuit a list": (_retyped(circuit=[]), "circuit"),
    "file records of the wrong type": (_retyped(files={"trace.npz": {"size": "big", "sha256": 5}}), "files"),
    "a list": ("[1, 2]", "manifest.json"),
    "NaN": ('{"x": NaN}', "NaN is not JSON"),
    "not UTF-8": (b"\xff\xfe{}", "not UTF-8"),
}
#: Every bad manifest through ``analyze``; a few through ``report`` and ``compare`` (the same reader).
CASES = [(name, "analyze") for name in BAD_MANIFESTS] + [
    (name, command) for name in ("nested", "duration a string", "not UTF-8") for command in ("report", "compare")]


@pytest.mark.parametrize("case, command", CASES)
def test_nested_or_wrongly_typed_json_is_exit_2(sample, tmp_path, case, command):
    text, fragment = BAD_MANIFESTS[case]
    run = tmp_path / "run"
    shutil.copytree(sample["run"], run)
    if callable(text):
        text = text(json.loads((run / "manifest.json").read_text()))
    (run / "manifest.json").write_bytes(text if isinstance(text, bytes) else text.encode())
    argv = {"analyze": ["analyze", run], "report": ["report", run, "--out", tmp_path / "p.html"],
            "compare": ["compare", run, run, "--out", tmp_path / "cmp"]}[command]
    error_line(nwn(*argv), fragment)


def test_a_nested_summary_is_exit_2_for_the_report(sample, tmp_path):
    """analyze and compare compute the summary from the trace; the report reads the saved one."""
    run = tmp_path / "run"
    shutil.copytree(sample["run"], run)
    (run / "summary.json").write_text(_nest(100_000))
    error_line(nwn("report", run, "--out", tmp_path / "p.html"), "summary.json")


def test_an_incomplete_marker_is_exit_2(sample, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(sample["run"], run)
    (run / "INCOMPLETE").write_text("killed\n")
    error_line(nwn("analyze", run), "incomplete", "INCOMPLETE")
    error_line(nwn("report", run, "--out", tmp_path / "p.html"), "incomplete")
    error_line(nwn("compare", run, sample["run"], "--out", tmp_path / "cmp"), "incomplete")


def _forged(shape: tuple) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buf.getvalue() + b"\0" * 64


def _garbled() -> bytes:
    """A ``.npy`` header that stops inside its dict (numpy's tokenizer fails on it: found by the fuzzer)."""
    header = b"{'descr': '<f8', 'fortran_order': False, 'shape': (3,\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header + b"\0" * 24


@pytest.mark.parametrize("member", [_forged((10 ** 14,)), _forged((2 ** 40, 6, 3)), b"\x93NUMPY garbage", _garbled()],
                         ids=["huge shape", "huge 3-d shape", "garbage", "garbled header"])
def test_a_forged_trace_header_allocates_nothing(sample, tmp_path, member):
    """A trace whose header claims terabytes, recorded in a manifest forged to match it."""
    run = tmp_path / "run"
    shutil.copytree(sample["run"], run)
    with zipfile.ZipFile(run / "trace.npz", "w") as zf:
        zf.writestr("t.npy", member)
    error_line(nwn("analyze", run), "trace.npz", "not the file the run wrote")
    data = (run / "trace.npz").read_bytes()
    manifest = json.loads((run / "manifest.json").read_text())
    manifest["files"]["trace.npz"] = {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    (run / "manifest.json").write_text(json.dumps(manifest))
    error_line(nwn("analyze", run), "corrupt trace")


def _patched_trace(run: Path, offset: int, value: int) -> None:
    """Patch two bytes of every central-directory record of the trace, recorded by a forged manifest."""
    data = bytearray((run / "trace.npz").read_bytes())
    start = data.find(b"PK\x01\x02")
    while start >= 0:
        data[start + offset:start + offset + 2] = value.to_bytes(2, "little")
        start = data.find(b"PK\x01\x02", start + 4)
    (run / "trace.npz").write_bytes(bytes(data))
    manifest = json.loads((run / "manifest.json").read_text())
    manifest["files"]["trace.npz"] = {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}
    (run / "manifest.json").write_text(json.dumps(manifest))


@pytest.mark.parametrize("offset, value, fragment", [(6, 207, "version"), (8, 1, "encrypted"), (10, 99, "method")],
                         ids=["zip version 20.7", "encrypted member", "unknown compression"])
def test_a_trace_zip_of_features_zipfile_refuses_is_corrupt(sample, tmp_path, offset, value, fragment):
    """Found by the fuzzer: zipfile raises NotImplementedError or RuntimeError, not BadZipFile, for these."""
    run = tmp_path / "run"
    shutil.copytree(sample["run"], run)
    _patched_trace(run, offset, value)
    error_line(nwn("analyze", run), "corrupt trace", fragment)


def test_a_fifo_or_device_as_a_run_file_does_not_hang(sample, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(sample["run"], run)
    (run / "manifest.json").unlink()
    os.mkfifo(run / "manifest.json")
    error_line(nwn("analyze", run), "not a regular file")
    (run / "manifest.json").unlink()
    (run / "manifest.json").symlink_to("/dev/zero")
    error_line(nwn("analyze", run), "not a regular file")
    (run / "manifest.json").unlink()
    manifest = json.loads((sample["run"] / "manifest.json").read_text())
    manifest["circuit"]["files"] = [{"path": "/dev/zero", "sha256": "0" * 64}]
    manifest["body"]["description"] = "/dev/zero"
    (run / "manifest.json").write_text(json.dumps(manifest))
    assert nwn("report", run, "--out", tmp_path / "p.html", timeout=PROBE_TIMEOUT * 2).returncode == 0


@pytest.mark.parametrize("content, fragment", [
    (b"run,x\n\xff\xfe,1\n", "not UTF-8"),
    (None, "more than the limit"),
    (b'run,x\n"' + b"y" * 200_000 + b'",1\n', "not a results table"),
])
def test_a_bad_results_table_is_exit_2(sample, tmp_path, content, fragment):
    sweep = tmp_path / "sweep"
    shutil.copytree(sample["sweep"], sweep)
    with (sweep / "results.csv").open("wb") as fh:
        if content is None:  # sparse: nothing is written, the size alone is over the limit
            fh.truncate(MAX_TABLE_BYTES + 1)
        else:
            fh.write(content)
    error_line(nwn("report", sweep, "--out", tmp_path / "p.html", timeout=PROBE_TIMEOUT * 2), "results.csv", fragment)
