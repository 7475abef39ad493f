"""Hector's body: drive law, data file, PyBullet model, standing still (real PyBullet)."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from simulate.bodies import Body, FrozenBody, PyBulletHector, load_body_description
from simulate.bodies.actuator import SeriesElasticDrives
from simulate.bodies.bus import Bus
from simulate.bodies.description import BodyDescriptionError
from simulate.bodies.posture import foot_position, posture_angles
from simulate.bodies.urdf import build_multibody, link_name

LEGS = ("FL", "FR", "ML", "MR", "HL", "HR")
JOINTS = ("alpha", "beta", "gamma")


def one_drive() -> SeriesElasticDrives:
    drive = SeriesElasticDrives(1, spring_coefficient=855.0, damping=0.4, max_torque=15.0, command_limit=np.pi)
    drive.reset(np.array([0.2]))
    return drive


def test_drive_torque_by_hand() -> None:
    drive = one_drive()
    drive.set_command(np.array([1.0]))
    # motor 0.2 + 1.0*0.001 = 0.201; torsion 0.201 - 0.15 = 0.051; speed 0.5
    tau = drive.torque(np.array([0.15]), np.array([0.5]), 0.001)
    expected = 855.0 * 0.051 * 0.051 + 0.4 * (1.0 - 0.5)
    assert tau[0] == pytest.approx(expected, rel=1e-12)
    assert drive.motor[0] == pytest.approx(0.201)


def test_drive_negative_torsion_and_clipping() -> None:
    drive = one_drive()
    tau = drive.torque(np.array([0.25]), np.array([0.0]), 0.001)  # torsion -0.05, u = 0
    assert tau[0] == pytest.approx(-855.0 * 0.05**2)
    tau = drive.torque(np.array([0.0]), np.array([0.0]), 0.001)  # torsion 0.2 -> 34.2 N*m
    assert tau[0] == 15.0
    tau = drive.torque(np.array([0.5]), np.array([0.0]), 0.001)
    assert tau[0] == -15.0


def test_drive_motor_integrates_clipped_command() -> None:
    drive = one_drive()
    drive.set_command(np.array([10.0]))
    assert drive.command[0] == pytest.approx(np.pi)
    for _ in range(10):
        drive.torque(np.array([0.2]), np.array([0.0]), 0.001)
    assert drive.motor[0] == pytest.approx(0.2 + 10 * 0.001 * np.pi)


def test_drive_law_of_many_joints_equals_the_formula_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    n, dt = 18, 0.001
    drives = SeriesElasticDrives(n, spring_coefficient=855.0, damping=0.4, max_torque=15.0, command_limit=np.pi)
    motor = rng.uniform(-1, 1, n)
    drives.reset(motor)
    for _ in range(50):
        command = rng.uniform(-4, 4, n)
        angle, speed = rng.uniform(-1.2, 1.2, n), rng.uniform(-3, 3, n)
        drives.set_command(command)
        u = np.clip(command, -np.pi, np.pi)
        motor = motor + u * dt
        t = motor - angle
        expected = np.clip(855.0 * t * np.abs(t) + 0.4 * (u - speed), -15.0, 15.0)
        tau = drives.torque(angle, speed, dt)
        assert np.array_equal(drives.motor, motor)
        assert np.array_equal(tau, expected)
    assert np.any(np.abs(expected) == 15.0) and np.any(np.abs(expected) < 15.0)


def test_description_loads() -> None:
    description = load_body_description()
    assert tuple(description.legs) == LEGS
    assert description.total_mass == pytest.approx(11.8)
    assert description.actuator.spring_coefficient == 855.0


def test_a_reference_step_that_does_not_divide_the_tick_is_an_error(tmp_path) -> None:
    from simulate.bodies.description import DEFAULT_PATH

    text = DEFAULT_PATH.read_text().replace("reference_physics_dt: 0.001", "reference_physics_dt: 0.003")
    bad = tmp_path / "hector.yaml"
    bad.write_text(text)
    with pytest.raises(BodyDescriptionError, match="reference_physics_dt"):
        load_body_description(bad)


def test_description_errors_are_clear(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nsurprise: 1\n")
    with pytest.raises(BodyDescriptionError, match="surprise"):
        load_body_description(bad)
    with pytest.raises(BodyDescriptionError, match="cannot read"):
        load_body_description(tmp_path / "missing.yaml")


@pytest.fixture(scope="module")
def hector():
    with PyBulletHector() as body:
        yield body


def test_model_structure(hector: PyBulletHector) -> None:
    body_id, client = hector._body.body_id, hector._client
    assert p.getNumJoints(body_id, physicsClientId=client) == 18
    types = {p.getJointInfo(body_id, i, physicsClientId=client)[2] for i in range(18)}
    assert types == {p.JOINT_REVOLUTE}
    mass = sum(p.getDynamicsInfo(body_id, i, physicsClientId=client)[0] for i in range(-1, 18))
    assert mass == pytest.approx(11.8)


def test_channels(hector: PyBulletHector) -> None:
    assert isinstance(hector, Body)
    assert hector.control_dt == 0.01
    assert len(hector.sensor_names) == 54 and len(hector.command_names) == 18
    assert hector.sensor_names[:3] == ("FL.alpha.motor_angle", "FL.alpha.joint_angle", "FL.alpha.speed")
    assert hector.sensor_names[-1] == "HR.gamma.speed"
    assert hector.command_names == tuple(f"{leg}.{j}.velocity" for leg in LEGS for j in JOINTS)
    sensors = hector.step(np.zeros(18))
    assert sensors.shape == (54,)
    obs = hector.observe()
    assert obs["joint_pos"].shape == (6, 3) and obs["motor_pos"].shape == (6, 3)
    assert obs["body_pos"].shape == (3,) and obs["body_rpy"].shape == (3,)
    assert obs["contact"].shape == (6,) and obs["contact"].dtype == bool


@pytest.mark.parametrize("posture", ["default", "start"])
def test_angles_at_t0_are_posture_angles(posture: str) -> None:
    with PyBulletHector(posture=posture) as body:
        sensors = body.reset().reshape(18, 3)
        expected = [j.angle[posture] for leg in body.description.legs.values() for j in leg.joints.values()]
        np.testing.assert_allclose(sensors[:, 0], expected, atol=1e-12)
        np.testing.assert_allclose(sensors[:, 1], expected, atol=1e-9)
        np.testing.assert_allclose(sensors[:, 2], 0.0, atol=1e-9)


def test_joint_convention_maps_default_onto_start(hector: PyBulletHector) -> None:
    """Turning the default model by (start - default) angles must give the start frames."""
    description, built, client = hector.description, hector._body, hector._client
    hector.reset()
    start = np.array([j.angle["start"] for leg in description.legs.values() for j in leg.joints.values()])
    for index, q in zip(built.joint_indices, start - built.angle_offsets):
        p.resetJointState(built.body_id, index, q, physicsClientId=client)
    links = {
        p.getJointInfo(built.body_id, i, physicsClientId=client)[12].decode(): i for i in range(18)
    }
    for leg_id, leg in description.legs.items():
        for name, segment in leg.segments.items():
            state = p.getLinkState(
                built.body_id, links[link_name(leg_id, name)], computeForwardKinematics=1, physicsClientId=client
            )
            frame = segment.frame["start"]
            np.testing.assert_allclose(state[4], frame.position, atol=1e-4)
            np.testing.assert_allclose(Rotation.from_quat(state[5]).as_matrix(), frame.rotation, atol=1e-4)
    hector.reset()


def test_stands_still_for_ten_seconds(hector: PyBulletHector) -> None:
    hector.reset()
    start = hector.observe()["body_pos"]
    heights = []
    for tick in range(1000):
        hector.step(np.zeros(18))
        if tick % 100 == 99:
            heights.append(hector.observe()["body_pos"][2])
    obs = hector.observe()
    assert abs(obs["body_pos"][2] - start[2]) < 0.03  # settles onto its springs, no fall
    assert max(heights[2:]) - min(heights[2:]) < 0.002  # and stays there after 2 s
    assert np.degrees(np.abs(obs["body_rpy"][:2])).max() < 2.0
    assert obs["contact"].all()
    weight = hector.description.total_mass * 9.81
    assert obs["foot_force"].sum() == pytest.approx(weight, rel=0.02)
    np.testing.assert_allclose(obs["body_pos"][:2], start[:2], atol=0.02)


def test_feet_start_just_above_ground(hector: PyBulletHector) -> None:
    """The capsule tips start ~3 mm above the plane, so no foot carries load at t = 0."""
    hector.reset()
    assert not hector.observe()["contact"].any()


@pytest.mark.parametrize(("leg", "lift_sign"), [("FR", 1.0), ("FL", -1.0)])
def test_beta_direction_lifts_the_leg(hector: PyBulletHector, leg: str, lift_sign: float) -> None:
    """Positive beta lifts FR and lowers FL (the authors' beta_direction convention)."""
    hector.reset()
    for _ in range(100):
        hector.step(np.zeros(18))
    command = np.zeros(18)
    command[hector.command_names.index(f"{leg}.beta.velocity")] = lift_sign
    for _ in range(30):
        hector.step(command)
    contact = hector.observe()["contact"]
    assert not contact[LEGS.index(leg)]
    assert contact.sum() == 5


def test_physics_step_choice() -> None:
    physics = load_body_description().physics
    with PyBulletHector() as body:
        assert body.physics_dt == physics.physics_dt
        assert body.steps_per_tick == round(physics.control_dt / physics.physics_dt)
    with PyBulletHector(physics_dt=physics.reference_physics_dt) as body:
        assert body.steps_per_tick == round(physics.control_dt / physics.reference_physics_dt)
        body.step(np.zeros(18))
        assert body.time == pytest.approx(physics.control_dt)
    with PyBulletHector(physics_dt=0.002) as body:
        assert body.steps_per_tick == 5
        body.step(np.zeros(18))
        assert body.time == pytest.approx(0.01)
    with pytest.raises(ValueError, match="divide"):
        PyBulletHector(physics_dt=0.003)
    with pytest.raises(ValueError, match="posture"):
        PyBulletHector(posture="crouch")


# -- random start postures ------------------------------------------------------------------


def _deltas(angles: np.ndarray, description) -> dict[str, np.ndarray]:
    base = posture_angles(description, description.random_posture.around).reshape(len(LEGS), -1)
    delta = np.asarray(angles).reshape(len(LEGS), -1) - base
    return {joint: delta[:, k] for k, joint in enumerate(JOINTS)}


def test_random_posture_is_reproducible_differs_between_seeds_and_stays_in_range() -> None:
    description = load_body_description()
    spec = description.random_posture
    first = posture_angles(description, "random", 4)
    np.testing.assert_array_equal(first, posture_angles(description, "random", 4))
    assert np.abs(first - posture_angles(description, "random", 5)).max() > 0.01
    for seed in range(8):
        deltas = _deltas(posture_angles(description, "random", seed), description)
        for joint, width in spec.half_width.items():
            assert np.abs(deltas[joint]).max() <= width
        assert np.abs(deltas[spec.level]).max() < spec.level_range
    with pytest.raises(ValueError, match="seed"):
        posture_angles(description, "random", None)


def test_random_posture_kinematics_puts_every_foot_on_the_ground_in_pybullet() -> None:
    """The numpy kinematics of the draw agrees with PyBullet's: every foot point at z = 0."""
    description = load_body_description()
    spec = description.random_posture
    angles = posture_angles(description, "random", 11)
    client = p.connect(p.DIRECT)
    try:
        built = build_multibody(description, spec.around, client)
        for index, q in zip(built.joint_indices, angles - built.angle_offsets):
            p.resetJointState(built.body_id, index, float(q), physicsClientId=client)
        for link, leg in zip(built.distal_links, LEGS):
            state = p.getLinkState(built.body_id, link, computeForwardKinematics=1, physicsClientId=client)
            foot = np.array(state[4]) + Rotation.from_quat(state[5]).apply(description.foot_point.point)
            assert foot[2] == pytest.approx(0.0, abs=1e-4), leg
            deltas = {j: d[LEGS.index(leg)] for j, d in _deltas(angles, description).items()}
            np.testing.assert_allclose(foot_position(description, spec.around, leg, deltas), foot, atol=1e-4)
    finally:
        p.disconnect(client)


def test_random_posture_body_settles_on_all_feet_before_t0() -> None:
    with PyBulletHector(posture="random", seed=2) as body:
        assert body.time == 0.0
        obs = body.observe()
        assert obs["contact"].all()
        assert obs["foot_force"].sum() == pytest.approx(load_body_description().total_mass * 9.81, rel=0.02)
        assert np.degrees(np.abs(obs["body_rpy"][:2])).max() < 2.0
        drawn = np.array([[body.posture_angles[leg][j] for j in JOINTS] for leg in LEGS])
        np.testing.assert_allclose(obs["motor_pos"], drawn, atol=1e-9)  # drives held the drawn angles
        first = body.step(np.zeros(18))
        assert np.isfinite(first).all()
        body.reset(2)
        np.testing.assert_allclose(body.observe()["body_pos"], obs["body_pos"], atol=1e-12)
    with pytest.raises(ValueError, match="seed"):
        PyBulletHector(posture="random")


def test_frozen_body_holds_the_same_random_posture() -> None:
    with PyBulletHector(posture="random", seed=6) as hector:
        drawn = hector.posture_angles
    frozen = FrozenBody(posture="random", seed=6)
    assert frozen.posture_angles == drawn
    frozen.reset(7)
    assert frozen.posture_angles != drawn


# -- bus encoding ---------------------------------------------------------------------------


def test_bus_reads_half_a_count_high_and_floors_commands() -> None:
    """Hector's bus by hand: the drive rounds to 2π/16384 counts, the host maps −8192..8191
    linearly onto −π..π (so a count n reads (2n + 1)·π/16383), and a command u goes out as
    round(u·16383/2π − 0.5) counts, i.e. floored."""
    spec = load_body_description().bus_encoding
    bus = Bus(spec)
    low, high = spec.client_range
    n = np.array([-1043.0, 0.0, 5.0])
    angles = n * 2 * np.pi / spec.counts_per_turn
    per_count = (spec.host_range[1] - spec.host_range[0]) / (high - low)
    np.testing.assert_allclose(bus.read(angles), spec.host_range[0] + (n - low) * per_count, rtol=0, atol=1e-15)
    assert bus.read(np.array([0.0]))[0] == pytest.approx(np.pi / 16383)  # zero reads half a count high
    one_count = 2 * np.pi / spec.counts_per_turn
    sent = bus.send(np.array([0.0, 1.45e-4, -1.45e-4, 10.0, -10.0]))
    np.testing.assert_allclose(sent, np.array([-1, 0, -1, high, low]) * one_count, rtol=0, atol=1e-15)


def test_bus_is_applied_to_the_angles_the_controller_reads() -> None:
    with PyBulletHector(posture="start", bus_encoding=True) as with_bus, \
            PyBulletHector(posture="start", bus_encoding=False) as without:
        a, b = with_bus.reset(), without.reset()
        kinds = np.arange(a.size) % 3
        angles = kinds < 2
        np.testing.assert_allclose(a[angles], with_bus.bus.read(b[angles]), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(a[~angles], b[~angles])  # speeds are not on the controller's bus
        assert without.bus is None


@pytest.mark.parametrize(("old", "new", "message"), [
    ("  around: start\n", "  around: crouch\n", "around: unknown posture 'crouch'"),
    ("  half_width: {alpha: 0.2, gamma: 0.1}\n", "  half_width: {alpha: 0.2, beta: 0.1}\n", "solved"),
    ("  level: beta\n", "  level: knee\n", "no joint 'knee'"),
    ("postures: [default, start]\n", "postures: [default, start, random]\n", "reserved"),
    ("  client_range: [-8192, 8191]\n", "  client_range: [8191, -8192]\n", "increasing"),
    ("  self_collision: false\n", "  self_collision: false\n  ground_contact: [main_body, foot]\n",
     "unknown part.*'foot'"),
    ("  self_collision: false\n", "  self_collision: false\n  friction: square\n", "friction"),
])
def test_random_posture_and_bus_blocks_are_validated(tmp_path, old: str, new: str, message: str) -> None:
    from simulate.bodies.description import DEFAULT_PATH

    text = DEFAULT_PATH.read_text()
    assert old in text
    bad = tmp_path / "hector.yaml"
    bad.write_text(text.replace(old, new, 1))
    with pytest.raises(BodyDescriptionError, match=message):
        load_body_description(bad)


def test_parts_left_out_of_ground_contact_pass_through_the_ground(tmp_path) -> None:
    from simulate.bodies.description import DEFAULT_PATH

    text = DEFAULT_PATH.read_text()
    physics = "  self_collision: false\n"
    assert physics in text and "\n  ground_contact:" not in text  # Hector: every part collides
    feet, no_feet = tmp_path / "feet.yaml", tmp_path / "no_feet.yaml"
    feet.write_text(text.replace(physics, physics + "  ground_contact: [main_body, tibia]\n"))
    no_feet.write_text(text.replace(physics, physics + "  ground_contact: [main_body]\n"))
    rest = np.zeros(18)
    with PyBulletHector(feet, posture="start") as standing, PyBulletHector(no_feet, posture="start") as sinking:
        for _ in range(100):
            standing.step(rest)
            sinking.step(rest)
        up, down = standing.observe(), sinking.observe()
    assert up["contact"].all() and up["body_pos"][2] > 0.2
    assert not down["contact"].any() and down["body_pos"][2] < 0.1  # the legs sink, the box lands


def test_body_times_its_physics_step_sensor_reads_and_command_writes(hector: PyBulletHector) -> None:
    hector.reset()
    assert hector.time_split.step == hector.time_split.sensors == hector.time_split.commands == 0.0
    hector.step(np.zeros(18))
    hector.observe()
    split = hector.time_split
    assert split.step > 0 and split.sensors > 0 and split.commands > 0
