"""The PyBullet world of the bridge (ROS-free): one robot, optionally a ground plane.

``SimWorld`` loads a URDF fixed or floating, switches PyBullet's default joint motors off
(VELOCITY_CONTROL with zero force), applies efforts with TORQUE_CONTROL clamped to the URDF
effort limits (saturations counted), steps the physics, and reads the state: joint positions,
velocities and applied efforts, the base pose in the URDF *link* frame (PyBullet reports the
base's inertial frame), contact forces per link, the centre of pressure of the feet (the measured
ZMP), an optional harness that holds the base, and scripted pushes (external forces at link COMs).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
from numpy.typing import ArrayLike, NDArray

from nd_common.errors import ConfigError, NdError
from nd_model.robots import mesh_search_root
from nd_sim_bridge.cop import center_of_pressure
from nd_sim_bridge.pushes import Push, PushSchedule, PushTimeline


class SimError(NdError):
    """The simulator cannot do what the configuration asks (bad URDF, unknown joint...)."""


@dataclass(frozen=True)
class HarnessSpec:
    """The DRC simulator's harness: the base is held by a constraint while the controller settles,
    lowered by ``lower_by_m`` over ``[lower_start_s, lower_start_s + lower_duration_s]``, then
    released at ``release_time_s``. With ``unload_duration_s`` > 0 the constraint's force limit falls
    linearly from ``max_force_n`` to 0 over the last ``unload_duration_s`` before the release, so the
    feet take the robot's weight gradually (a crane paying out) instead of all at once."""

    enabled: bool = False
    lower_start_s: float = 0.5
    lower_duration_s: float = 1.0
    lower_by_m: float = 0.0
    release_time_s: float = 2.0
    max_force_n: float = 5000.0
    unload_duration_s: float = 0.0

    def force_limit_n(self, time_s: float) -> float:
        """The harness constraint's force limit at ``time_s`` (before the release)."""
        if self.unload_duration_s <= 0.0:
            return self.max_force_n
        remaining = (self.release_time_s - time_s) / self.unload_duration_s
        return self.max_force_n * float(np.clip(remaining, 0.0, 1.0))


@dataclass(frozen=True)
class FrictionSpec:
    """Joint friction of the simulated plant only (model uncertainty): tau_f = -b qdot - f_c tanh(qdot/eps)."""

    viscous_n_m_s: float = 0.0
    coulomb_n_m: float = 0.0
    smoothing_rad_s: float = 0.01


@dataclass(frozen=True)
class WorldSpec:
    urdf_path: str
    fixed_base: bool = True
    time_step_s: float = 0.001
    gravity_m_s2: tuple[float, float, float] = (0.0, 0.0, -9.81)
    base_position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_orientation_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    joint_names: tuple[str, ...] = ()
    initial_positions: Mapping[str, float] = field(default_factory=dict)
    initial_velocities: Mapping[str, float] = field(default_factory=dict)
    ground_plane: bool = False
    ground_friction: float = 1.0
    robot_friction: float = 0.5  # every robot link's; the contact's coefficient is ground_friction * robot_friction
    solver_iterations: int = 50
    contact_links: tuple[str, ...] = ()
    contact_threshold_n: float = 5.0
    report_other_contacts: bool = False  # add a contact "other": any other robot link touching the ground
    harness: HarnessSpec = field(default_factory=HarnessSpec)
    friction: FrictionSpec = field(default_factory=FrictionSpec)
    pushes: PushSchedule = field(default_factory=PushSchedule)
    gui: bool = False


@dataclass
class JointInfo:
    name: str
    index: int
    lower: float
    upper: float
    effort_limit: float
    velocity_limit: float


@dataclass
class ContactState:
    link: str
    in_contact: bool
    normal_force_n: float
    slip_speed_m_s: float


