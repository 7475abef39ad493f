"""Small helpers for the language and engine tests: write circuits, compile, run both engines."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np
import pytest
import yaml
from nwn_browser import browser_executable

from nwn_dsl import CircuitError, compile_circuit
from simulate import Engine
from simulate.naive import NaiveEngine


def write(directory: Path, name: str, text: str) -> Path:
    """Write ``text`` (dedented) to ``directory/name`` and return the path."""
    path = Path(directory) / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


def make_circuit(directory: Path, module: str = "", *, dynamics: str = "{}", names: tuple[str, ...] = ("A",),
                 instance_params: str = "", circuit: str = "", module_name: str = "m") -> Path:
    """A circuit ``c.yaml`` with one module ``m`` (``m.yaml``, body ``module``) instantiated as ``names``.

    ``circuit`` is extra top-level YAML of the circuit document (global params, units, relations, ...).
    """
    params = f"\n  params: {instance_params}" if instance_params else ""
    write(directory, f"{module_name}.yaml", f"nwn: 1\nmodule: {module_name}\n" + textwrap.dedent(module).lstrip("\n"))
    text = (f"nwn: 1\ncircuit: t\ndynamics: {dynamics}\ninclude: [{module_name}.yaml]\n"
            f"instances:\n  module: {module_name}\n  names: [{', '.join(names)}]{params}\n"
            + textwrap.dedent(circuit).lstrip("\n"))
    return write(directory, "c.yaml", text)


def compile_module(directory: Path, module: str, **kwargs):
    """Compile a one-module circuit (see :func:`make_circuit`)."""
    return compile_circuit(make_circuit(directory, module, **kwargs))


def errors_of(path: Path, overlays=()) -> CircuitError:
    """The :class:`CircuitError` raised by compiling ``path`` (fails the test when none is raised)."""
    with pytest.raises(CircuitError) as info:
        compile_circuit(path, overlays)
    return info.value


def messages(err: CircuitError) -> list[str]:
    return [str(p) for p in err.problems]


def assert_problem(err: CircuitError, pattern: str, file: str | None = None, line: int | None = None,
                   column: int | None = None) -> None:
    """Some problem of ``err`` matches the regex ``pattern`` (and the given location, when given)."""
    for p in err.problems:
        if not re.search(pattern, p.message):
            continue
        if file is not None and not p.location.file.endswith(file):
            continue
        if line is not None and p.location.line != line:
            continue
        if column is not None and p.location.column != column:
            continue
        return
    raise AssertionError(f"no problem matching {pattern!r} at {file}:{line}:{column}; got:\n" + str(err))


def run_fast(compiled, n_ticks: int, inputs=None, batch: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Run the fast engine; returns (trajectory[steps, B, N] after every step, outputs[ticks, B, n_out])."""
    engine = Engine(compiled, batch=batch)
    outputs, rec = engine.run(n_ticks, inputs=inputs, record=list(compiled.names), every="step")
    return rec.values, outputs


def run_naive(compiled, n_ticks: int, inputs=None) -> tuple[np.ndarray, np.ndarray]:
    """Run the reference engine one step at a time; same shapes as :func:`run_fast` with B = 1."""
    engine = NaiveEngine(compiled)
    states, outputs = [], []
    for tick in range(n_ticks):
        if inputs is not None:
            engine.v[compiled.input_units] = np.asarray(inputs)[tick].reshape(-1)
        for _ in range(compiled.steps_per_tick):
            engine.step()
            states.append(engine.v.copy())
        outputs.append(engine.acc.copy())
        engine.acc[:] = 0.0
    return np.array(states)[:, None, :], np.array(outputs)[:, None, :]


def assert_bitwise_equal(a: np.ndarray, b: np.ndarray, what: str = "") -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"{what}: shapes {a.shape} != {b.shape}"
    if a.tobytes() != b.tobytes():
        diff = np.argwhere(~((a == b) | (np.isnan(a) & np.isnan(b))))
        raise AssertionError(f"{what}: not bit-identical; first differences at {diff[:5].tolist()}")


