"""Hector in PyBullet: the multibody of a body description driven by series-elastic drives.

The class is generic over the description (any legged body of parts, revolute joints and one
drive law); its defaults point at Hector's data file. Angles are in the authors' convention:
posture angle + PyBullet joint position. The body walks in a scene (:mod:`simulate.world`;
default the plane z = 0), may be pushed or slip (:mod:`simulate.world.disturbances`), and may
have lost legs (:mod:`simulate.bodies.amputation`).
"""

from __future__ import annotations

from collections.abc import Mapping
from operator import itemgetter
from pathlib import Path
from time import perf_counter
from typing import TYPE_CHECKING

import numpy as np

from nwn_dsl.errors import suggest
from simulate.bodies.actuator import SeriesElasticDrives
from simulate.bodies.amputation import removed_joints, removed_segments
from simulate.bodies.bus import Bus
from simulate.bodies.description import DEFAULT_PATH, RANDOM_POSTURE, BodyDescription, load_body_description
from simulate.bodies.posture import angles_by_leg, base_posture, posture_angles
from simulate.bodies.protocol import BodyTimeSplit, ClosesOnExit, joint_channel_names
from simulate.bodies.pybullet_module import pybullet as p
from simulate.bodies.urdf import MISSING, BuiltBody, build_multibody
from simulate.world.build import build_ground
from simulate.world.disturbances import Disturbances
from simulate.world.terrain import Terrain, incline_gravity, terrain

if TYPE_CHECKING:
    from simulate.world.scene import Scene

