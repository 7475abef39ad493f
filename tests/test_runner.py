"""The runner, bodies without physics, run directories and the ``nwn run`` command line."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from nwn_testing import hexapod_topology, synthetic_manifest

from analysis import load_run
from analysis.run_dir import MANIFEST_SCHEMA, RunDirectoryError, write_run_dir
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import RunSpec, default_circuit
from nwn_dsl import compile_circuit
from nwn_dsl.errors import CircuitError
from simulate.bodies.frozen import FrozenBody
from simulate.bodies.replay import ReplayBody
from simulate.runner import Runner, Schedule, bind, run_circuit

REPO = Path(__file__).resolve().parents[1]
NWN = str(Path(sys.executable).with_name("nwn"))
CIRCUIT = default_circuit()
STORED_RUN = Path(__file__).resolve().parent / "data" / "walk_small"


@pytest.fixture(scope="module")
def compiled():
    return compile_circuit(CIRCUIT)


def nwn(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([NWN, *args], capture_output=True, text=True, timeout=timeout, cwd=REPO)


def assert_one_line_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip() and not line.startswith("pybullet build")]
    assert len(lines) == 1, proc.stderr
    for word in words:
        assert word in lines[0]


# -- schedules and binding ------------------------------------------------------------------


def test_schedule_steps() -> None:
    s = Schedule.parse([(0, 0), (2, 30), (20, 0)])
    assert s.values(np.array([0.0, 1.99, 2.0, 19.0, 20.0, 100.0])).tolist() == [0, 0, 30, 30, 0, 0]
    assert Schedule.parse(25).values(np.array([0.0, 9.0])).tolist() == [25, 25]
    assert Schedule.from_text("0:0,2:30,20:0") == s
    assert Schedule.parse([(1, 5)]).points == ((0.0, 5.0), (1.0, 5.0))
    with pytest.raises(CircuitError, match="increase"):
        Schedule.parse([(2, 0), (1, 3)])
    with pytest.raises(CircuitError, match="--velocity"):
        Schedule.from_text("fast")


def test_binding_names_every_problem(compiled) -> None:
    body = FrozenBody()
    sensors = [n for n in body.sensor_names if not n.startswith("HR.")]
    commands = [n for n in body.command_names if n != "FL.alpha.velocity"]
    with pytest.raises(CircuitError) as err:
        bind(compiled, sensors, commands, {"velocity": Schedule.parse(30), "nonsense": Schedule.parse(1)})
    text = str(err.value)
    assert "unknown body channel 'HR.alpha.motor_angle'" in text
    assert "'FL.alpha.velocity'" in text
    assert "'nonsense'" in text
    with pytest.raises(CircuitError, match="input 'velocity' has no body channel and no schedule"):
        bind(compiled, body.sensor_names, body.command_names, {})


# -- bodies without physics -----------------------------------------------------------------


class _Stepped:
    """Hides the open-loop fast path of a body, so the runner steps it tick by tick."""

    def __init__(self, body) -> None:
        self._body = body
        self.sensor_names, self.command_names = body.sensor_names, body.command_names
        self.control_dt, self.leg_names = body.control_dt, body.leg_names

    def reset(self, seed=None):
        return self._body.reset(seed)

    def step(self, commands):
        return self._body.step(commands)

    def observe(self):
        return self._body.observe()

    def close(self):
        self._body.close()


def test_frozen_body_reads_the_posture() -> None:
    body = FrozenBody(posture="start")
    reading = body.reset()
    angles = {n: v for n, v in zip(body.sensor_names, reading)}
    joint = body.description.legs["FL"].joints["beta"]
    assert angles["FL.beta.motor_angle"] == angles["FL.beta.joint_angle"] == joint.angle["start"]
    assert angles["FL.beta.speed"] == 0.0
    np.testing.assert_array_equal(body.step(np.ones(len(body.command_names))), reading)
    obs = body.observe()
    assert obs["joint_pos"].shape == (6, 3) and not obs["contact"].any() and not obs["body_pos"].any()


def test_open_loop_fast_path_equals_tick_by_tick(compiled) -> None:
    velocity = {"velocity": [(0, 0), (0.5, 30)]}
    fast = run_circuit(compiled, FrozenBody(), 3.0, velocity, record=["FL.state.swing"]).trace
    slow = run_circuit(compiled, _Stepped(FrozenBody()), 3.0, velocity, record=["FL.state.swing"]).trace
    assert fast.keys() == slow.keys()
    for key in fast:
        np.testing.assert_array_equal(fast[key], slow[key], err_msg=key)
    assert fast["mn"].any()


def test_replay_of_a_closed_loop_run_reproduces_its_commands(compiled) -> None:
    from simulate.bodies import PyBulletHector

    with PyBulletHector(physics_dt=0.002) as hector:
        walk = run_circuit(compiled, hector, 2.0, {"velocity": 30}).trace
    first = FrozenBody().reset()
    names = [n for n in FrozenBody().sensor_names if not n.endswith(".speed")]
    motor = walk["motor_pos"].reshape(len(walk["t"]), -1)
    joint = walk["joint_pos"].reshape(len(walk["t"]), -1)
    rows = np.stack([motor, joint], axis=2).reshape(len(walk["t"]), -1)
    start = first.reshape(-1, 3)[:, :2].reshape(-1)
    values = np.vstack([start, rows[:-1]])
    replay = ReplayBody(names, values, command_names=FrozenBody().command_names)
    runner = Runner(compiled, replay, {"velocity": 30})
    trace = runner.run(2.0).trace
    np.testing.assert_array_equal(trace["swing"], walk["swing"])
    np.testing.assert_array_equal(replay.commands.reshape(-1, 6, 3), walk["cmd_vel"])


# -- run directories ------------------------------------------------------------------------


def frozen_config(duration: float = 2.0) -> RunSpec:
    return RunSpec(circuit=CIRCUIT, velocity=Schedule.parse(30), duration=duration, body="frozen",
                            record=["FL.state.swing"])


def test_run_directory_contents(tmp_path) -> None:
    result = run_experiment(frozen_config(), tmp_path / "run", quiet=True, plots=True)
    path, summary = result.path, result.summary
    assert {p.name for p in path.iterdir()} >= {"manifest.json", "trace.npz", "summary.json", "footfall.png"}
    assert summary["files"] == ["footfall.png", "footfall.svg", "motor_bursts.png", "motor_bursts.svg",
                                "summary.json"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    m = json.loads((path / "manifest.json").read_text())
    assert m["circuit"]["hash"] == compile_circuit(CIRCUIT).content_hash()
    assert len(m["circuit"]["files"]) > 1 and all(len(f["sha256"]) == 64 for f in m["circuit"]["files"])
    assert m["params"]["R2ch"] == 3 and m["instance_params"]["HL"]["aep"] == 38
    assert m["inputs"]["velocity"] == [[0.0, 30.0]] and m["seed"] == 0
    assert m["settings"]["velocity_input"]["value"] == "velocity"
    assert set(m["versions"]) >= {"python", "numpy", "scipy", "numba", "pybullet", "nwn"}
    assert m["body"]["kind"] == "frozen" and m["body"]["control_dt"] == 0.01
    assert m["topology"]["joint_names"] == ["alpha", "beta", "gamma"]
    assert set(m["files"]) == {"trace.npz", "summary.json", "footfall.png", "footfall.svg", "motor_bursts.png",
                               "motor_bursts.svg"}
    assert all(m["files"][name]["size"] == (path / name).stat().st_size for name in m["files"])
    assert not {"circuit_hash", "control_dt", "mn_channels", "real_time_factor", "velocity_schedule"} & set(m)
    assert set(m["timing"]) >= {"total_s", "physics_s", "neural_s", "bookkeeping_s", "real_time_factor"}
    assert m["command_line"] and m["started"]
    run = load_run(path)
    a = run.arrays
    assert run.legs == ("FL", "FR", "ML", "MR", "HL", "HR")
    assert run.t.shape == (200,) and run.t[0] == pytest.approx(0.01)
    assert a["swing"].shape == (200, 6) and a["swing"].dtype == bool
    assert a["joint_pos"].shape == a["motor_pos"].shape == a["cmd_vel"].shape == (200, 6, 3)
    assert a["body_pos"].shape == a["body_rpy"].shape == (200, 3) and a["contact"].shape == (200, 6)
    assert a["mn"].shape == (200, 6, 6)
    assert run.unit_names == ("FL.state.swing",) and a["units"].shape == (200, 1)
    assert summary["run"]["path"] == str(path)
    assert json.loads((path / "summary.json").read_text())["run"]["path"] == str(path)


def test_existing_directory_needs_force(tmp_path) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep").write_text("x")
    with pytest.raises(RunDirectoryError, match="--force"):
        run_experiment(frozen_config(0.5), out, quiet=True)
    assert (out / "keep").exists()
    run_experiment(frozen_config(0.5), out, force=True, quiet=True)
    assert not (out / "keep").exists() and (out / "trace.npz").exists()


def test_failed_write_leaves_nothing(tmp_path) -> None:
    def broken(_run, _folder: Path) -> dict:
        raise RuntimeError("analysis failed")

    manifest = synthetic_manifest(hexapod_topology(), n_ticks=3)
    with pytest.raises(RuntimeError):
        write_run_dir(tmp_path / "run", manifest, {"t": np.arange(3.0)}, analyze=broken)
    assert list(tmp_path.iterdir()) == []
    old = tmp_path / "old"
    old.mkdir()
    (old / "keep").write_text("x")
    with pytest.raises(RuntimeError):
        write_run_dir(old, manifest, {"t": np.arange(3.0)}, force=True, analyze=broken)
    assert [p.name for p in tmp_path.iterdir()] == ["old"] and (old / "keep").exists()


def test_interrupted_run_leaves_no_directory(tmp_path) -> None:
    out = tmp_path / "run"
    # A test runner started in the background may pass on an ignored SIGINT; give the child the
    # default disposition, as in a terminal, so that Python turns Ctrl-C into KeyboardInterrupt.
    proc = subprocess.Popen([NWN, "run", "--velocity", "30", "--duration", "3600", "--out", str(out)],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # Interrupt once the walk is really being simulated (the progress bar has moved), not while
    # the kernels are still being compiled on a fresh machine.
    seen = ""
    deadline = time.monotonic() + 180
    while "tick/s" not in seen and time.monotonic() < deadline and proc.poll() is None:
        seen += proc.stderr.read(1)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_identical_runs_give_identical_bytes(tmp_path) -> None:
    args = ["run", "--velocity", "40", "--duration", "3", "--physics-dt", "0.002", "--seed", "7", "--quiet",
            "--set", "R3i=1", "--record", "FL.state.swing"]
    for name in ("a", "b"):
        proc = nwn(*args, "--out", str(tmp_path / name))
        assert proc.returncode == 0, proc.stderr
    a, b = ((tmp_path / n / "trace.npz").read_bytes() for n in ("a", "b"))
    assert a == b
    assert np.ptp(load_run(tmp_path / "a").arrays["body_pos"][:, 0]) > 0


# -- command line ---------------------------------------------------------------------------


def test_cli_run_frozen_experiment(tmp_path) -> None:
    proc = nwn("run", "--experiment", "knebel_all", "--duration", "5", "--out", str(tmp_path / "k"), "--plots")
    assert proc.returncode == 0, proc.stderr
    assert f"run directory: {tmp_path / 'k'}" in proc.stdout and "footfall" in proc.stdout
    m = json.loads((tmp_path / "k" / "manifest.json").read_text())
    assert m["body"]["kind"] == "frozen" and m["experiment"] == "knebel_all"
    assert m["circuit"]["overlays"][0]["path"].endswith("experiments/knebel_all.yaml")


def test_cli_bad_input(tmp_path) -> None:
    out = str(tmp_path / "x")
    assert_one_line_error(nwn("run", "--experiment", "nope", "--out", out), "unknown experiment 'nope'", "knebel_all")
    assert_one_line_error(nwn("run", "--set", "R3i", "--out", out), "NAME=VALUE")
    assert_one_line_error(nwn("run", "--set", "no_such_param=1", "--out", out), "no_such_param")
    assert_one_line_error(nwn("run", "--velocity", "fast", "--out", out), "--velocity")
    assert_one_line_error(nwn("run", "--record", "FL.nothing", "--out", out), "FL.nothing")
    assert_one_line_error(nwn("run", str(tmp_path / "missing.yaml"), "--out", out), "does not exist")
    (tmp_path / "x").mkdir()
    assert_one_line_error(nwn("run", "--out", out), "already exists", "--force")
    assert [p.name for p in tmp_path.iterdir()] == ["x"]


def test_nwn_analyze_on_a_stored_run(tmp_path) -> None:
    run = tmp_path / "walk_small"
    shutil.copytree(STORED_RUN, run)
    for name in ("summary.json", "footfall.png"):
        (run / name).unlink(missing_ok=True)
    proc = nwn("analyze", str(run), "--json")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["kind"] == "walking" and summary["body"]["fell"] is False
    assert (run / "summary.json").exists() and (run / "footfall.png").exists()


def test_stored_run_is_current(compiled) -> None:
    """The stored run is what the runner writes today (regenerate it when this fails)."""
    stored = load_run(STORED_RUN)
    assert set(stored.arrays) >= {"swing", "joint_pos", "motor_pos", "cmd_vel", "body_pos", "contact", "mn"}
    assert stored.manifest.schema_ == MANIFEST_SCHEMA
    assert stored.topology == hexapod_topology()



def test_cli_video(tmp_path) -> None:
    ffmpeg = pytest.importorskip("imageio_ffmpeg")
    video = tmp_path / "walk.mp4"
    proc = nwn("run", "--velocity", "30", "--duration", "1", "--physics-dt", "0.002", "--quiet",
               "--video", str(video), "--out", str(tmp_path / "run"))
    assert proc.returncode == 0, proc.stderr
    reader = ffmpeg.read_frames(str(video))
    meta = next(reader)
    assert meta["size"] == (640, 360) and sum(1 for _ in reader) == 25


def test_closed_loop_timing_splits_a_tick_into_physics_sensors_commands_neural_and_glue(compiled) -> None:
    from simulate.bodies import PyBulletHector

    with PyBulletHector() as hector:
        timing = run_circuit(compiled, hector, 0.5, {"velocity": 30}).timing.to_dict(0.5)
    parts = ("physics_step_s", "sensors_s", "commands_s", "neural_s", "glue_s")
    assert all(timing[k] > 0 for k in parts)
    assert sum(timing[k] for k in parts) == pytest.approx(timing["total_s"])
    assert timing["physics_step_s"] + timing["sensors_s"] + timing["commands_s"] <= timing["physics_s"]