def simulate(compiled, n_ticks: int, inputs=None) -> dict[str, np.ndarray]:
    """Trajectories per unit name (``[steps]``) from the fast engine, checked bit for bit against the naive one."""
    fast, fast_out = run_fast(compiled, n_ticks, inputs)
    naive, naive_out = run_naive(compiled, n_ticks, inputs)
    assert_bitwise_equal(fast, naive, "fast vs naive states")
    assert_bitwise_equal(fast_out, naive_out, "fast vs naive outputs")
    return {name: fast[:, 0, i] for i, name in enumerate(compiled.names)}


def outputs_of(compiled, n_ticks: int, inputs=None) -> np.ndarray:
    """Outputs ``[ticks, n_out]`` of a single copy (fast engine, checked against the naive one)."""
    _, fast_out = run_fast(compiled, n_ticks, inputs)
    _, naive_out = run_naive(compiled, n_ticks, inputs)
    assert_bitwise_equal(fast_out, naive_out, "fast vs naive outputs")
    return fast_out[:, 0, :]


# ----------------------------------------------------------------------------- a circuit using everything

RICH_MODULE: dict = {
    "nwn": 1,
    "module": "cell",
    "description": "a cell",
    "params": {"k": 1, "gain2": "k * 2", "on": 1},
    "ports": ["out", "recv"],
    "aliases": {"active": "x > 1", "both": "active and on"},
    "include": ["cell_more.yaml"],
    "units": [
        {"name": "x", "iapp": "velocity * k", "ref": 1},
        {"name": "y", "kind": "bandpass", "bandpass": {"rise": 0.001, "fall": "0.1 * k"}, "max": 20},
        {"name": "out", "init": "k", "cm": 3},
        {"name": "out.inh", "twin_of": "out", "sign": "inhibitory"},
        {"name": "recv"},
        {"name": "code", "kind": "population", "size": 3, "driver": "x / 10", "ref": 10},
        {"name": "sensor", "kind": "input", "sensor": "angle", "init": 2},
        {"name": "bias", "kind": "constant", "init": 3},
        {"for": {"i": "0..2"}, "name": "ring.{i}", "ref": "20 + i"},
    ],
    "synapses": {
        "x -> y": 1,
        "y -| out": 0.5,
        "x -> out": "2 / (1 + y)",
        "out.inh -| recv": 0.5,
        "out -> recv": 1,
        "code.1 -> recv": "gain2",
    },
    "conditions": [
        {"name": "c", "phase": "post", "when": "both and step > 2", "iapp": {"out": 5}},
        {"name": "kick", "phase": "pre", "when": "on", "set": {"x": "x + 1"}, "scale": {"x -> y": 2}},
        {"name": "late", "phase": "after_injections", "set": {"recv": "min(recv, 40)"}},
    ],
    "injections": [{"name": "copy", "source": "x", "target": "recv", "gain": 0.5}],
    "outputs": [{"name": "o", "expr": "x - y", "command": "vel", "when": "not active"}],
}

RICH_MODULE_MORE: dict = {
    "nwn": 1,
    "module": "cell",
    "units": [{"for": {"j": [0, 1]}, "name": "extra.{j}", "iapp": "iapp(x) + j"}],
    "synapses": [{"for": {"j": "0..1"}, "extra.{j} -> ring.{j}": 1, "ring.{j+1} -| extra.{j}": 2}],
}

RICH_CIRCUIT: dict = {
    "nwn": 1,
    "circuit": "tiny",
    "description": "fuzz base",
    "dynamics": {"dt": 0.001, "steps_per_tick": 2, "cm": 4.5, "range": [0, 50], "output_range": [0, 50],
                 "input_cap": 80},
    "params": {"gain": 2, "half": "gain / 2"},
    "units": [{"name": "velocity", "kind": "input", "init": 30}],
    "aliases": {"fast": "velocity > 40"},
    "instances": {"module": "cell", "names": ["A", "B", "C"], "params": {"k": [1, 2, "half"], "on": [1, 0, 1]}},
    "relations": {
        "pair": {"roles": ["left", "right"], "pairs": [["A", "B"], ["B", "C"]]},
        "ring": {"roles": ["front", "back"], "pairs": [["A", "C"]]},
    },
    "couplings": [
        {"name": "c1", "relation": "pair", "from": "left", "to": "right", "source": "out", "target": "recv",
         "gain": "gain", "reset": True},
        {"name": "c2", "relation": "pair", "both": True, "source": "recv", "target": "recv",
         "gain": {"A-B": 1, "B-C": "half"}},
        {"name": "c3", "relation": "ring", "from": "back", "to": "front", "source": "out", "target": "recv"},
    ],
    "recordings": {"module": "cell", "swing": "x > y", "mn": ["x", "y"]},
    "include": ["cell.yaml"],
}

