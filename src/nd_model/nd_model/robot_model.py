"""Robot kinematics and dynamics from a URDF, with Pinocchio (shared by nd_ik, nd_control and nd_tools).

``RobotModel`` owns the Pinocchio model and the order of the actuated joints that every
vector in the project uses (the URDF joint names). ``Configuration`` runs forward kinematics
once for a joint configuration and answers every kinematic query of that instant, the way
pink's ``Configuration`` does.

A deliberately wrong model (computed torque's +30 % masses, a payload the controller does not
know) is a perturbed copy of the Pinocchio model in memory: ``model.scaled(mass=1.3)``,
``model.with_payload("ee_link", 1.0)``.

Floating-base robots (Atlas) get a free-flyer root; task quantities relative to a frame of the
robot (the support foot) do not depend on the base pose, so their Jacobians over the actuated
joints are exact with the base at the identity.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.errors import NdError


class ModelError(NdError):
    """The URDF, a frame name or a vector does not fit the model."""


def skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class RobotModel:
    """A URDF loaded in Pinocchio, with the actuated joints in a fixed, named order."""

    def __init__(self, urdf_path: str | Path, floating_base: bool = False,
                 joint_names: Sequence[str] | None = None) -> None:
        path = Path(urdf_path)
        if not path.is_file():
            raise ModelError("URDF not found", path=str(path))
        try:
            if floating_base:
                self.model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
            else:
                self.model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as error:
            raise ModelError(f"Pinocchio cannot load the URDF: {error}", path=str(path)) from error
        self._bind(path, floating_base, joint_names)

    def _bind(self, urdf_path: Path, floating_base: bool, joint_names: Sequence[str] | None) -> None:
        """Everything derived from ``self.model``: the actuated joints, their indices and limits."""
        self.urdf_path = urdf_path
        self.floating_base = floating_base
        self.data = self.model.createData()
        actuated = [self.model.names[j] for j in range(1, self.model.njoints)
                    if self.model.joints[j].nq == 1 and self.model.joints[j].nv == 1]
        names = tuple(joint_names) if joint_names is not None else tuple(actuated)
        unknown = [n for n in names if n not in actuated]
        if unknown:
            raise ModelError("joints not in the model", unknown=unknown, known=actuated)
        self.joint_names: tuple[str, ...] = names
        joint_ids = [self.model.getJointId(n) for n in names]
        self.q_index: NDArray[np.intp] = np.array([self.model.joints[j].idx_q for j in joint_ids], dtype=int)
        self.v_index: NDArray[np.intp] = np.array([self.model.joints[j].idx_v for j in joint_ids], dtype=int)
        self.lower: NDArray[np.float64] = self.model.lowerPositionLimit[self.q_index].copy()
        self.upper: NDArray[np.float64] = self.model.upperPositionLimit[self.q_index].copy()
        self.effort_limit: NDArray[np.float64] = self.model.effortLimit[self.v_index].copy()
        self.velocity_limit: NDArray[np.float64] = self.model.velocityLimit[self.v_index].copy()
        self._neutral: NDArray[np.float64] = pin.neutral(self.model)
        self._fixed_frames: dict[str, bool] = {}
        self._frame_ids: dict[str, int] = {}

    def _perturbed(self, model: pin.Model) -> RobotModel:
        """A RobotModel of ``model`` (a modified copy of this one's) with the same joints and URDF path."""
        other = object.__new__(RobotModel)
        other.model = model
        other._bind(self.urdf_path, self.floating_base, self.joint_names)
        return other

    def scaled(self, mass: float) -> RobotModel:
        """A copy whose every body has its mass and rotational inertia times ``mass`` (same centres of
        mass): the "wrong model" of computed torque, built in memory."""
        if not mass > 0:
            raise ModelError("the mass scale must be > 0", mass=mass)
        model = self.model.copy()
        for i, body in enumerate(model.inertias):
            model.inertias[i] = pin.Inertia(mass * body.mass, body.lever.copy(), mass * body.inertia)
        return self._perturbed(model)

    def with_payload(self, link: str, mass_kg: float, xyz_m: Sequence[float] = (0.0, 0.0, 0.0),
                     radius_m: float = 0.05) -> RobotModel:
        """A copy with a solid sphere of ``mass_kg`` (inertia 2/5 m r^2) rigidly attached to frame
        ``link`` at ``xyz_m`` in that frame (the payload of nd_model.perturbation, in memory)."""
        if mass_kg < 0 or radius_m < 0:
            raise ModelError("payload mass and radius must be >= 0", mass_kg=mass_kg, radius_m=radius_m)
        frame = self.model.frames[self.frame_id(link)]
        sphere = pin.Inertia(mass_kg, np.zeros(3), 0.4 * mass_kg * radius_m**2 * np.eye(3))
        placement = frame.placement * pin.SE3(np.eye(3), np.asarray(xyz_m, dtype=float))
        model = self.model.copy()
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + placement.act(sphere)
        return self._perturbed(model)

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def total_mass(self) -> float:
        return float(pin.computeTotalMass(self.model))

    def frame_id(self, name: str) -> int:
        cached = self._frame_ids.get(name)
        if cached is not None:
            return cached
        if not self.model.existFrame(name):
            known = sorted({f.name for f in self.model.frames})
            raise ModelError("unknown frame", frame=name, known=known)
        self._frame_ids[name] = self.model.getFrameId(name)
        return self._frame_ids[name]

    def is_fixed_frame(self, name: str) -> bool:
        """True for a frame rigidly attached to the world (no joint between them)."""
        fixed = self._fixed_frames.get(name)
        if fixed is None:
            fixed = self._fixed_frames[name] = self.model.frames[self.frame_id(name)].parentJoint == 0
        return fixed

    def full_q(self, q_joints: NDArray[np.float64], base_pose: pin.SE3 | None = None) -> NDArray[np.float64]:
        """Pinocchio configuration vector from the actuated joint positions (and base pose)."""
        q_joints = np.asarray(q_joints, dtype=float)
        if q_joints.shape != (self.n_joints,):
            raise ModelError("joint vector has the wrong length", expected=self.n_joints, got=q_joints.shape)
        q = self._neutral.copy()
        q[self.q_index] = q_joints
        if self.floating_base and base_pose is not None:
            q[:7] = pin.SE3ToXYZQUAT(base_pose)
        return q

    def full_v(self, v_joints: NDArray[np.float64] | None) -> NDArray[np.float64]:
        v = np.zeros(self.model.nv)
        if v_joints is not None:
            v[self.v_index] = np.asarray(v_joints, dtype=float)
        return v

    def configuration(self, q_joints: NDArray[np.float64], v_joints: NDArray[np.float64] | None = None,
                      base_pose: pin.SE3 | None = None, data: pin.Data | None = None) -> Configuration:
        return Configuration(self, q_joints, v_joints, base_pose, data)

    # Joint-space dynamics of a fixed-base robot (the arm): M(q) q'' + C(q, q') q' + g(q) = tau.
    def mass_matrix(self, q_joints: NDArray[np.float64]) -> NDArray[np.float64]:
        q = self.full_q(q_joints)
        upper: NDArray[np.float64] = pin.crba(self.model, self.data, q)
        mass = np.triu(upper) + np.triu(upper, 1).T
        return mass[np.ix_(self.v_index, self.v_index)]

    def bias_forces(self, q_joints: NDArray[np.float64], v_joints: NDArray[np.float64]) -> NDArray[np.float64]:
        """C(q, q') q' + g(q), by RNEA with zero acceleration."""
        tau: NDArray[np.float64] = pin.nonLinearEffects(self.model, self.data, self.full_q(q_joints), self.full_v(v_joints))
        return tau[self.v_index].copy()

    def gravity_torques(self, q_joints: NDArray[np.float64]) -> NDArray[np.float64]:
        tau: NDArray[np.float64] = pin.computeGeneralizedGravity(self.model, self.data, self.full_q(q_joints))
        return tau[self.v_index].copy()

    def inverse_dynamics(self, q_joints: NDArray[np.float64], v_joints: NDArray[np.float64],
                         a_joints: NDArray[np.float64]) -> NDArray[np.float64]:
        tau: NDArray[np.float64] = pin.rnea(self.model, self.data, self.full_q(q_joints), self.full_v(v_joints),
                                            self.full_v(a_joints))
        return tau[self.v_index].copy()


class Configuration:
    """Forward kinematics of one joint configuration, computed once and queried many times."""

    def __init__(self, robot: RobotModel, q_joints: NDArray[np.float64], v_joints: NDArray[np.float64] | None = None,
                 base_pose: pin.SE3 | None = None, data: pin.Data | None = None) -> None:
        """``data``: a scratch ``pin.Data`` of ``robot.model`` to compute into (allocating one costs
        ~0.1 ms for Atlas, 20 times the kinematics); the caller must not use it for another live
        Configuration."""
        self.robot = robot
        self.q_joints = np.asarray(q_joints, dtype=float).copy()
        self.v_joints = None if v_joints is None else np.asarray(v_joints, dtype=float).copy()
        self.q = robot.full_q(self.q_joints, base_pose)
        self.v = robot.full_v(self.v_joints)
        self._data = pin.Data(robot.model) if data is None else data
        self._frame_jacobians: dict[str, NDArray[np.float64]] = {}
        if self.v_joints is None:
            pin.forwardKinematics(robot.model, self._data, self.q)
        else:
            pin.forwardKinematics(robot.model, self._data, self.q, self.v)
        pin.computeJointJacobians(robot.model, self._data)  # from the placements above: no second FK pass
        pin.updateFramePlacements(robot.model, self._data)

    def frame_pose(self, frame: str) -> pin.SE3:
        """Pose of ``frame`` in the world (root) frame."""
        return self._data.oMf[self.robot.frame_id(frame)]

    def frame_jacobian(self, frame: str) -> NDArray[np.float64]:
        """6 x n_joints Jacobian of ``frame`` (linear velocity of its origin; angular velocity),
        both in world axes (LOCAL_WORLD_ALIGNED), over the actuated joints."""
        if frame not in self._frame_jacobians:
            jac = pin.getFrameJacobian(self.robot.model, self._data, self.robot.frame_id(frame),
                                       pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            jac = jac[:, self.robot.v_index]
            jac.flags.writeable = False  # cached: shared by every query of this configuration
            self._frame_jacobians[frame] = jac
        return self._frame_jacobians[frame]

    @cached_property
    def _com(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        jac = pin.jacobianCenterOfMass(self.robot.model, self._data, self.q, False)
        return self._data.com[0].copy(), jac[:, self.robot.v_index].copy()

    def com(self) -> NDArray[np.float64]:
        """Centre of mass of the whole robot in the world frame."""
        return self._com[0]

    def com_jacobian(self) -> NDArray[np.float64]:
        return self._com[1]

    def relative_pose(self, frame: str, base_frame: str) -> pin.SE3:
        """Pose of ``frame`` in ``base_frame``."""
        return self.frame_pose(base_frame).actInv(self.frame_pose(frame))

    def point_in_base(self, point_world: NDArray[np.float64], base_frame: str) -> NDArray[np.float64]:
        base = self.frame_pose(base_frame)
        rotation: NDArray[np.float64] = base.rotation
        origin: NDArray[np.float64] = base.translation
        return rotation.T @ (np.asarray(point_world) - origin)

    def relative_point_jacobian(self, point_world: NDArray[np.float64], point_jacobian: NDArray[np.float64],
                                base_frame: str) -> NDArray[np.float64]:
        """3 x n Jacobian of a point's coordinates in ``base_frame``.

        d/dt R_b^T (p - p_b) = R_b^T (v_p - v_b + (p - p_b) x w_b); v_b = w_b = 0 for a base frame
        fixed to the world (the arm's base_link).
        """
        base = self.frame_pose(base_frame)
        rotation: NDArray[np.float64] = base.rotation
        if self.robot.is_fixed_frame(base_frame):
            return rotation.T @ point_jacobian
        jac_base = self.frame_jacobian(base_frame)
        origin: NDArray[np.float64] = base.translation
        offset = np.asarray(point_world) - origin
        return rotation.T @ (point_jacobian - jac_base[:3] + skew(offset) @ jac_base[3:])

    def relative_frame_jacobian(self, frame: str, base_frame: str) -> NDArray[np.float64]:
        """6 x n Jacobian of ``frame`` relative to ``base_frame``, in base axes: rows 0-2 the
        origin's velocity, rows 3-5 the angular velocity R_b^T (w_f - w_b).

        The formulas of ``relative_point_jacobian`` and the angular rows, in as few numpy calls as
        they allow (the same operations in the same order: the same bits)."""
        jac = self.frame_jacobian(frame)
        base = self.frame_pose(base_frame)
        out = np.empty(jac.shape)
        if self.robot.is_fixed_frame(base_frame):
            np.matmul(base.rotation.T, jac.reshape(2, 3, -1), out=out.reshape(2, 3, -1))
            return out
        jac_base = self.frame_jacobian(base_frame)
        relative = jac - jac_base  # [v_f - v_b; w_f - w_b]
        relative[:3] += skew(self.frame_pose(frame).translation - base.translation) @ jac_base[3:]
        np.matmul(base.rotation.T, relative.reshape(2, 3, -1), out=out.reshape(2, 3, -1))
        return out