__all__ = ["PyBulletHector"]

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
    scene : simulate.world.scene.Scene, optional
        The world (``None``: the plane z = 0, built as before scenes existed).
    disturbances : simulate.world.disturbances.Disturbances, optional
        Push the main body or let a foot slip.
    amputation : mapping of str to str, optional
        Leg → the segment it is cut below (its lower segments are not built, its controller keeps
        running).

    Raises
    ------
    ValueError
        An unknown posture, a ``physics_dt`` that does not divide the control tick, bus encoding
        asked of a description without one, an amputation or a slip naming an unknown leg or
        segment.
    """

    def __init__(
        self,
        description_path: str | Path | None = None,
        posture: str = "default",
        physics_dt: float | None = None,
        gui: bool = False,
        seed: int | None = None,
        bus_encoding: bool | None = None,
        scene: Scene | None = None,
        disturbances: Disturbances | None = None,
        amputation: Mapping[str, str] | None = None,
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
        #: The scene (``None``: the plane z = 0) and the primitives of its ground.
        self.scene = scene
        self.terrain: Terrain | None = terrain(scene) if scene is not None else None
        self.disturbances = disturbances if disturbances else None
        #: Leg → the segment it is cut below, and the segments that are gone.
        self.amputation = dict(amputation or {})
        self.removed = removed_segments(self.description, self.amputation)
        self._missing = np.array(removed_joints(self.description, self.removed), dtype=np.int64)
        self._present = np.setdiff1d(np.arange(self.n_joints), self._missing)
        self._slip_link = self._check_slip()
        self._client = p.connect(p.GUI if gui else p.DIRECT)
        self._body: BuiltBody | None = None
        self._grounds: tuple[int, ...] = ()
        self._disturbing: Disturbances | None = None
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
        incline = self.scene.incline if self.scene is not None else None
        p.setGravity(*(physics.gravity if incline is None else incline_gravity(physics.gravity, incline)),
                     physicsClientId=client)
        p.setTimeStep(self.physics_dt, physicsClientId=client)
        solver = {"enableConeFriction": int(physics.friction == "cone")}
        if physics.solver_iterations is not None:
            solver["numSolverIterations"] = physics.solver_iterations
        p.setPhysicsEngineParameter(**solver, physicsClientId=client)
        ground = self.terrain if self.terrain is not None else Terrain(0.0, (), None)
        self._grounds = build_ground(ground, physics.ground.friction, physics.ground.restitution, client)
        body = build_multibody(self.description, self._base, client, ground=self._grounds, removed=self.removed)
        self._body = body
        self._indices = [body.joint_indices[k] for k in self._present]
        self._offsets = body.angle_offsets
        # Contact forces are summed per link into a list whose entry 0 is the base (link -1); a
        # foot an amputation removed reads the extra last entry, which stays 0.
        self._n_link_slots = p.getNumJoints(body.body_id, physicsClientId=client) + 1
        distal = np.array(body.distal_links)
        self._distal_slots = np.where(distal == MISSING, self._n_link_slots, distal + 1)
        if self._missing.size:
            self._n_link_slots += 1
        for index, q in zip(self._indices, (angles - self._offsets)[self._present]):
            p.resetJointState(body.body_id, index, float(q), physicsClientId=client)
        p.setJointMotorControlArray(
            body.body_id,
            self._indices,
            p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self._indices),
            forces=[0.0] * len(self._indices),
            physicsClientId=client,
        )
        self._disturbing = None
        self._slipping = False
        self._angle = np.array(angles, dtype=float)  # removed joints start at the posture's angles
        self._speed = np.zeros(self.n_joints)
        self._read_joints()
        self.drives.reset(self._angle)
        sensors = self._sensors()
        if self.posture == RANDOM_POSTURE:
            rest = np.zeros(self.n_joints)
            for _ in range(round(self.description.random_posture.settle / self.control_dt)):
                sensors = self.step(rest)
        self.time = 0.0
        self.time_split = BodyTimeSplit()
        self._disturbing = self.disturbances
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
        present = self._present if self._missing.size else None
        disturbing = self._disturbing
        for k in range(self.steps_per_tick):
            forces = drives.torque(self._angle, self._speed, dt)
            forces = (forces if present is None else forces[present]).tolist()
            set_torques(body_id, indices, torque_control, forces=forces, physicsClientId=client)
            if disturbing is not None:
                self._disturb(disturbing, self.time + k * dt)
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
        each leg's distal segment (Hector: the tibia, N; 0 for a foot an amputation removed) and
        ``contact`` [legs] is True where that force is positive (PyBullet also lists points a few
        mm before touch-down, with zero force; those do not count). Where the scene's ground is not
        the plane z = 0, ``ground_height`` is the height of the ground below the centre of mass.
        """
        start = perf_counter()
        body = self._body
        client = self._client
        shape = (len(self.leg_names), -1)
        position, orientation = p.getBasePositionAndOrientation(body.body_id, physicsClientId=client)
        force = [0.0] * self._n_link_slots
        for ground in self._grounds:
            for point in p.getContactPoints(bodyA=body.body_id, bodyB=ground, physicsClientId=client):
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
        if self.terrain is not None and not self.terrain.is_flat_plane:
            observation["ground_height"] = self.terrain.height(np.array(position[0]), np.array(position[1]))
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
        if not self._missing.size:
            n = self.n_joints
            self._angle = self._offsets + np.fromiter(map(_POSITION, states), float, n)
            self._speed = np.fromiter(map(_SPEED, states), float, n)
            return
        # A removed joint's drive turns unloaded: its joint side is its motor side.
        n = len(self._indices)
        angle, speed = self._angle.copy(), self._speed.copy()
        angle[self._present] = self._offsets[self._present] + np.fromiter(map(_POSITION, states), float, n)
        speed[self._present] = np.fromiter(map(_SPEED, states), float, n)
        angle[self._missing] = self.drives.motor[self._missing]
        speed[self._missing] = self.drives.command[self._missing]
        self._angle, self._speed = angle, speed

    def _check_slip(self) -> int | None:
        """The leg index whose foot a slip names (``ValueError`` for an unknown or removed foot)."""
        slip = self.disturbances.slip if self.disturbances else None
        if slip is None:
            return None
        if slip.leg not in self.leg_names:
            raise ValueError(f"slip: unknown leg '{slip.leg}'{suggest(slip.leg, self.leg_names)}; "
                             f"legs: {', '.join(self.leg_names)}")
        if slip.leg in self.removed and list(self.description.legs[slip.leg].segments)[-1] in self.removed[slip.leg]:
            raise ValueError(f"slip: leg {slip.leg}'s foot was removed by the amputation")
        return self.leg_names.index(slip.leg)

    def _disturb(self, disturbing: Disturbances, t: float) -> None:
        """Apply the disturbances acting on the physics step that begins at ``t``."""
        client, body_id, dt = self._client, self._body.body_id, self.physics_dt
        if disturbing.pushing(t, dt):
            com, _ = p.getBasePositionAndOrientation(body_id, physicsClientId=client)
            p.applyExternalForce(body_id, -1, list(disturbing.push.force), com, p.WORLD_FRAME, physicsClientId=client)
        if self._slip_link is not None:
            slipping = disturbing.slipping(t, dt)
            if slipping != self._slipping:
                self._slipping = slipping
                friction = disturbing.slip.friction if slipping else self.description.physics.parts.friction
                link = self._body.distal_links[self._slip_link]
                p.changeDynamics(body_id, link, lateralFriction=friction, physicsClientId=client)

    def _sensors(self) -> np.ndarray:
        motor, angle = self.drives.motor, self._angle
        if self.bus is not None:
            motor, angle = self.bus.read(motor), self.bus.read(angle)
        sensors = np.empty((self.n_joints, 3))
        sensors[:, 0] = motor
        sensors[:, 1] = angle
        sensors[:, 2] = self._speed
        return sensors.reshape(-1)
