"""The humanoid task vector of the thesis (section 8.4.1), in the support foot's frame.

x_e = [x_com (3), x_torso (3), x_sf (6)] (12 rows; + the x row of each hand for gait 2: 14), all
expressed in the support (base) foot's link frame with that foot as the base of the chain. With a
floating-base Pinocchio model the relative quantities do not depend on the base pose, so the
12 x 28 Jacobian over the actuated joints is exact (no finite differences; thesis eq. 8.1-8.3 uses
forward differences).

Orientation rows. The thesis writes the torso and swing-foot orientation as roll-pitch-yaw
(phi, theta, psi) and its Jacobian rows as d(rpy)/dq. Our tasks use the proper rotation error
log(R_d R^T) (base axes) and, as Jacobian rows, the relative angular velocity w in base axes.
The two are related by w = E(rpy) d(rpy)/dt (``rpy_rate_matrix``, fixed-axis R = Rz Ry Rx); E = I at
rpy = 0, so for the upright torso and the flat swing foot of section 8.5 they agree to first
order. ``thesis_task_vector`` / ``thesis_jacobian`` give the thesis's form (for tests and plots).

Weighted IK. ``JointWeights`` scales the Jacobian's columns, A = J W^(-1/2), so that any inverse of
A (DLS, M-ZNN) minimises the weighted joint rate q'^T W q' instead of |q'|^2: solve A u = x', then
q' = W^(-1/2) u. (The Atlas prototype's null-space posture term is in bench/atlas_prototype.py.)
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.errors import ConfigError
from nd_common.records import TaskSample
from nd_common.rotations import matrix_from_quaternion, quaternion_from_matrix, rpy_from_matrix
from nd_ik.tasks import ComTask, FrameTask, TaskError, TaskStack
from nd_model.robot_model import Configuration, RobotModel

SIDES = ("left", "right")

#: Default joint weights (W in q'^T W q'): a larger weight makes a joint move less. Legs move the
#: COM; the back helps keep the torso upright; arms and neck barely move (they would otherwise be
#: used to shift the COM, which the thesis's arms-down posture does not do).
DEFAULT_JOINT_WEIGHTS: dict[str, float] = {"*_leg_*": 1.0, "back_*": 4.0, "*_arm_*": 100.0, "neck_*": 100.0}


@dataclass(frozen=True)
class HumanoidTaskConfig:
    """Which frames make up the task vector, and which foot is the support (base) foot now."""

    support_foot: str = "left"
    left_foot_frame: str = "l_foot"
    right_foot_frame: str = "r_foot"
    torso_frame: str = "utorso"
    hands: tuple[str, ...] = ()  # sides whose hand x row is a task (gait 2: ("left", "right"))
    left_hand_frame: str = "l_hand"
    right_hand_frame: str = "r_hand"
    hand_rows: tuple[str, ...] = ("x",)

    def __post_init__(self) -> None:
        if self.support_foot not in SIDES:
            raise ConfigError("support_foot", f"must be one of {SIDES}", got=self.support_foot)
        bad = [h for h in self.hands if h not in SIDES]
        if bad or len(set(self.hands)) != len(self.hands):
            raise ConfigError("hands", f"must be distinct sides from {SIDES}", got=self.hands)

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> HumanoidTaskConfig:
        """From flat parameters (a node's snapshot or a YAML mapping); unknown keys are rejected."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(params) - known)
        if unknown:
            raise ConfigError(unknown[0], f"unknown humanoid task parameter; known: {', '.join(sorted(known))}")
        values = dict(params)
        for key in ("hands", "hand_rows"):
            if key in values:
                values[key] = tuple(values[key])
        return cls(**values)

    def foot_frame(self, side: str) -> str:
        return self.left_foot_frame if side == "left" else self.right_foot_frame

    def hand_frame(self, side: str) -> str:
        return self.left_hand_frame if side == "left" else self.right_hand_frame

    @property
    def swing_foot(self) -> str:
        return "right" if self.support_foot == "left" else "left"


def rpy_rate_matrix(rpy: NDArray[np.float64]) -> NDArray[np.float64]:
    """E(rpy) with w = E (roll', pitch', yaw')' for R = Rz(yaw) Ry(pitch) Rx(roll), w in the fixed axes."""
    _, pitch, yaw = rpy
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


class HumanoidTasks:
    """The thesis's task vector (COM, torso, swing foot [, hands]) in the support foot's frame.

    Row order: ``com`` (x, y, z), ``torso`` (rx, ry, rz), ``swing_foot`` (x, y, z, rx, ry, rz), then
    ``left_hand`` / ``right_hand`` (``hand_rows``). Task names follow the trajectory topic (docs/ARCHITECTURE.md, Topics).
    """

    def __init__(self, robot: RobotModel, config: HumanoidTaskConfig | None = None) -> None:
        self.robot = robot
        self.config = config or HumanoidTaskConfig()
        for frame in (self.config.left_foot_frame, self.config.right_foot_frame, self.config.torso_frame,
                      *(self.config.hand_frame(h) for h in self.config.hands)):
            robot.frame_id(frame)  # raises ModelError naming the frame
        self.stack = self._build_stack()

    def _build_stack(self) -> TaskStack:
        config = self.config
        base = config.foot_frame(config.support_foot)
        tasks = [ComTask("com", base),
                 FrameTask("torso", config.torso_frame, base, ("rx", "ry", "rz")),
                 FrameTask("swing_foot", config.foot_frame(config.swing_foot), base)]
        tasks += [FrameTask(f"{side}_hand", config.hand_frame(side), base, config.hand_rows) for side in config.hands]
        return TaskStack(tasks)

    # -- the task vector ---------------------------------------------------------------------
    @property
    def support_foot(self) -> str:
        return self.config.support_foot

    @property
    def base_frame(self) -> str:
        """The frame every task is expressed in (``header.frame_id`` of the reference)."""
        return self.config.foot_frame(self.config.support_foot)

    @property
    def swing_frame(self) -> str:
        return self.config.foot_frame(self.config.swing_foot)

    @property
    def names(self) -> tuple[str, ...]:
        return self.stack.names

    @property
    def dim(self) -> int:
        return self.stack.dim

    def error(self, configuration: Configuration, targets: Mapping[str, TaskSample]) -> NDArray[np.float64]:
        """x_d - f(q) (eq. 2.6) with proper rotation errors."""
        return self.stack.error(configuration, targets)

    def jacobian(self, configuration: Configuration) -> NDArray[np.float64]:
        """dim x 28 Jacobian (eq. 8.2) with angular-velocity rows for the orientations."""
        return self.stack.jacobian(configuration)

    def target_rate(self, targets: Mapping[str, TaskSample]) -> NDArray[np.float64]:
        return self.stack.target_rate(targets)

    def target_rate_derivative(self, targets: Mapping[str, TaskSample]) -> NDArray[np.float64]:
        return self.stack.target_rate_derivative(targets)

    def measure(self, configuration: Configuration) -> dict[str, TaskSample]:
        return self.stack.measure(configuration)

    # -- the thesis's roll-pitch-yaw form ----------------------------------------------------------
    def thesis_task_vector(self, configuration: Configuration) -> NDArray[np.float64]:
        """x_e as the thesis writes it: COM xyz, torso rpy, swing foot xyz + rpy (+ hand rows)."""
        base = self.base_frame
        com = configuration.point_in_base(configuration.com(), base)
        torso = rpy_from_matrix(configuration.relative_pose(self.config.torso_frame, base).rotation)
        swing = configuration.relative_pose(self.swing_frame, base)
        parts = [com, torso, swing.translation, rpy_from_matrix(swing.rotation)]
        for task in self.stack.tasks[3:]:
            hand = configuration.relative_pose(task.frame, base)  # type: ignore[attr-defined]
            parts.append(task.select(np.concatenate([hand.translation, rpy_from_matrix(hand.rotation)])))
        return np.concatenate(parts)

    def thesis_jacobian(self, configuration: Configuration) -> NDArray[np.float64]:
        """d(thesis x_e)/dq: our Jacobian with each angular-velocity block mapped by E(rpy)^-1."""
        if self.config.hands and any(r.startswith("r") for r in self.config.hand_rows):
            raise TaskError("thesis_jacobian supports position rows of the hands only", hand_rows=self.config.hand_rows)
        jac = self.jacobian(configuration).copy()
        x = self.thesis_task_vector(configuration)
        for rows in (slice(3, 6), slice(9, 12)):
            jac[rows] = np.linalg.solve(rpy_rate_matrix(x[rows]), jac[rows])
        return jac

    # -- support-foot switching -------------------------------------------------------------------
    def switch_support(self, targets: Mapping[str, TaskSample],
                       configuration: Configuration | None = None) -> dict[str, TaskSample]:
        """Make the swing foot the support foot; return ``targets`` re-expressed in the new base.

        T = pose of the new support foot in the old one: from ``configuration`` (measured) when
        given, else from the swing-foot target. Points map by T^-1, orientations by R_T^T, and rates
        are rotated only (at a switch both feet are at rest on the ground). The new swing foot's
        target is the old support foot, T^-1, at rest.
        """
        old_base, new_base = self.base_frame, self.swing_frame
        if configuration is not None:
            new_in_old = configuration.relative_pose(new_base, old_base)
        else:
            swing = targets["swing_foot"]
            new_in_old = pin.SE3(matrix_from_quaternion(swing.quaternion_xyzw), swing.position)
        old_in_new = new_in_old.inverse()
        rotation = old_in_new.rotation
        switched: dict[str, TaskSample] = {}
        for name, sample in targets.items():
            if name == "swing_foot":
                switched[name] = TaskSample(name, old_in_new.translation.copy(), quaternion_from_matrix(rotation))
                continue
            switched[name] = TaskSample(
                name, old_in_new.act(sample.position),
                quaternion_from_matrix(rotation @ matrix_from_quaternion(sample.quaternion_xyzw)),
                rotation @ sample.linear_velocity, rotation @ sample.angular_velocity,
                rotation @ sample.linear_acceleration, rotation @ sample.angular_acceleration)
        self.config = replace(self.config, support_foot=self.config.swing_foot)
        self.stack = self._build_stack()
        return switched


class JointWeights:
    """Weights W (diagonal) of a weighted IK, applied as a column scaling of the Jacobian.

    min q'^T W q' subject to J q' = x'  <=>  q' = W^(-1/2) u with u the minimum-norm solution of
    (J W^(-1/2)) u = x'. So DLS, pinv or M-ZNN run unchanged on A = ``scale_jacobian(J)`` (and on
    dA/dt = ``scale_jacobian(dJ/dt)``, the weights being constant), and ``joint_rate(u)`` maps back.
    """

    def __init__(self, weights: NDArray[np.float64]) -> None:
        weights = np.asarray(weights, dtype=float)
        if weights.ndim != 1 or np.any(~np.isfinite(weights)) or np.any(weights <= 0):
            raise ConfigError("joint_weights", "weights must be finite and positive", got=weights.tolist())
        self.weights = weights
        self.inv_sqrt = 1.0 / np.sqrt(weights)
        self.sqrt = np.sqrt(weights)

    @classmethod
    def from_patterns(cls, joint_names: Sequence[str], patterns: Mapping[str, float] | None = None,
                      default: float = 1.0) -> JointWeights:
        """Weight per joint from shell patterns (first match wins), e.g. ``DEFAULT_JOINT_WEIGHTS``."""
        patterns = DEFAULT_JOINT_WEIGHTS if patterns is None else patterns
        weights = [next((float(w) for p, w in patterns.items() if fnmatch.fnmatchcase(n, p)), default) for n in joint_names]
        return cls(np.array(weights))

    def scale_jacobian(self, jacobian: NDArray[np.float64]) -> NDArray[np.float64]:
        """A = J W^(-1/2) (columns scaled)."""
        return np.asarray(jacobian) * self.inv_sqrt

    def joint_rate(self, weighted_rate: NDArray[np.float64]) -> NDArray[np.float64]:
        """q' = W^(-1/2) u."""
        return self.inv_sqrt * np.asarray(weighted_rate)
