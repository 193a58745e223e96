"""The IK node's configuration, declared once as a frozen record (``IkConfig``; the parameter schema
``PARAMS`` derives from it), the factories that read it (task stack, joint weights) and ``preflight``,
the orchestrator's check before any process starts. ROS-free: nd_tools reads it without importing the node."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from nd_common.config_records import ConfigRecord, JointValues, joint_values, named_groups, nested, setting
from nd_common.errors import ConfigError, NdError
from nd_ik.balance import DcmFeedbackConfig
from nd_ik.humanoid import HumanoidTaskConfig, HumanoidTasks, JointWeights
from nd_ik.ik_params import ClikParams, InverseParams, ViaParams
from nd_ik.tasks import ComTask, FrameTask, Task, TaskStack
from nd_ik.tasks.base import POSE_ROWS
from nd_model.config import ModelParams

T = TypeVar("T")


@dataclass(frozen=True)
class HumanoidParams(ConfigRecord):
    """``humanoid.*``"""

    support_foot: str = setting("left", "support (base) foot", choices=("left", "right"))
    torso_frame: str = setting("utorso", "frame whose orientation is the torso task")
    left_foot_frame: str = setting("l_foot", "the left foot's frame (the tasks' frame while it supports)")
    right_foot_frame: str = setting("r_foot", "the right foot's frame")
    left_hand_frame: str = setting("l_hand", "the left hand's frame (hands: [left])")
    right_hand_frame: str = setting("r_hand", "the right hand's frame (hands: [right])")
    hands: tuple[str, ...] = setting([""], "sides whose hand x is a task (gait 2: [left, right]); [''] = none")
    hand_rows: tuple[str, ...] = setting(["x"], "rows of the hand tasks")


@dataclass(frozen=True)
class JointWeightsParams(ConfigRecord):
    """``joint_weights.*``"""

    patterns: tuple[str, ...] = setting([""], "weighted IK: joint name patterns (first match wins); [''] = "
                                        "unweighted, or the humanoid defaults (legs 1, back 4, arms 100, neck 100) "
                                        "for task_set humanoid")
    values: tuple[float, ...] = setting([1.0], "weights of joint_weights.patterns", minimum=1e-9)


@dataclass(frozen=True)
class TaskParams(ConfigRecord):
    """``task.<name>.*``: one task of the ``tasks`` set."""

    kind: str = setting("frame", "frame: pose of a frame; com: centre of mass", choices=("frame", "com"))
    frame: str = setting("", "the task's frame (kind frame)")
    rows: tuple[str, ...] = setting(["x", "y", "z"], "rows of the task: a subset of x, y, z, rx, ry, rz")


@dataclass(frozen=True)
class ApproachParams(ConfigRecord):
    """``approach.*``"""

    enabled: bool = setting(True, "approach the first reference point from the measured start within the limits "
                            "before the solver starts (nd_ik.approach)")
    start_tolerance_m: float = setting(1e-3, "no approach when the first task reference is this close to the "
                                       "robot's pose (norm of the task error)", minimum=0.0)
    velocity_fraction: float = setting(0.5, "approach: fraction of the URDF joint velocity limits",
                                       minimum=1e-3, maximum=1.0)
    acceleration_rad_s2: JointValues = joint_values([5.0], "approach: joint acceleration limit (rad/s^2), one value "
                                                    "or one per joint, or a map keyed by joint name", minimum=1e-6,
                                                    item_minimum=1e-6)


@dataclass(frozen=True)
class LimitsParams(ConfigRecord):
    """``limits.*``"""

    enforce: bool = setting(True, "limit the published joint reference to limits.velocity_fraction x the URDF "
                            "velocity limits and limits.acceleration_rad_s2 (counted); false = count the samples "
                            "over the limits only")
    velocity_fraction: float = setting(1.0, "limiter: fraction of the URDF joint velocity limits",
                                       minimum=1e-3, maximum=1.0)
    acceleration_rad_s2: JointValues = joint_values([1000.0], "limiter: joint acceleration limit (rad/s^2), one "
                                                    "value or one per joint, or a map keyed by joint name",
                                                    minimum=1e-6, item_minimum=1e-6)


@dataclass(frozen=True)
class BalanceParams(ConfigRecord):
    """``balance.*``: the COM target corrected by the measured DCM (``nd_ik.balance``; task_set humanoid)."""

    enabled: bool = setting(False, "move the COM target against the measured DCM's error (humanoid tasks only)")
    measurement: str = setting("base_pose", "the measured COM: base_pose (joints + /nd_sim/base_pose, in the support "
                               "foot's level frame) or joints (relative to the support foot, as if it lay flat)",
                               choices=("base_pose", "joints"))
    gain: float = setting(1.0, "k_xi: COM target offset per metre of DCM error", minimum=0.0)
    com_height_m: float = setting(0.80, "the pendulum's COM height above the ground (m; the gait's com_height_m)",
                                  minimum=1e-3)
    max_offset_m: float = setting(0.03, "bound on the horizontal offset of the COM target (m)", minimum=0.0)
    time_constant_s: float = setting(0.02, "low-pass time constant of the offset (s); 0 = none", minimum=0.0)
    velocity_time_constant_s: float = setting(0.0, "low-pass time constant of the measured COM velocity (s); 0 = none",
                                              minimum=0.0)
    start_s: float = setting(0.0, "simulated time from which the feedback acts (s; after the harness lets go)",
                             minimum=0.0)

    def check(self, task_set: str) -> None:
        """The combinations the fields cannot check alone (ConfigError naming the key)."""
        if self.enabled and task_set != "humanoid":
            raise ConfigError("nd_ik.balance.enabled", "balance feedback needs task_set humanoid (a COM task)",
                              got=task_set)

    def feedback_config(self) -> DcmFeedbackConfig:
        return DcmFeedbackConfig(self.gain, self.com_height_m, self.max_offset_m, self.time_constant_s,
                                 self.velocity_time_constant_s)


@dataclass(frozen=True)
class IkConfig(ConfigRecord):
    """The IK node's configuration; the solvers' records (``inverse``, ``clik``, ``via``) are
    ``nd_ik.ik_params``'s, read by the solver factories."""

    NODE = "nd_ik"

    model: ModelParams = nested(ModelParams, name="")
    base_frame: str = setting("base_link", "frame the tasks are expressed in (the support foot for humanoids)")
    task_set: str = setting("tasks", "tasks: the task.* definitions below; humanoid: the thesis's humanoid task "
                            "vector (COM, torso, swing foot [, hands]) in the support foot's frame (nd_ik.humanoid)",
                            choices=("tasks", "humanoid"))
    humanoid: HumanoidParams = nested(HumanoidParams)
    balance: BalanceParams = nested(BalanceParams)
    joint_weights: JointWeightsParams = nested(JointWeightsParams)
    tasks: tuple[str, ...] = setting(["ee"], "task names, in the order of the task vector")
    task: Mapping[str, TaskParams] = named_groups(TaskParams)
    solver: str = setting("clik", "clik: closed-loop IK; via_points: chapter-5 via-point planner",
                          choices=("clik", "via_points"))
    rate_divisor: int = setting(1, "solve every n-th tick; in between the joint reference is extrapolated at "
                                "constant acceleration and diagnostics are not published", minimum=1)
    markers_period_ticks: int = setting(20, "publish /nd/markers every this many solved ticks; 0 = never",
                                        name="markers.period_ticks", minimum=0)
    approach: ApproachParams = nested(ApproachParams)
    limits: LimitsParams = nested(LimitsParams)
    inverse: InverseParams = nested(InverseParams)
    clik: ClikParams = nested(ClikParams)
    via: ViaParams = nested(ViaParams)

    def humanoid_tasks(self) -> HumanoidTaskConfig:
        """The humanoid task vector's configuration (``humanoid.*``)."""
        h = self.humanoid
        return HumanoidTaskConfig.from_params({
            "support_foot": h.support_foot, "torso_frame": h.torso_frame, "left_foot_frame": h.left_foot_frame,
            "right_foot_frame": h.right_foot_frame, "left_hand_frame": h.left_hand_frame,
            "right_hand_frame": h.right_hand_frame, "hands": tuple(s for s in h.hands if s), "hand_rows": h.hand_rows})

    def task_rows(self) -> dict[str, tuple[str, ...]]:
        """Rows of every task (for the run's metrics)."""
        if self.task_set == "humanoid":
            config = self.humanoid_tasks()
            rows = {"com": ("x", "y", "z"), "torso": ("rx", "ry", "rz"), "swing_foot": ("x", "y", "z", "rx", "ry", "rz")}
            rows.update({f"{side}_hand": tuple(config.hand_rows) for side in config.hands})
            return rows
        return {name: self.task[name].rows if name in self.task else () for name in self.tasks}


