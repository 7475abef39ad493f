"""The world as data: scenes built in PyBullet, pushes and slips of the body, amputation.

Real PyBullet throughout, seconds of simulated time: a scene's ground is where its numbers say
(vertical rays against the numpy heights), the robot stands on every packaged scene, the plane
of ``flat`` is bit for bit the world of a run that names no scene, a push of stated size is
survived or reported as a fall with its time, a slip changes one foot's friction for its
duration, an amputated foot never touches the ground and the gait analysis names the leg.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from analysis import load_run, summarize
from nwn.run.orchestrate import run_experiment
from nwn.run.settings import default_circuit, make_spec
from nwn_dsl.errors import CircuitError
from nwn_dsl.library import library_path
from simulate.bodies.amputation import AmputationError
from simulate.bodies.hector import PyBulletHector
from simulate.bodies.pybullet_module import pybullet as p
from simulate.world.build import build_ground, ray_height
from simulate.world.disturbances import Disturbances, Push, Slip
from simulate.world.registry import resolve_scene, scene_names
from simulate.world.scene import SceneError, load_scene
from simulate.world.terrain import terrain

SCENES = library_path("scenes")
EXPERIMENTS = default_circuit().parent / "experiments"


def run_cli(args: list[str], check: bool = True) -> subprocess.CompletedProcess:
    """``nwn ARGS`` in a subprocess (the real command line)."""
    result = subprocess.run([sys.executable, "-m", "nwn", *args], capture_output=True, text=True, timeout=600)
    if check:
        assert result.returncode == 0, result.stderr
    return result


# --------------------------------------------------------------------------- scene files


def test_every_packaged_scene_loads_and_flat_is_the_plane() -> None:
    names = scene_names()
    assert {"flat", "slope", "slope_down", "slope_across", "rough", "steps", "blocks", "gaps"} <= set(names)
    for name in names:
        scene = resolve_scene(name)
        assert scene.name == name and len(scene.sha256) == 64 and scene.description
    flat = resolve_scene("flat")
    assert flat.is_flat_plane and terrain(flat).is_flat_plane
    assert not resolve_scene("slope").is_flat_plane  # tilted gravity, flat ground


def test_unknown_scene_names_the_close_match() -> None:
    with pytest.raises(ValueError, match=r"unknown scene 'rogh' \(did you mean 'rough'\?\); scenes: .*flat"):
        resolve_scene("rogh")


def _scene_file(tmp_path: Path, name: str, old: str, new: str) -> Path:
    text = (SCENES / f"{name}.yaml").read_text()
    assert old in text, old
    bad = tmp_path / f"{name}.yaml"
    bad.write_text(text.replace(old, new, 1))
    return bad


@pytest.mark.parametrize(("name", "old", "new", "message"), [
    ("rough", "  amplitude: 0.01", "  amplitde: 0.01", r"unknown key 'amplitde' \(did you mean 'amplitude'\?\)"),
    ("rough", "  type: rough", "  type: rogh", r"unknown type 'rogh' \(did you mean 'rough'\?\)"),
    ("rough", "  cell: 0.02", "  cell: -0.02", r"field 'cell': out of range; allowed: finite numbers in \(0, 1000\]"),
    ("rough", "  cell: 0.02", "  cell: 0.08", "cannot resolve correlation_length"),
    ("steps", "start: 1.0, height: 0.197", "start: 9.0, height: 0.197", r"start 9 m lies outside extent.x"),
    ("steps", "extent: {x: [-1.5, 7.0], y: [-2.0, 2.0]}\n", "", "needs an 'extent'"),
    ("gaps", "count: 3, spacing: 0.8", "count: 3, spacing: 0.04", "must exceed the width"),
    ("slope", "angle: 10", "angle: 90", "out of range"),
    ("slope", "direction: up", "direction: upward", "direction"),
])
def test_bad_scene_files_give_located_errors_with_hints(tmp_path, name, old, new, message) -> None:
    bad = _scene_file(tmp_path, name, old, new)
    with pytest.raises(SceneError, match=message) as caught:
        load_scene(bad)
    problem = caught.value.problems[0]
    assert problem.location.file.endswith(f"{name}.yaml") and problem.location.line > 0, problem


def test_the_cli_reports_a_bad_scene_in_one_line(tmp_path) -> None:
    """A copied library with a broken scene: exit 2, the file and line, the hint."""
    copy = tmp_path / "lib"
    run_cli(["circuits", "--copy", str(copy)])
    scene = copy / "scenes" / "rough.yaml"
    scene.write_text(scene.read_text().replace("  amplitude: 0.01", "  amplitde: 0.01"))
    result = run_cli(["run", str(copy / "neurowalknet" / "hexapod.yaml"), "--scene", "rough", "--duration", "0.1",
                      "--out", str(tmp_path / "r")], check=False)
    assert result.returncode == 2
    assert "rough.yaml:" in result.stderr and "did you mean 'amplitude'" in result.stderr


# --------------------------------------------------------------------------- grounds in PyBullet


@pytest.mark.parametrize("name", ["steps", "gaps", "blocks", "rough"])
def test_the_built_ground_is_where_the_scene_says(name: str) -> None:
    """Vertical rays onto the PyBullet ground agree with the numpy heights of the scene."""
    ground = terrain(resolve_scene(name))
    client = p.connect(p.DIRECT)
    try:
        bodies = build_ground(ground, 1.0, 0.0, client)
        rng = np.random.default_rng(0)
        x, y = rng.uniform(0.5, 5.5, 400), rng.uniform(-0.6, 0.6, 400)
        rays = np.array([ray_height(bodies, a, b, client) for a, b in zip(x, y)])
    finally:
        p.disconnect(client)
    heights = ground.height(x, y)
    agree = np.abs(rays - heights) < 1e-3
    assert agree.mean() > 0.98, (name, np.abs(rays - heights).max())  # edges of boxes may go either way
    assert np.ptp(heights) > 0.009  # the scene is not flat


@pytest.mark.parametrize("name", ["flat", "slope", "slope_across", "rough", "steps", "blocks", "gaps"])
def test_the_robot_stands_on_every_scene(name: str) -> None:
    """Two seconds with zero commands from the walking posture: all six feet loaded, body up."""
    with PyBulletHector(posture="start", scene=resolve_scene(name)) as body:
        for _ in range(200):
            body.step(np.zeros(body.n_joints))
        seen = body.observe()
    assert seen["contact"].all(), seen["foot_force"]
    height = seen["body_pos"][2] - float(seen.get("ground_height", 0.0))
    assert 0.22 < height < 0.24  # the centre of mass (docs/body.md: 0.232 m after 2 s on the plane)
    assert np.abs(seen["body_rpy"][:2]).max() < 0.05
    if name.startswith("slope"):
        assert np.hypot(*seen["body_pos"][:2] - [0.22, 0.0]) < 0.02  # no sliding down the 10 degree incline


def test_flat_is_bit_for_bit_the_world_without_a_scene() -> None:
    """The same walk without a scene (the world before scenes) and on ``flat``: identical traces.

    A push that starts after the run's end takes the disturbed path every physics step and
    must change nothing either.
    """
    from nwn_dsl.cache import compile_cached
    from simulate.runner import Runner

    compiled = compile_cached(default_circuit(), [], None)
    late = Disturbances(push=Push(at=100.0, duration=1.0, force=(0.0, 50.0, 0.0)))
    traces = []
    for scene, disturbances in ((None, None), (resolve_scene("flat"), None), (resolve_scene("flat"), late)):
        with PyBulletHector(posture="start", scene=scene, disturbances=disturbances) as body:
            traces.append(Runner(compiled, body, {"velocity": 30.0}).run(2.0).trace)
    for other in traces[1:]:
        assert other.keys() == traces[0].keys()
        for key, value in traces[0].items():
            assert np.array_equal(value, other[key]), key


# --------------------------------------------------------------------------- disturbances


def _walk(tmp_path: Path, name: str, duration: float, **settings) -> tuple[dict, dict]:
    """A 30 mV walk through the Python API: (manifest as JSON, summary)."""
    run = run_experiment(make_spec(velocity=30.0, duration=duration, **settings), tmp_path / name, quiet=True)
    return run.manifest.to_json(), run.summary


def test_a_small_push_is_survived_and_a_large_one_is_a_fall_with_its_time(tmp_path) -> None:
    small, summary = _walk(tmp_path, "small", 4.0, world={"push.at": 1.5, "push.duration": 0.3, "push.force.y": 30.0})
    assert small["world"]["push"] == {"at": 1.5, "duration": 0.3, "force": [0.0, 30.0, 0.0]}
    assert small["settings"]["push.force"]["source"].endswith("from the command line")
    robust = summary["robustness"]
    assert robust["fell"] is False and robust["push"]["survived"] is True
    _, summary = _walk(tmp_path, "large", 4.0, world={"push.at": 1.5, "push.duration": 0.5, "push.force.y": 1500.0})
    robust = summary["robustness"]
    assert robust["fell"] is True and robust["push"]["fell_after"] is True
    assert 1.5 <= robust["fall_time"] < 2.5 and robust["push"]["fall_delay"] == pytest.approx(robust["fall_time"] - 1.5)


def test_a_slip_changes_one_foot_friction_for_its_duration() -> None:
    slip = Slip(leg="HR", at=0.05, duration=0.1, friction=0.02)
    with PyBulletHector(posture="start", disturbances=Disturbances(slip=slip)) as body:
        foot = body._body.distal_links[body.leg_names.index("HR")]
        others = [link for link in body._body.distal_links if link != foot]

        def friction(link: int) -> float:
            return p.getDynamicsInfo(body._body.body_id, link, physicsClientId=body._client)[1]

        seen = []
        for _ in range(20):
            body.step(np.zeros(body.n_joints))
            seen.append((round(body.time, 3), friction(foot)))
        assert all(friction(link) == 1.0 for link in others)
    during = [f for t, f in seen if 0.06 <= t <= 0.15]
    after = [f for t, f in seen if t > 0.16]
    assert during and all(f == pytest.approx(0.02) for f in during)
    assert after and all(f == 1.0 for f in after)
    with pytest.raises(ValueError, match=r"unknown leg 'HRR' \(did you mean 'HR'\?\)"):
        PyBulletHector(disturbances=Disturbances(slip=slip.model_copy(update={"leg": "HRR"})))


def test_an_incomplete_push_names_what_is_missing(tmp_path) -> None:
    with pytest.raises(CircuitError, match=r"push: missing duration, force \(push.at from command line\)"):
        _walk(tmp_path, "bad", 1.0, world={"push.at": 1.0})


# --------------------------------------------------------------------------- amputation


def test_an_amputated_foot_never_touches_the_ground_and_gait_names_the_leg(tmp_path) -> None:
    """The experiment amputate_ML: ML has no foot, its controller keeps swinging, the analysis
    leaves it out of the gait and marks it in the footfall plot."""
    result = run_experiment(make_spec(experiment="amputate_ML", duration=6.0), tmp_path / "ml", quiet=True, plots=True)
    path, manifest, summary = result.path, result.manifest.to_json(), result.summary
    run = load_run(path)
    ml = run.leg_index("ML")
    assert manifest["body"]["amputation"] == {"ML": "femur"} and manifest["topology"]["amputated"] == {"ML": "femur"}
    assert not run.get("contact")[:, ml].any()
    assert run.get("swing")[:, ml].any()  # the controller still runs
    assert run.get("contact")[:, [k for k in range(6) if k != ml]].any(axis=0).all()
    gait = summary["gait"]
    assert gait["amputated_legs"] == ["ML"] and "ML" not in gait["legs"] and len(gait["legs"]) == 5
    assert "HL/FL" in gait["ipsilateral_phase"] and "ML/FL" not in gait["ipsilateral_phase"]  # the gap is bridged
    assert summary["robustness"]["amputated_legs"] == ["ML"]
    assert "ML" not in summary["robustness"]["stumbles"]["per_leg"]
    assert "ML (amputated)" in (path / "footfall.svg").read_text()
    assert summarize(run)["gait"]["amputated_legs"] == ["ML"]
    from nwn.report.pages import write_report

    page = write_report(path).read_text()
    assert "ML below the femur" in page and "Robustness" in page and "distance made good" in page
    assert "the level plane z = 0" in page  # the scene, from its file


def test_amputations_are_checked_against_the_body() -> None:
    with pytest.raises(AmputationError, match=r"unknown leg 'MLL' \(did you mean 'ML'\?\)"):
        PyBulletHector(amputation={"MLL": "femur"})
    with pytest.raises(AmputationError, match=r"unknown segment 'femr' \(did you mean 'femur'\?\)"):
        PyBulletHector(amputation={"ML": "femr"})
    with pytest.raises(AmputationError, match="nothing hangs below tibia"):
        PyBulletHector(amputation={"ML": "tibia"})


def test_the_frozen_body_refuses_a_world() -> None:
    from simulate.bodies.registry import make_body

    with pytest.raises(ValueError, match="cannot have a scene other than the plane z = 0"):
        make_body("frozen", "default", scene=resolve_scene("rough"))
    with pytest.raises(ValueError, match="cannot have an amputation"):
        make_body("frozen", "default", amputation={"ML": "femur"})


# --------------------------------------------------------------------------- the command line


def test_scene_on_the_command_line_and_as_a_sweep_axis(tmp_path) -> None:
    """``nwn run --scene`` records the scene with its digest; ``nwn sweep --scene A,B`` spans it."""
    result = run_cli(["run", "--scene", "gaps", "--duration", "1", "--out", str(tmp_path / "r"), "--quiet"])
    manifest = json.loads((tmp_path / "r" / "manifest.json").read_text())
    assert manifest["scene"]["name"] == "gaps" and manifest["settings"]["scene"]["source"] == "command line"
    assert manifest["scene"]["sha256"] == resolve_scene("gaps").sha256
    assert "ground_height" in np.load(tmp_path / "r" / "trace.npz").files
    result = run_cli(["sweep", "--scene", "flat,steps", "--seeds", "0-1", "--posture", "random", "--duration", "1",
                      "--workers", "1", "--out", str(tmp_path / "s"), "--quiet"])
    assert result.returncode == 0
    runs = sorted(p.name for p in (tmp_path / "s").iterdir() if p.is_dir() and (p / "trace.npz").exists())
    assert runs == ["00_scene=flat_seed=0", "01_scene=flat_seed=1", "02_scene=steps_seed=0", "03_scene=steps_seed=1"]
    names = [json.loads((tmp_path / "s" / r / "manifest.json").read_text())["scene"]["name"] for r in runs]
    assert names == ["flat", "flat", "steps", "steps"]
    header = (tmp_path / "s" / "results.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["run", "scene", "seed"] and {"made_good", "stumbles", "slips"} <= set(header)
    shutil.rmtree(tmp_path / "s")


def test_world_settings_of_run_blocks_and_the_command_line_are_checked(tmp_path) -> None:
    """Located errors with close matches: a push out of range, a misspelt key, an unknown scene."""
    from nwn.run.orchestrate import resolve_run
    from nwn.run.world import split_assignments

    overlay = tmp_path / "o.yaml"
    cases = [("  push: {at: -1, duration: 1, force: [0, 1, 0]}\n", r"o\.yaml:4:\d+: .*'push\.at': out of range"),
             ("  push: {att: 1}\n", r"o\.yaml:4:\d+: .*unknown key 'att' \(did you mean 'at'\?\)"),
             ("  scene: rogh\n", r"unknown scene 'rogh' \(did you mean 'rough'\?\).*scene from .*o\.yaml:4:")]
    for line, message in cases:
        overlay.write_text("nwn: 1\noverlay: o\nrun:\n" + line)
        with pytest.raises(CircuitError, match=message):
            resolve_run(make_spec(overlays=[overlay]))
    with pytest.raises(CircuitError, match=r"push\.forse\.y: not a world setting \(did you mean 'push\.force\.y'\?\)"):
        split_assignments(["push.forse.y=3"])
    assert split_assignments(["R3i=2", "slip.leg=HR"]) == (["R3i=2"], {"slip.leg": "HR"})


@pytest.mark.parametrize(("old", "new", "message"), [
    ("swing_window: [0.2, 0.8]", "swing_window: [0.8, 0.2]", "fractions 0 <= low < high <= 1"),
    ("slip: {distance: 0.05}", "slip: {distance: -0.05}", "greater than 0"),
    ("foot: {segment: tibia,", "foot: {segment: tibi,", "foot: leg FL has no segment 'tibi'"),
])
def test_the_body_robustness_criteria_are_validated(tmp_path, old, new, message) -> None:
    """What counts as a fall, a stumble, a slip is data of the body, checked on load."""
    from simulate.bodies.description import DEFAULT_PATH, BodyDescriptionError, load_body_description

    text = DEFAULT_PATH.read_text()
    assert old in text
    bad = tmp_path / "hector.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(BodyDescriptionError, match=message):
        load_body_description(bad)