RICH_OVERLAY: dict = {
    "nwn": 1,
    "overlay": "patch",
    "params": {"gain": 3},
    "add_params": {"extra": 1},
    "dynamics": {"steps_per_tick": 1},
    "instances": {"params": {"on": [0, 0, 1]}},
    "units": {"add": [{"name": "speed", "kind": "constant", "init": 1}]},
    "modules": {
        "cell": {
            "params": {"k": 2},
            "units": {"override": {"out": {"init": 2}}, "add": [{"name": "new"}], "remove": ["bias"]},
            "synapses": {"override": {"x -> y": 2}, "remove": ["out -> recv"], "add": {"new -> out": 1}},
            "conditions": {"override": {"c": {"when": "x > 3"}}, "remove": ["late"],
                           "add": [{"name": "d", "phase": "before_clip", "set": {"new": 1}}]},
            "aliases": {"override": {"active": "x > 2"}},
        }
    },
    "couplings": {"override": {"c1": {"gain": 0}}, "remove": ["c3"]},
    "relations": {"add": {"other": {"roles": ["p", "q"], "pairs": [["C", "A"]]}}},
}

#: a small circuit that uses every construct: circuit, two parts of module "cell" and an overlay
RICH_FILES = {"c.yaml": RICH_CIRCUIT, "cell.yaml": RICH_MODULE, "cell_more.yaml": RICH_MODULE_MORE,
              "o.yaml": RICH_OVERLAY}


def write_rich(directory: Path) -> Path:
    """Write :data:`RICH_FILES` into ``directory``; returns the circuit file (overlay: ``o.yaml``)."""
    Path(directory).mkdir(parents=True, exist_ok=True)
    for name, doc in RICH_FILES.items():
        (Path(directory) / name).write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return Path(directory) / "c.yaml"


def hexapod_topology(amputated: dict[str, str] | None = None):
    """The topology of a run of the packaged hexapod on the packaged body (as the manifest records it)."""
    from analysis.topology import BurstRoles, Topology
    from nwn_dsl.library import library_path
    from simulate.bodies.description import load_body_description

    body = load_body_description()
    recordings = yaml.safe_load(library_path("neurowalknet/hexapod.yaml").read_text(encoding="utf-8"))["recordings"]
    legs = tuple(body.legs)
    channels = tuple(recordings["mn"])
    return Topology(legs, {leg: body.legs[leg].side for leg in legs}, {leg: body.legs[leg].segment for leg in legs},
                    tuple(body.layout.sides), tuple(body.layout.segments), channels,
                    tuple(body.layout.plot_order), tuple(body.legs[legs[0]].joints), amputated=dict(amputated or {}),
                    bursts=BurstRoles.from_json(recordings["bursts"], channels))


def synthetic_manifest(topology, *, control_dt: float = 0.01, n_ticks: int = 100, seed: int | None = 1, **fields):
    """A complete manifest record for a run directory of synthetic arrays (no circuit was run).

    Its body has the packaged body's robustness criteria (what counts as a fall, ...).
    """
    from analysis.manifest import Manifest
    from simulate.bodies.description import load_body_description

    data = {
        "circuit": {"path": "synthetic.yaml", "name": "synthetic", "files": [], "hash": "0" * 64},
        "params": {}, "instance_params": {}, "settings": {}, "inputs": {}, "duration": n_ticks * control_dt,
        "n_ticks": n_ticks, "seed": seed,
        "body": {"kind": "synthetic", "posture": "default", "control_dt": control_dt, "sensors": 0, "commands": 0,
                 "robustness": load_body_description().robustness.model_dump()},
        "topology": topology.to_json(), "neural": {"dt": control_dt, "steps_per_tick": 1}, "versions": {},
        "started": "2026-01-01T00:00:00+00:00",
        "timing": {"total_s": 0.0, "physics_s": 0.0, "neural_s": 0.0, "bookkeeping_s": 0.0,
                   "real_time_factor": 0.0, "share": {}},
    }
    data.update(fields)
    return Manifest.model_validate(data)