#: The node's configuration record and its parameter schema (derived from it).
CONFIG = IkConfig
PARAMS = IkConfig.params()


def build_tasks(config: IkConfig, base_frame: str) -> TaskStack:
    tasks: list[Task] = []
    for name in config.tasks:
        spec = config.task.get(name)
        if spec is None:
            raise ConfigError(f"nd_ik.task.{name}", "task listed in `tasks` has no task.<name>.* parameters")
        if spec.kind == "com":
            tasks.append(ComTask(name, base_frame, spec.rows))
        else:
            if not spec.frame:
                raise ConfigError(f"nd_ik.task.{name}.frame", "a frame task needs a frame")
            tasks.append(FrameTask(name, spec.frame, base_frame, spec.rows))
    return TaskStack(tasks)


def joint_weights(config: IkConfig, joint_names: tuple[str, ...]) -> np.ndarray | None:
    """Weights of a weighted IK from name patterns, the humanoid defaults, or None (unweighted)."""
    patterns = [p for p in config.joint_weights.patterns if p]
    if patterns:
        values = config.joint_weights.values
        if len(values) != len(patterns):
            raise ConfigError("nd_ik.joint_weights.values", "needs one value per pattern",
                              patterns=len(patterns), values=len(values))
        weights: np.ndarray = JointWeights.from_patterns(joint_names, dict(zip(patterns, values, strict=True))).weights
        return weights
    if config.task_set == "humanoid":
        defaults: np.ndarray = JointWeights.from_patterns(joint_names).weights
        return defaults
    return None


