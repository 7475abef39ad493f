"""Hostile input to the language layer and the terminal (issue 21, items 2, 5 and 6).

Real files, the real ``nwn`` command in a subprocess (at most 30 s per call: a hang fails the
test), a real cache folder: a cache file that runs code when unpickled, an entry copied over
another request's, truncated and hand-edited entries; named pipes, the zero device, symbolic
link loops and oversized files given as circuits, includes or overlays; a label that would
retitle the terminal or clear the screen.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import pickle
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from nwn_testing import write, write_rich

from nwn_dsl import CircuitError, codec, compile_circuit
from nwn_dsl import expr as ex
from nwn_dsl.cache import cache_dir, compile_cached
from nwn_dsl.diff import MAX_FOCUS_HOPS, focus
from nwn_dsl.errors import printable
from nwn_dsl.inputs import MAX_INPUT_BYTES
from nwn_dsl.library import library_path

REPO = Path(__file__).resolve().parent.parent
TIMEOUT = 30
HEXAPOD = library_path("neurowalknet/hexapod.yaml")

pytestmark = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes and symbolic links (POSIX)")


def nwn(*args, cwd: Path, cache: Path) -> subprocess.CompletedProcess:
    """``nwn ARGS`` in a fresh interpreter with its own cache folder; fails the test after 30 s."""
    env = {k: v for k, v in os.environ.items() if k != "NWN_NO_CACHE"}
    env["NWN_CACHE_DIR"] = str(cache)
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=TIMEOUT)


def assert_refused(proc: subprocess.CompletedProcess, *names: str) -> str:
    """Exit 2 with one line on stderr that names every one of ``names``; returns the line."""
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]
    for name in names:
        assert name in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    monkeypatch.setenv("NWN_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("NWN_NO_CACHE", raising=False)
    return cache_dir()


def _only_entry(folder: Path) -> Path:
    [entry] = sorted(folder.glob("*.npz"))
    return entry


def _is_cache_hit(path: Path, overlays=(), params=None) -> bool:
    return "_packed_graph" in compile_cached(path, overlays, params).__dict__


# ----------------------------------------------------------------------------- the compiled-circuit cache


class _WritesMarker:
    """Unpickling this runs ``open(marker, 'w').write('ran')``."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return exec, (f"open({self.marker!r}, 'w').write('ran')",)


def test_a_cache_file_that_runs_code_when_unpickled_is_never_run_by_nwn_run(tmp_path, cache):
    armed = tmp_path / "armed"
    pickle.loads(pickle.dumps(_WritesMarker(armed)))
    assert armed.exists()  # the crafted bytes do run code when unpickled
    compile_cached(HEXAPOD)
    entry = _only_entry(cache)
    marker = tmp_path / "marker"
    entry.write_bytes(pickle.dumps(_WritesMarker(marker)))
    entry.with_suffix(".pkl").write_bytes(pickle.dumps(_WritesMarker(marker)))  # the old entry name, too

    proc = nwn("run", "--body", "frozen", "--duration", "0.1", "--out", tmp_path / "run", "--quiet",
               cwd=tmp_path, cache=cache.parent)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert not marker.exists()
    with np.load(entry, allow_pickle=False) as npz:  # rebuilt in place: plain arrays again
        assert "meta.json" in npz.files
    assert _is_cache_hit(HEXAPOD)