class SimWorld:
    """One PyBullet client with one robot."""

    def __init__(self, spec: WorldSpec) -> None:
        self.spec = spec
        path = Path(spec.urdf_path)
        if not path.is_file():
            raise SimError("URDF not found", path=str(path))
        self.client = p.connect(p.GUI if spec.gui else p.DIRECT)
        if self.client < 0:
            raise SimError("cannot connect to PyBullet", gui=spec.gui)
        self._call(p.resetSimulation)
        self._call(p.setPhysicsEngineParameter, fixedTimeStep=spec.time_step_s,
                   numSolverIterations=spec.solver_iterations, deterministicOverlappingPairs=1)
        self._call(p.setGravity, *spec.gravity_m_s2)
        self.plane = -1
        if spec.ground_plane:
            shape = self._call(p.createCollisionShape, p.GEOM_PLANE)
            self.plane = self._call(p.createMultiBody, 0, shape)
            self._call(p.changeDynamics, self.plane, -1, lateralFriction=spec.ground_friction)
        try:
            meshes = mesh_search_root(path)  # package:// meshes (e.g. example-robot-data's Talos)
        except ConfigError as error:
            raise SimError(str(error), path=str(path)) from error
        if meshes is not None:
            self._call(p.setAdditionalSearchPath, str(meshes))
        # (URDF_MAINTAIN_LINK_ORDER crashes PyBullet 3.2.7 on the Atlas URDF; joints are mapped by name.)
        flags = p.URDF_USE_INERTIA_FROM_FILE
        try:
            self.robot = self._call(p.loadURDF, str(path), basePosition=spec.base_position_m,
                                    baseOrientation=spec.base_orientation_xyzw,
                                    useFixedBase=spec.fixed_base, flags=flags)
        except p.error as error:
            raise SimError(f"PyBullet cannot load the URDF: {error}", path=str(path)) from error
        self._read_joints()
        self._link_index = {self._call(p.getJointInfo, self.robot, j)[12].decode(): j
                            for j in range(self._call(p.getNumJoints, self.robot))}
        self._link_index[self._call(p.getBodyInfo, self.robot)[0].decode()] = -1
        for link in range(-1, self._call(p.getNumJoints, self.robot)):
            # PyBullet damps every link by default (0.04); the URDF's physics has no such term.
            self._call(p.changeDynamics, self.robot, link, linearDamping=0.0, angularDamping=0.0)
            if self._call(p.getDynamicsInfo, self.robot, link)[1] != spec.robot_friction:
                self._call(p.changeDynamics, self.robot, link, lateralFriction=spec.robot_friction)
        ids = [j.index for j in self.joints]
        self._call(p.setJointMotorControlArray, self.robot, ids, p.VELOCITY_CONTROL, forces=[0.0] * len(ids))
        self.effort_limit = np.array([j.effort_limit for j in self.joints])
        self.saturation_counts = np.zeros(len(self.joints), dtype=int)
        self.applied_effort = np.zeros(len(self.joints))
        self.time_s = 0.0
        self.steps = 0
        self._contact_ids = [self.link_index(name) for name in spec.contact_links]
        self._contact_points: list[tuple[Any, ...]] | None = None  # this step's, once asked (_link_contact_points)
        local = self._call(p.getDynamicsInfo, self.robot, -1)
        self._base_inertial_in_link = (local[3], local[4])
        self._harness_id: int | None = None
        self._push_links = {push.name: self.link_index(push.link) for push in spec.pushes.pushes}
        self.pushes = PushTimeline(spec.pushes)  # the run's push windows (a triggered one's once seen)
        self.reset(spec.initial_positions, spec.initial_velocities)

    # -- set-up -----------------------------------------------------------------------------
    def _call(self, function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        """``function`` (a pybullet call, untyped: its results are what pybullet returns) on this client."""
        return function(*args, physicsClientId=self.client, **kwargs)

    def _read_joints(self) -> None:
        movable: dict[str, JointInfo] = {}
        for j in range(self._call(p.getNumJoints, self.robot)):
            info = self._call(p.getJointInfo, self.robot, j)
            if info[2] in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
                name = info[1].decode()
                movable[name] = JointInfo(name, j, info[8], info[9], info[10], info[11])
        names = self.spec.joint_names or tuple(movable)
        unknown = [n for n in names if n not in movable]
        if unknown:
            raise SimError("joints not in the URDF", unknown=unknown, known=list(movable))
        self.joints = [movable[n] for n in names]
        self.joint_names = tuple(names)
        self._joint_ids = [j.index for j in self.joints]  # PyBullet's indices, for the one-call reads and writes

    def link_index(self, name: str) -> int:
        if name not in self._link_index:
            raise SimError("unknown link", link=name, known=sorted(self._link_index))
        return self._link_index[name]

    def reset(self, positions: Mapping[str, float], velocities: Mapping[str, float] | None = None) -> None:
        """Joint positions (rad) and velocities (rad/s, default 0) by name; the harness engages if configured."""
        velocities = velocities or {}
        unknown = [n for n in (*positions, *velocities) if n not in self.joint_names]
        if unknown:
            raise SimError("initial positions or velocities name unknown joints", unknown=unknown)
        for joint in self.joints:
            self._call(p.resetJointState, self.robot, joint.index, float(positions.get(joint.name, 0.0)),
                       float(velocities.get(joint.name, 0.0)))
        self._set_base_link_pose(self.spec.base_position_m, self.spec.base_orientation_xyzw)
        self._call(p.resetBaseVelocity, self.robot, [0, 0, 0], [0, 0, 0])
        if self.spec.harness.enabled and not self.spec.fixed_base:
            self._engage_harness()

    def pose(self, positions: Mapping[str, float], base_position: Sequence[float] | None = None,
             base_orientation_xyzw: Sequence[float] | None = None) -> None:
        """Place the robot without physics (for drawing a recorded state): joint positions by name
        (joints not named keep theirs) and, if given, the pose of the base *link* frame in the world,
        as ``/nd_sim/base_pose`` reports it. Velocities become zero; nothing is stepped."""
        unknown = [n for n in positions if n not in self.joint_names]
        if unknown:
            raise SimError("positions name unknown joints", unknown=unknown)
        for joint in self.joints:
            if joint.name in positions:
                self._call(p.resetJointState, self.robot, joint.index, float(positions[joint.name]), 0.0)
        if base_position is not None:
            self._set_base_link_pose(list(base_position),
                                     list(base_orientation_xyzw if base_orientation_xyzw is not None else (0, 0, 0, 1)))

    def _set_base_link_pose(self, position: ArrayLike, orientation: ArrayLike) -> None:
        """Place the base so that its URDF link frame (not its inertial frame) is at the pose."""
        inertial_pos, inertial_orn = self._call(p.multiplyTransforms, position, orientation,
                                                *self._base_inertial_in_link)
        self._call(p.resetBasePositionAndOrientation, self.robot, inertial_pos, inertial_orn)

    # -- harness ------------------------------------------------------------------------------
    def _engage_harness(self) -> None:
        position, orientation = self.base_pose()
        self._harness_start = np.array(position)
        self._harness_orientation = orientation
        self._harness_id = self._call(
            p.createConstraint, self.robot, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=[0, 0, 0], childFramePosition=self._inertial_position(position, orientation),
            parentFrameOrientation=[0, 0, 0, 1], childFrameOrientation=self._inertial_world_orientation(orientation))
        self._call(p.changeConstraint, self._harness_id, maxForce=self.spec.harness.max_force_n)

    def _inertial_position(self, position: ArrayLike, orientation: ArrayLike) -> tuple[float, float, float]:
        inertial: tuple[float, float, float] = self._call(p.multiplyTransforms, position, orientation,
                                                          *self._base_inertial_in_link)[0]
        return inertial

    def _inertial_world_orientation(self, orientation: ArrayLike) -> tuple[float, float, float, float]:
        inertial: tuple[float, float, float, float] = self._call(p.multiplyTransforms, [0, 0, 0], orientation,
                                                                 *self._base_inertial_in_link)[1]
        return inertial

    @property
    def harness_engaged(self) -> bool:
        return self._harness_id is not None

    def _update_harness(self) -> None:
        if self._harness_id is None:
            return
        spec = self.spec.harness
        if self.time_s >= spec.release_time_s:
            self._call(p.removeConstraint, self._harness_id)
            self._harness_id = None
            return
        fraction = 0.0
        if spec.lower_duration_s > 0:
            fraction = np.clip((self.time_s - spec.lower_start_s) / spec.lower_duration_s, 0.0, 1.0)
        # smooth lowering (cosine ramp) so the feet meet the ground gently
        drop = spec.lower_by_m * 0.5 * (1 - np.cos(np.pi * fraction))
        target = self._harness_start - np.array([0.0, 0.0, drop])
        self._call(p.changeConstraint, self._harness_id,
                   jointChildPivot=self._inertial_position(target, self._harness_orientation),
                   jointChildFrameOrientation=self._inertial_world_orientation(self._harness_orientation),
                   maxForce=spec.force_limit_n(self.time_s))

    # -- stepping -------------------------------------------------------------------------------
    def apply_efforts(self, efforts: NDArray[np.float64]) -> NDArray[np.float64]:
        """Clamp to the URDF effort limits (counting saturations), add the plant's joint friction,
        and set TORQUE_CONTROL for the next step. Returns the commanded efforts after clamping."""
        efforts = np.asarray(efforts, dtype=float)
        if efforts.shape != (len(self.joints),):
            raise SimError("effort vector has the wrong length", expected=len(self.joints), got=efforts.shape)
        clamped = np.clip(efforts, -self.effort_limit, self.effort_limit)
        self.saturation_counts += np.abs(efforts) > self.effort_limit
        self.applied_effort = clamped
        total = clamped + self._friction_torques()
        self._call(p.setJointMotorControlArray, self.robot, self._joint_ids, p.TORQUE_CONTROL, forces=total.tolist())
        return clamped

    def _friction_torques(self) -> NDArray[np.float64]:
        friction = self.spec.friction
        if friction.viscous_n_m_s == 0.0 and friction.coulomb_n_m == 0.0:
            return np.zeros(len(self.joints))
        _, velocity = self.joint_positions_velocities()
        torques: NDArray[np.float64] = (-friction.viscous_n_m_s * velocity
                                        - friction.coulomb_n_m * np.tanh(velocity / friction.smoothing_rad_s))
        return torques

    def active_pushes(self) -> list[Push]:
        """The pushes acting on the next step (the one starting at ``time_s``)."""
        return self.pushes.active(self.time_s)

    def _apply_pushes(self) -> None:
        """Every active push's force at its link's COM (world frame), for the next step only: PyBullet
        clears external forces after each stepSimulation."""
        for push in self.active_pushes():
            index = self._push_links[push.name]
            if index == -1:  # PyBullet's base position is its inertial frame: the COM
                com = self._call(p.getBasePositionAndOrientation, self.robot)[0]
            else:
                com = self._call(p.getLinkState, self.robot, index, computeForwardKinematics=True)[0]
            self._call(p.applyExternalForce, self.robot, index, list(push.force_n), list(com), p.WORLD_FRAME)

    def step(self) -> None:
        self._update_harness()
        self._apply_pushes()
        self._call(p.stepSimulation)
        self._contact_points = None
        self.steps += 1
        self.time_s = self.steps * self.spec.time_step_s
        if self.pushes.waiting:  # a push started by a contact event: this step's contact flags (no slip queries)
            self.pushes.observe(self.time_s, {name: force > self.spec.contact_threshold_n for name, force
                                              in zip(self.spec.contact_links, self._normal_forces(), strict=True)})

    # -- state ------------------------------------------------------------------------------------
    def joint_positions_velocities(self) -> tuple[NDArray[np.float64], np.ndarray]:
        states = self._call(p.getJointStates, self.robot, self._joint_ids)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def base_pose(self) -> tuple[NDArray[np.float64], np.ndarray]:
        """Pose of the URDF base *link* frame in the world: position (m), quaternion (x, y, z, w)."""
        inertial_pos, inertial_orn = self._call(p.getBasePositionAndOrientation, self.robot)
        inv_pos, inv_orn = self._call(p.invertTransform, *self._base_inertial_in_link)
        position, orientation = self._call(p.multiplyTransforms, inertial_pos, inertial_orn, inv_pos, inv_orn)
        return np.array(position), np.array(orientation)

    def base_velocity(self) -> tuple[NDArray[np.float64], np.ndarray]:
        linear, angular = self._call(p.getBaseVelocity, self.robot)
        return np.array(linear), np.array(angular)

    def link_pose(self, name: str) -> tuple[NDArray[np.float64], np.ndarray]:
        index = self.link_index(name)
        if index == -1:
            return self.base_pose()
        state = self._call(p.getLinkState, self.robot, index, computeForwardKinematics=True)
        return np.array(state[4]), np.array(state[5])

    def center_of_mass(self) -> NDArray[np.float64]:
        """Whole-robot COM in the world, from PyBullet's link COM frames and masses."""
        total, weighted = 0.0, np.zeros(3)
        for index in range(-1, self._call(p.getNumJoints, self.robot)):
            mass = self._call(p.getDynamicsInfo, self.robot, index)[0]
            if index == -1:
                position = self._call(p.getBasePositionAndOrientation, self.robot)[0]
            else:
                position = self._call(p.getLinkState, self.robot, index, computeForwardKinematics=True)[0]
            total += mass
            weighted += mass * np.array(position)
        return weighted / total

    def contacts(self) -> list[ContactState]:
        """Per configured contact link: total normal force from the ground and slip speed."""
        states = []
        for name, index, points, force in zip(self.spec.contact_links, self._contact_ids, self._link_contact_points(),
                                              self._normal_forces(), strict=True):
            slip = 0.0
            if points:
                if index == -1:  # the base link: PyBullet has no link state for it
                    linear = self._call(p.getBaseVelocity, self.robot)[0]
                else:
                    linear = self._call(p.getLinkState, self.robot, index, computeLinkVelocity=True)[6]
                slip = float(np.linalg.norm(np.array(linear)[:2]))
            states.append(ContactState(name, force > self.spec.contact_threshold_n, force, slip))
        if self.spec.report_other_contacts and self.plane >= 0:
            listed = set(self._contact_ids)
            others = [pt for pt in self._call(p.getContactPoints, bodyA=self.robot, bodyB=self.plane) if pt[3] not in listed]
            force = float(sum(pt[9] for pt in others))
            states.append(ContactState("other", force > self.spec.contact_threshold_n, force, 0.0))
        return states

    def _normal_forces(self) -> list[float]:
        """Each configured contact link's total normal force from the ground (N), from this step's points."""
        return [float(sum(pt[9] for pt in points)) for points in self._link_contact_points()]

    def _link_contact_points(self) -> list[tuple[Any, ...]]:
        """PyBullet's ground contact points of each configured contact link, queried once per step
        (PyBullet itself updates them only in stepSimulation): /nd_sim/contacts and the COP share them."""
        if self._contact_points is None:
            self._contact_points = [
                tuple(self._call(p.getContactPoints, bodyA=self.robot, bodyB=self.plane, linkIndexA=index))
                if self.plane >= 0 else () for index in self._contact_ids]
        return self._contact_points

    def foot_contact_points(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The ground contact points of the configured contact links: positions on the ground (N, 3,
        world frame) and normal forces (N,)."""
        points = [pt for link_points in self._link_contact_points() for pt in link_points]
        return np.array([pt[6] for pt in points]).reshape(-1, 3), np.array([pt[9] for pt in points], dtype=float)

    def center_of_pressure(self) -> NDArray[np.float64] | None:
        """The feet's centre of pressure on the ground (world frame), the measured ZMP; None when their
        total normal force is not above the contact threshold."""
        points, forces = self.foot_contact_points()
        return center_of_pressure(points, forces, self.spec.contact_threshold_n)

    def close(self) -> None:
        if self.client >= 0:
            p.disconnect(physicsClientId=self.client)
            self.client = -1