def acceleration_limit(values: JointValues, joint_names: tuple[str, ...]) -> np.ndarray:
    """An acceleration limit (rad/s^2) per joint, in ``joint_names`` order (a list, or a map keyed by joint name)."""
    limit: np.ndarray = dataclasses.replace(values, key=f"nd_ik.{values.key}").for_joints(joint_names,
                                                                                          noun="joint of the IK")
    return limit


def _as_config_error(key: str, step: Callable[[], T]) -> T:
    """Run ``step``; an IK or model error it raises becomes a ConfigError naming ``key``."""
    try:
        return step()
    except ConfigError:
        raise
    except NdError as error:
        raise ConfigError(key, str(error)) from error


def preflight(config: IkConfig) -> None:
    """The orchestrator's check before any process starts: the model, its frames and tasks, and every
    list that must have one entry per joint or per task row."""
    robot = config.model.load("nd_ik")
    config.balance.check(config.task_set)
    if config.task_set == "humanoid":
        stack = _as_config_error("nd_ik.humanoid", lambda: HumanoidTasks(robot, config.humanoid_tasks()).stack)
    else:
        _as_config_error("nd_ik.base_frame", lambda: robot.frame_id(config.base_frame))
        for name in config.tasks:
            rows = config.task[name].rows if name in config.task else TaskParams().rows  # as build_tasks
            unknown = [r for r in rows if r not in POSE_ROWS]
            if unknown or not rows:
                raise ConfigError(f"nd_ik.task.{name}.rows", f"rows must be a non-empty subset of {list(POSE_ROWS)}, "
                                  f"got {list(rows)}")
        stack = build_tasks(config, config.base_frame)
        for task in stack.tasks:
            if isinstance(task, FrameTask):
                _as_config_error(f"nd_ik.task.{task.name}.frame", functools.partial(robot.frame_id, task.frame))
    gains = config.clik.gain_per_s
    if len(gains) not in (1, stack.dim):
        raise ConfigError("nd_ik.clik.gain_per_s", f"needs 1 or {stack.dim} values (one per task row), got {len(gains)}")
    joint_weights(config, robot.joint_names)
    for values in (config.approach.acceleration_rad_s2, config.limits.acceleration_rad_s2):
        acceleration_limit(values, robot.joint_names)