def write_synthetic_run(path: Path, arrays: dict, topology, **manifest_fields) -> Path:
    """Write a complete, verifiable run directory of ``arrays`` (the manifest records its files)."""
    from analysis.run_dir import write_run_dir

    n_ticks = len(arrays["t"]) if "t" in arrays else len(next(a for a in arrays.values() if a.ndim))
    manifest = synthetic_manifest(topology, n_ticks=max(n_ticks, 1), **manifest_fields)
    return write_run_dir(path, manifest, arrays, force=True)


# ----------------------------------------------------------------------------- processes and pages

REPO = Path(__file__).resolve().parents[1]
#: Every probe of the hostile-input tests ends within this many seconds.
PROBE_TIMEOUT = 30


def nwn(*args, cwd: Path | None = None, timeout: float = PROBE_TIMEOUT) -> subprocess.CompletedProcess:
    """``python -m nwn ARGS`` (text output); a probe that outlives ``timeout`` fails the test."""
    return subprocess.run([sys.executable, "-m", "nwn", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd or REPO, timeout=timeout)


def error_line(proc: subprocess.CompletedProcess, *fragments: str) -> str:
    """Exit 2 with one line on stderr (no traceback) containing every fragment; returns the line."""
    lines = [line for line in proc.stderr.splitlines() if line.strip() and "pybullet build time" not in line
             and not line.startswith("nwn: warning:")]
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _chromium(out: Path) -> list[str]:
    return [browser_executable(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
            f"--user-data-dir={out.parent / 'chromium-profile'}"]


def load(page: Path, out: Path, height: int = 3000) -> tuple[np.ndarray, list[str], str]:
    """Screenshot (as an RGB array), the console messages and the rendered DOM of ``page``."""
    from matplotlib.image import imread

    common = _chromium(out)
    shot = subprocess.run([*common, "--enable-logging=stderr", "--v=0", f"--screenshot={out}",
                           f"--window-size=1280,{height}", page.resolve().as_uri()],
                          capture_output=True, text=True, timeout=120)
    assert out.is_file(), shot.stderr[-2000:]
    console = [line for line in shot.stderr.splitlines() if ":CONSOLE" in line]
    return imread(out)[..., :3], console, dom_of(page, out.parent)


def dom_of(page: Path, scratch: Path) -> str:
    """The DOM of ``page`` after its scripts ran (headless Chromium's ``--dump-dom``)."""
    return render(page, scratch)[0]


def render(page: Path, scratch: Path) -> tuple[str, list[str]]:
    """The DOM of ``page`` after its scripts ran and its console messages (script errors, policy
    violations, ``console.log``), from one headless Chromium."""
    proc = subprocess.run([*_chromium(scratch / "render"), "--enable-logging=stderr", "--v=0",
                           "--virtual-time-budget=2000", "--dump-dom", page.resolve().as_uri()],
                          capture_output=True, text=True, timeout=120)
    return proc.stdout, [line for line in proc.stderr.splitlines() if ":CONSOLE" in line]


@contextmanager
def request_trap() -> Iterator[tuple[str, list[str]]]:
    """A web server on 127.0.0.1 that records every request: ``(base URL, requested paths)``.

    A page that fetches anything from it (an injected ``<img src>``, a script, a beacon) shows
    up in the list."""
    seen: list[str] = []

    class Handler(BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 - the http.server protocol
            seen.append(self.path)
            self.send_response(204)
            self.end_headers()

        do_POST = do_GET

        def log_message(self, *args) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}", seen
    finally:
        server.shutdown()
        server.server_close()
