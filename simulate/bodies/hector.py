"""Hector in PyBullet: the multibody of a body description driven by series-elastic drives.

The class is generic over the description (any legged body of parts, revolute joints and one
drive law); its defaults point at Hector's data file. Angles are in the authors' convention:
posture angle + PyBullet joint position.
"""

from __future__ import annotations

from operator import itemgetter
from pathlib import Path
from time import perf_counter

import numpy as np

from simulate.bodies.actuator import SeriesElasticDrives
from simulate.bodies.bus import Bus
from simulate.bodies.description import DEFAULT_PATH, RANDOM_POSTURE, BodyDescription, load_body_description
from simulate.bodies.posture import angles_by_leg, base_posture, posture_angles
from simulate.bodies.protocol import BodyTimeSplit, ClosesOnExit, joint_channel_names
from simulate.bodies.pybullet_module import pybullet as p
from simulate.bodies.urdf import BuiltBody, build_ground, build_multibody

__all__ = ["PyBulletHector"]

#: Fields of a ``getJointStates`` entry: joint position and joint speed.
_POSITION, _SPEED = itemgetter(0), itemgetter(1)


class PyBulletHector(ClosesOnExit):
    """The hexapod Hector as a :class:`~simulate.bodies.protocol.Body`, simulated with PyBullet.

    Sensors, per leg and joint in description order: ``"{leg}.{joint}.motor_angle"`` (motor side,
    the controller's inputPosition), ``"{leg}.{joint}.joint_angle"`` (joint side after the spring,
    outputPosition) and ``"{leg}.{joint}.speed"`` (joint speed, rad/s). Commands:
    ``"{leg}.{joint}.velocity"``, motor velocity in rad/s, clipped to the drive's command limit and
    held for one control tick. docs/body.md lists every deviation from the authors' robot.

    Parameters
    ----------
    description_path : str or pathlib.Path, optional
        Default: ``circuits/bodies/hector.yaml``.
    posture : str, optional
        ``"default"``, ``"start"`` or ``"random"``.
    physics_dt : float, optional
        The physics step (s); default: the description's.
    gui : bool, optional
        Open PyBullet's window.
    seed : int, optional
        Draws ``posture="random"``.
    bus_encoding : bool, optional
        Pass angles and commands through the robot's fixed-point bus (default: the description's).

    Raises
    ------
    ValueError
        An unknown posture, a ``physics_dt`` that does not divide the control tick, or bus encoding
        asked of a description without one.
    """

    def __init__(
        self,
        description_path: str | Path | None = None,
        posture: str = "default",
        physics_dt: float | None = None,
        gui: bool = False,
        seed: int | None = None,
        bus_encoding: bool | None = None,
    ) -> None:
        self.description: BodyDescription = load_body_description(description_path)
        self.description_path = Path(description_path) if description_path is not None else DEFAULT_PATH
        spec = self.description.bus_encoding
        if bus_encoding and spec is None:
            raise ValueError(f"body {self.description.name} has no bus_encoding block")
        if bus_encoding is None:
            bus_encoding = spec is not None and spec.enabled
        #: The controller-drive bus (``None``: angles and commands pass as floats).
        self.bus: Bus | None = Bus(spec) if bus_encoding else None
        self._base = base_posture(self.description, posture)
        self.posture = posture
        physics = self.description.physics
        self.control_dt = physics.control_dt
        self.physics_dt = float(physics_dt) if physics_dt is not None else physics.physics_dt
        steps = self.control_dt / self.physics_dt if self.physics_dt > 0 else 0.5
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ValueError(f"physics_dt {self.physics_dt} must divide control_dt {self.control_dt}")
        self.steps_per_tick = round(steps)

        legs = self.description.legs
        self.leg_names = tuple(legs)
        self.joints_per_leg = tuple(tuple(leg.joints) for leg in legs.values())
        channels = [(leg, joint) for leg, joints in zip(self.leg_names, self.joints_per_leg) for joint in joints]
        self.sensor_names, self.command_names = joint_channel_names(channels)
        self.n_joints = len(channels)

        self.drives = SeriesElasticDrives.from_description(self.n_joints, self.description.actuator)
        self._client = p.connect(p.GUI if gui else p.DIRECT)
        self._body: BuiltBody | None = None
        self._ground = -1
        self.time = 0.0
        #: Wall time spent in PyBullet's step, in sensor reads and in command writes since the
        #: last reset (s); the runner reports it as the split of the physics time.
        self.time_split = BodyTimeSplit()
        try:
            self.reset(seed)
        except ValueError:
            self.close()
            raise

    # -- protocol -------------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> np.ndarray:
        """Rebuild the world in the chosen posture, drives at zero torsion.

        The physics is deterministic; ``seed`` only matters for ``posture="random"``, where it
        draws the start angles (then the robot stands ``random_posture.settle`` seconds on its
        drives, and the clock restarts at 0).
        """
        self.seed = seed
        angles = posture_angles(self.description, self.posture, seed)
        #: The start posture's joint angles {leg: {joint: rad}} (drawn ones for ``random``).
        self.posture_angles = angles_by_leg(self.description, angles)
        client = self._client
        p.resetSimulation(physicsClientId=client)
        physics = self.description.physics
        p.setGravity(*physics.gravity, physicsClientId=client)
        p.setTimeStep(self.physics_dt, physicsClientId=client)
        solver = {"enableConeFriction": int(physics.friction == "cone")}
        if physics.solver_iterations is not None:
            solver["numSolverIterations"] = physics.solver_iterations
        p.setPhysicsEngineParameter(**solver, physicsClientId=client)
        self._ground = build_ground(self.description, client)
        body = build_multibody(self.description, self._base, client, ground=self._ground)
        self._body = body
        self._indices = list(body.joint_indices)
        self._offsets = body.angle_offsets
        # Contact forces are summed per link into a list whose entry 0 is the base (link -1).
        self._n_link_slots = p.getNumJoints(body.body_id, physicsClientId=client) + 1
        self._distal_slots = np.array(body.distal_links) + 1
        for index, q in zip(self._indices, angles - self._offsets):
            p.resetJointState(body.body_id, index, float(q), physicsClientId=client)
        p.setJointMotorControlArray(
            body.body_id,
            self._indices,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * self.n_joints,
            forces=[0.0] * self.n_joints,
            physicsClientId=client,
        )
        self._read_joints()
        self.drives.reset(self._angle)
        sensors = self._sensors()
        if self.posture == RANDOM_POSTURE:
            rest = np.zeros(self.n_joints)
            for _ in range(round(self.description.random_posture.settle / self.control_dt)):
                sensors = self.step(rest)
        self.time = 0.0
        self.time_split = BodyTimeSplit()
        return sensors

    def step(self, commands: np.ndarray) -> np.ndarray:
        """Hold ``commands`` for one control tick, applying the drive law every physics step.

        Per physics step: the drive law and one ``setJointMotorControlArray`` (command write),
        PyBullet's step, one ``getJointStates`` (sensor read); each timed into
        :attr:`time_split`.
        """
        body_id = self._body.body_id
        client = self._client
        indices = self._indices
        dt = self.physics_dt
        drives = self.drives
        set_torques, step_physics, torque_control = p.setJointMotorControlArray, p.stepSimulation, p.TORQUE_CONTROL
        clock = perf_counter
        write = physics = read = 0.0
        start = clock()
        if self.bus is not None:
            commands = self.bus.send(commands)
        drives.set_command(commands)
        for _ in range(self.steps_per_tick):
            forces = drives.torque(self._angle, self._speed, dt).tolist()
            set_torques(body_id, indices, torque_control, forces=forces, physicsClientId=client)
            t1 = clock()
            step_physics(physicsClientId=client)
            t2 = clock()
            self._read_joints()
            t3 = clock()
            write += t1 - start
            physics += t2 - t1
            read += t3 - t2
            start = t3
        self.time += self.steps_per_tick * dt
        sensors = self._sensors()
        split = self.time_split
        split.step += physics
        split.commands += write
        split.sensors += read + (clock() - start)
        return sensors

    def observe(self) -> dict[str, np.ndarray]:
        """Pose and contacts for recording.

        ``joint_pos``/``motor_pos`` [legs, joints] (rad, authors' convention); ``body_pos`` [3]
        is the main body's centre of mass in world coordinates (m); ``body_rpy`` [3] its roll,
        pitch, yaw (rad, fixed x-y-z axes); ``foot_force`` [legs] is the ground's normal force on
        each leg's distal segment (Hector: the tibia, N) and ``contact`` [legs] is True where
        that force is positive (PyBullet also lists points a few mm before touch-down, with
        zero force; those do not count).
        """
        start = perf_counter()
        body = self._body
        client = self._client
        shape = (len(self.leg_names), -1)
        position, orientation = p.getBasePositionAndOrientation(body.body_id, physicsClientId=client)
        force = [0.0] * self._n_link_slots
        for point in p.getContactPoints(bodyA=body.body_id, bodyB=self._ground, physicsClientId=client):
            force[point[3] + 1] += point[9]
        foot_force = np.array(force)[self._distal_slots]
        observation = {
            "joint_pos": self._angle.reshape(shape).copy(),
            "motor_pos": self.drives.motor.reshape(shape).copy(),
            "body_pos": np.array(position),
            "body_rpy": np.array(p.getEulerFromQuaternion(orientation)),
            "foot_force": foot_force,
            "contact": foot_force > 0.0,
        }
        self.time_split.sensors += perf_counter() - start
        return observation

    def close(self) -> None:
        """Disconnect the physics client (safe to call twice)."""
        if self._client is not None and p.isConnected(self._client):
            p.disconnect(self._client)
        self._client = None

    # -- helpers ---------------------------------------------------------------------------

    def _read_joints(self) -> None:
        states = p.getJointStates(self._body.body_id, self._indices, physicsClientId=self._client)
        n = self.n_joints
        self._angle = self._offsets + np.fromiter(map(_POSITION, states), float, n)
        self._speed = np.fromiter(map(_SPEED, states), float, n)

    def _sensors(self) -> np.ndarray:
        motor, angle = self.drives.motor, self._angle
        if self.bus is not None:
            motor, angle = self.bus.read(motor), self.bus.read(angle)
        sensors = np.empty((self.n_joints, 3))
        sensors[:, 0] = motor
        sensors[:, 1] = angle
        sensors[:, 2] = self._speed
        return sensors.reshape(-1)