def test_an_npz_entry_holding_pickled_objects_is_rebuilt_without_unpickling(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    good = compile_cached(path)
    entry = _only_entry(cache)
    marker = tmp_path / "marker"
    evil = np.empty(1, dtype=object)
    evil[0] = _WritesMarker(marker)
    with open(entry, "wb") as f:
        np.savez(f, meta=evil, graph=evil)
    assert compile_cached(path).content_hash() == good.content_hash()
    assert not marker.exists()
    assert _is_cache_hit(path)


def test_an_entry_copied_over_another_requests_entry_is_not_used_by_nwn_run(tmp_path, cache):
    """The issue's example: the base circuit's entry in place of the one for ``--set R1a=0``."""
    base = compile_cached(HEXAPOD)
    base_entry = _only_entry(cache)
    compile_cached(HEXAPOD, params={"R1a": 0.0})
    [r1a_entry] = [e for e in cache.glob("*.npz") if e != base_entry]
    shutil.copyfile(base_entry, r1a_entry)
    fresh = compile_circuit(HEXAPOD, params={"R1a": 0.0})
    assert fresh.content_hash() != base.content_hash()
    assert not np.array_equal(fresh.inj_gain, base.inj_gain)  # R1a is a coupling gain

    out = tmp_path / "run"
    proc = nwn("run", "--set", "R1a=0", "--body", "frozen", "--duration", "0.1", "--out", out, "--quiet",
               cwd=tmp_path, cache=cache.parent)
    assert proc.returncode == 0, proc.stderr[-2000:]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["params"]["R1a"] == 0.0
    assert manifest["circuit"]["hash"] == fresh.content_hash()  # the circuit the run compiled and stepped
    again = compile_cached(HEXAPOD, params={"R1a": 0.0})  # the entry was rebuilt for its own request
    assert "_packed_graph" in again.__dict__
    np.testing.assert_array_equal(again.inj_gain, fresh.inj_gain)
    assert (again.we != fresh.we).nnz == 0 and (again.wi != fresh.wi).nnz == 0


def _truncate(entry: Path) -> None:
    entry.write_bytes(entry.read_bytes()[: entry.stat().st_size // 2])


def _flip_a_byte(entry: Path) -> None:
    data = bytearray(entry.read_bytes())
    data[len(data) // 2] ^= 0x40
    entry.write_bytes(bytes(data))


def _edit_an_array_by_hand(entry: Path) -> None:
    """A valid npz again, with every member and the metadata kept but the float arrays doubled."""
    with zipfile.ZipFile(entry) as z:
        members = {name: z.read(name) for name in z.namelist()}
    with np.load(entry, allow_pickle=False) as npz:
        doubled = npz["arrays-float64"] * 2.0
    buf = io.BytesIO()
    np.lib.format.write_array(buf, doubled, allow_pickle=False)
    members["arrays-float64.npy"] = buf.getvalue()
    with zipfile.ZipFile(entry, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)


def _foreign_npz(entry: Path) -> None:
    with open(entry, "wb") as f:
        np.savez(f, **{"meta.json": np.frombuffer(b'{"format": 2}', dtype=np.uint8), "arrays-int64": np.arange(3)})


CORRUPTIONS = {
    "truncated": _truncate,
    "garbage": lambda e: e.write_bytes(os.urandom(4096)),
    "empty": lambda e: e.write_bytes(b""),
    "flipped byte": _flip_a_byte,
    "edited by hand": _edit_an_array_by_hand,
    "foreign npz": _foreign_npz,
}


@pytest.mark.parametrize("corrupt", list(CORRUPTIONS), ids=list(CORRUPTIONS))
def test_a_bad_entry_is_compiled_afresh_and_replaced(tmp_path, cache, corrupt):
    path = write_rich(tmp_path / "c")
    good = compile_cached(path)
    entry = _only_entry(cache)
    CORRUPTIONS[corrupt](entry)
    assert compile_cached(path).content_hash() == good.content_hash()
    assert _only_entry(cache) == entry and _is_cache_hit(path)


def test_an_entry_of_another_overlay_is_not_used(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    overlay = tmp_path / "c" / "o.yaml"
    plain = compile_cached(path)
    entry = _only_entry(cache)
    patched = compile_cached(path, [overlay])
    [other] = [e for e in cache.glob("*.npz") if e != entry]
    shutil.copyfile(other, entry)
    assert compile_cached(path).content_hash() == plain.content_hash() != patched.content_hash()


def test_a_folder_in_place_of_an_entry_only_costs_a_compilation(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    good = compile_cached(path)
    entry = _only_entry(cache)
    entry.unlink()
    entry.mkdir()
    assert compile_cached(path).content_hash() == good.content_hash()
    assert entry.is_dir()


def test_a_pipe_in_place_of_an_entry_or_of_a_file_it_lists_does_not_block(tmp_path, cache):
    path = write_rich(tmp_path / "c")
    compile_cached(path)
    entry = _only_entry(cache)
    entry.unlink()
    os.mkfifo(entry)
    code = ("from nwn_dsl.cache import compile_cached\n"
            f"c = compile_cached({str(path)!r})\n"
            "print('_packed_graph' in c.__dict__)\n")
    run = [sys.executable, "-c", code]
    env = {**os.environ, "NWN_CACHE_DIR": str(cache.parent)}
    proc = subprocess.run(run, env=env, capture_output=True, text=True, timeout=TIMEOUT, cwd=REPO)
    assert proc.returncode == 0 and proc.stdout.split() == ["False"], proc.stderr[-2000:]
    assert entry.is_file()  # replaced by a real entry

    included = (tmp_path / "c" / "cell_more.yaml").resolve()
    assert str(included) in compile_cached(path).files
    included.unlink()
    os.mkfifo(included)
    proc = subprocess.run(run, env=env, capture_output=True, text=True, timeout=TIMEOUT, cwd=REPO)
    assert proc.returncode != 0, proc.stderr[-2000:]
    assert "include 'cell_more.yaml': cannot read a named pipe" in proc.stderr, proc.stderr[-2000:]


def _assert_same(a, b, where: str) -> None:
    assert type(a) is type(b), where
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=True), where
    elif sp.issparse(a):
        for part in ("data", "indices", "indptr"):
            _assert_same(getattr(a, part), getattr(b, part), f"{where}.{part}")
    elif isinstance(a, nx.MultiDiGraph):
        assert list(a.nodes(data=True)) == list(b.nodes(data=True)), where
        assert list(a.edges(keys=True, data=True)) == list(b.edges(keys=True, data=True)), where
        assert list(a.in_edges(keys=True, data=True)) == list(b.in_edges(keys=True, data=True)), where
        assert a.graph == b.graph, where
    else:
        assert a == b, where


def test_a_cache_hit_equals_a_fresh_compilation_field_by_field(tmp_path, cache):
    """Every construct of the language (the rich circuit and its overlay) survives the entry:
    arrays with their dtypes, matrices, programs, expressions, tuples, and the graph in the
    order of its nodes, successors and predecessors."""
    path = write_rich(tmp_path / "c")
    overlays = [tmp_path / "c" / "o.yaml"]
    compile_cached(path, overlays)
    hit = compile_cached(path, overlays)
    assert "_packed_graph" in hit.__dict__
    fresh = compile_circuit(path.resolve(), [o.resolve() for o in overlays])
    for f in dataclasses.fields(fresh):
        _assert_same(getattr(fresh, f.name), getattr(hit, f.name), f.name)


def test_the_cache_keys_on_the_bytes_each_compilation_read(tmp_path):
    """Every file read inside a block is noted with the digest of the bytes parsed, also in
    nested blocks whose logs are equal when the inner one closes."""
    from nwn_dsl.yamlio import load_yaml, recorded_reads

    path = write_rich(tmp_path)
    with recorded_reads() as outer:
        with recorded_reads() as inner:
            compiled = compile_circuit(path)
        assert inner == outer and sorted(inner) == sorted(compiled.files)
        load_yaml(tmp_path / "o.yaml")
    overlay = str((tmp_path / "o.yaml").resolve())
    assert overlay in outer and overlay not in inner
    assert outer[overlay] == hashlib.sha256((tmp_path / "o.yaml").read_bytes()).hexdigest()


def test_the_codec_builds_only_its_own_classes():
    value = {"t": (1, 2.5, None), "k": {3: "x"}, "$": "tagged key", "e": ex.Call("min", (ex.Name("a"), ex.Num(1.0)))}
    assert codec.loads(codec.dumps(value)) == value
    for forged in (b'{"$": "Popen", "args": ["sh"]}', b'{"$": "Num", "value": 1, "pos": 0, "extra": 1}',
                   b'{"$": "tuple"}'):
        with pytest.raises(ValueError):
            codec.loads(forged)
    with pytest.raises(TypeError):
        codec.dumps({"x": object()})


# ----------------------------------------------------------------------------- bounded, regular input files


TINY = """\
nwn: 1
circuit: tiny
units:
  - {name: a, kind: leaky}
"""


@pytest.fixture
def folder(tmp_path) -> Path:
    """A tiny circuit, a pipe, a link loop, a self link and an oversized file, all beside each other."""
    write(tmp_path, "c.yaml", TINY)
    os.mkfifo(tmp_path / "pipe.yaml")
    os.symlink("loop_b.yaml", tmp_path / "loop_a.yaml")
    os.symlink("loop_a.yaml", tmp_path / "loop_b.yaml")
    os.symlink("self.yaml", tmp_path / "self.yaml")
    with open(tmp_path / "big.yaml", "wb") as f:  # sparse: nothing is written
        f.truncate(MAX_INPUT_BYTES + 1)
    return tmp_path


COMMANDS = {
    "validate": ["validate", "c.yaml"],
    "info": ["info", "c.yaml"],
    "diagram": ["diagram", "c.yaml", "--format", "dot", "--out", "d.dot"],
    "diff": ["diff", "c.yaml"],
    "run": ["run", "c.yaml", "--body", "frozen", "--duration", "0.1", "--out", "run"],
}
BAD_OVERLAYS = {"pipe.yaml": "named pipe", "/dev/zero": "character device", "self.yaml": "symbolic link loop",
                "loop_a.yaml": "symbolic link loop", "big.yaml": f"more than the {MAX_INPUT_BYTES} bytes"}


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("overlay", ["pipe.yaml", "/dev/zero"])
def test_an_overlay_that_is_a_pipe_or_a_device_is_refused_at_once(folder, command, overlay):
    proc = nwn(*COMMANDS[command], "-o", overlay, cwd=folder, cache=folder / "cache")
    assert_refused(proc, overlay, BAD_OVERLAYS[overlay], "regular file")


@pytest.mark.parametrize("overlay", ["self.yaml", "loop_a.yaml", "big.yaml"])
@pytest.mark.parametrize("command", ["validate", "run"])
def test_an_overlay_link_loop_or_an_oversized_overlay_is_refused(folder, command, overlay):
    proc = nwn(*COMMANDS[command], "-o", overlay, cwd=folder, cache=folder / "cache")
    assert_refused(proc, overlay, BAD_OVERLAYS[overlay])


@pytest.mark.parametrize("circuit", ["pipe.yaml", "/dev/zero", "self.yaml", "big.yaml"])
def test_a_circuit_that_is_no_regular_file_or_too_big_is_refused(folder, circuit):
    assert_refused(nwn("validate", circuit, cwd=folder, cache=folder / "cache"), circuit, BAD_OVERLAYS[circuit])


@pytest.mark.parametrize(("include", "expected"), [
    ("link.yaml", "forms a cycle"),  # link.yaml -> c2.yaml: the file includes itself through a link
    ("self.yaml", "symbolic link loop"),
    ("loop_a.yaml", "symbolic link loop"),
    ("pipe.yaml", "named pipe"),
    ("big.yaml", "more than the"),
])
def test_an_include_through_a_link_loop_or_of_a_pipe_is_a_located_error(folder, include, expected):
    write(folder, "c2.yaml", TINY.replace("circuit: tiny", f"circuit: tiny\ninclude: [{include}]"))
    os.symlink("c2.yaml", folder / "link.yaml")
    line = assert_refused(nwn("validate", "c2.yaml", cwd=folder, cache=folder / "cache"), include, expected)
    assert line.startswith("c2.yaml:3:"), line


def test_diff_refuses_a_focus_beyond_its_limit_before_anything_loops(folder):
    proc = nwn("diff", "c.yaml", "--format", "svg", "--focus", "1000000000000", cwd=folder, cache=folder / "cache")
    assert_refused(proc, "--focus", str(MAX_FOCUS_HOPS))


def test_focus_stops_when_nothing_more_is_reachable_and_checks_its_limit(tmp_path):
    from nwn_dsl.api import circuit_graph
    from nwn_dsl.diff import diff_graphs, highlight_graph

    path = write_rich(tmp_path)
    a, b = circuit_graph(path), circuit_graph(path, [tmp_path / "o.yaml"])
    diff = diff_graphs(a, b)
    instance = next(iter(diff.instances()))
    H = highlight_graph(a, b, diff, instance)
    assert set(focus(H, MAX_FOCUS_HOPS)) == set(focus(H, 50))
    with pytest.raises(ValueError, match="hops"):
        focus(H, MAX_FOCUS_HOPS + 1)


def test_run_names_velocity_when_it_is_not_a_finite_number(folder):
    for value in ("nan", "0:nan", "inf"):
        proc = nwn("run", "c.yaml", "--velocity", value, "--body", "frozen", "--out", "run", cwd=folder,
                   cache=folder / "cache")
        assert_refused(proc, "--velocity", value)


def test_an_unreadable_file_inside_the_library_folder_does_not_stop_the_listing(tmp_path):
    from nwn_dsl.library import library_circuits

    shutil.copytree(library_path("neurowalknet"), tmp_path / "neurowalknet")
    os.mkfifo(tmp_path / "neurowalknet" / "stuck.yaml")
    assert [c.name for c in library_circuits(tmp_path)] == ["hexapod"]


# ----------------------------------------------------------------------------- terminal-safe output


TITLE, CLEAR = "\x1b]0;pwned\x07", "\x1b[2J"


def _no_controls(text: str) -> None:
    assert not any(c in text for c in "\x1b\x07\r\x9b"), repr(text)


def test_diff_prints_a_label_with_escape_sequences_visibly_escaped(tmp_path):
    write(tmp_path, "c.yaml",
          'nwn: 1\ncircuit: tiny\nunits:\n  - {name: a, kind: leaky, label: "x \\e]0;pwned\\a y"}\n')
    write(tmp_path, "o.yaml", 'nwn: 1\noverlay: o\nunits:\n  override:\n    a: {label: "z \\e[2J w"}\n')
    proc = nwn("diff", "c.yaml", "-o", "o.yaml", cwd=tmp_path, cache=tmp_path / "cache")
    assert proc.returncode == 0, proc.stderr[-2000:]
    _no_controls(proc.stdout)
    assert printable(TITLE) in proc.stdout and printable(CLEAR) in proc.stdout
    assert "\\x1b]0;pwned\\x07" in proc.stdout and "\\x1b[2J" in proc.stdout


def test_info_validate_and_errors_print_names_from_files_escaped(tmp_path):
    write(tmp_path, "c.yaml", 'nwn: 1\ncircuit: "t\\e[2Jx"\nunits:\n  - {name: a, kind: leaky}\n')
    write(tmp_path, "bad.yaml", 'nwn: 1\ncircuit: t\nunits:\n  - {name: "a\\e]0;pwned\\a", kind: leaky}\n')
    info = nwn("info", "c.yaml", cwd=tmp_path, cache=tmp_path / "cache")
    assert info.returncode == 0 and info.stdout.startswith("circuit t\\x1b[2Jx "), info.stdout
    _no_controls(info.stdout)
    bad = nwn("validate", "bad.yaml", cwd=tmp_path, cache=tmp_path / "cache")
    line = assert_refused(bad, "bad.yaml:4:", "a\\x1b]0;pwned\\x07")
    _no_controls(line)


def test_printable_escapes_controls_and_keeps_other_text():
    assert printable(f"a{TITLE}b{CLEAR}\r\n\t\u202e\x9b") == "a\\x1b]0;pwned\\x07b\\x1b[2J\\x0d\\x0a\\x09\\u202e\\x9b"
    assert printable("FL.alpha → 3 µm, 名前, C:\\path") == "FL.alpha → 3 µm, 名前, C:\\path"
    assert printable(printable(TITLE)) == printable(TITLE)
    assert printable("bad \udcff name") == "bad \\udcff name"


def test_a_problem_quoting_a_control_character_stays_one_line():
    err = CircuitError("unit 'a\nb' is odd")
    assert str(err) == "<unknown>: unit 'a\\x0ab' is odd" and "\n" not in str(err)
