"""The IK node's configuration: its parameter schema (``PARAMS``), the factories that read a validated
snapshot (task stack, task rows, humanoid tasks, joint weights) and ``preflight``, the orchestrator's
check before any process starts. ROS-free: nd_tools reads it without importing the node."""

from __future__ import annotations

import numpy as np

from nd_common.config_records import JointValues, joint_value_params
from nd_common.errors import ConfigError, NdError
from nd_common.params import Param
from nd_ik.humanoid import HumanoidTaskConfig, HumanoidTasks, JointWeights
from nd_ik.ik_params import IK_PARAMS
from nd_ik.tasks import ComTask, FrameTask, Task, TaskStack
from nd_ik.tasks.base import POSE_ROWS
from nd_model.config import ModelParams

PARAMS = (
    Param("robot.urdf", "three_link/three_link.urdf", "URDF of the kinematic model"),
    Param("robot.floating_base", False, "the model's root is a free flyer (humanoids)"),
    Param("joints", [""], "joints of the joint reference, in order; [''] = every actuated joint"),
    Param("base_frame", "base_link", "frame the tasks are expressed in (the support foot for humanoids)"),
    Param("task_set", "tasks", "tasks: the task.* definitions below; humanoid: the thesis's humanoid task vector "
          "(COM, torso, swing foot [, hands]) in the support foot's frame (nd_ik.humanoid)",
          choices=("tasks", "humanoid")),
    Param("humanoid.support_foot", "left", "support (base) foot", choices=("left", "right")),
    Param("humanoid.torso_frame", "utorso", "frame whose orientation is the torso task"),
    Param("humanoid.hands", [""], "sides whose hand x is a task (gait 2: [left, right]); [''] = none"),
    Param("humanoid.hand_rows", ["x"], "rows of the hand tasks"),
    Param("joint_weights.patterns", [""], "weighted IK: joint name patterns (first match wins); [''] = unweighted, "
          "or the humanoid defaults (legs 1, back 4, arms 100, neck 100) for task_set humanoid"),
    Param("joint_weights.values", [1.0], "weights of joint_weights.patterns", minimum=1e-9),
    Param("tasks", ["ee"], "task names, in the order of the task vector"),
    Param("task.*.kind", "frame", "frame: pose of a frame; com: centre of mass", choices=("frame", "com")),
    Param("task.*.frame", "", "the task's frame (kind frame)"),
    Param("task.*.rows", ["x", "y", "rz"], "rows of the task: a subset of x, y, z, rx, ry, rz"),
    Param("solver", "clik", "clik: closed-loop IK; via_points: chapter-5 via-point planner",
          choices=("clik", "via_points")),
    Param("rate_divisor", 1, "solve every n-th tick; in between the joint reference is extrapolated at constant "
          "acceleration and diagnostics are not published", minimum=1),
    Param("markers.period_ticks", 20, "publish /nd/markers every this many solved ticks; 0 = never", minimum=0),
    Param("approach.enabled", True, "approach the first reference point from the measured start within the limits "
          "before the solver starts (nd_ik.approach)"),
    Param("approach.start_tolerance_m", 1e-3, "no approach when the first task reference is this close to the robot's "
          "pose (norm of the task error)", minimum=0.0),
    Param("approach.velocity_fraction", 0.5, "approach: fraction of the URDF joint velocity limits", minimum=1e-3,
          maximum=1.0),
    *joint_value_params("approach.acceleration_rad_s2", [5.0], "approach: joint acceleration limit (rad/s^2), one "
                        "value or one per joint, or a map keyed by joint name", minimum=1e-6,
                        item_minimum=1e-6),
    Param("limits.enforce", True, "limit the published joint reference to limits.velocity_fraction x the URDF velocity "
          "limits and limits.acceleration_rad_s2 (counted); false = count the samples over the limits only"),
    Param("limits.velocity_fraction", 1.0, "limiter: fraction of the URDF joint velocity limits", minimum=1e-3,
          maximum=1.0),
    *joint_value_params("limits.acceleration_rad_s2", [1000.0], "limiter: joint acceleration limit (rad/s^2), one "
                        "value or one per joint, or a map keyed by joint name", minimum=1e-6,
                        item_minimum=1e-6),
    *IK_PARAMS,
)
DEFAULTS = {p.name: p.default for p in PARAMS}


def build_tasks(params, base_frame: str) -> TaskStack:
    groups = params.group("task")
    tasks: list[Task] = []
    for name in params["tasks"]:
        spec = groups.get(name)
        if spec is None:
            raise ConfigError(f"nd_ik.task.{name}", "task listed in `tasks` has no task.<name>.* parameters")
        kind = spec.get("kind", "frame")
        rows = tuple(spec.get("rows", ("x", "y", "z")))
        if kind == "com":
            tasks.append(ComTask(name, base_frame, rows))
        else:
            if not spec.get("frame"):
                raise ConfigError(f"nd_ik.task.{name}.frame", "a frame task needs a frame")
            tasks.append(FrameTask(name, spec["frame"], base_frame, rows))
    return TaskStack(tasks)


def task_rows(params) -> dict[str, tuple[str, ...]]:
    """Rows of every task of a validated nd_ik parameter snapshot (for the run's metrics)."""
    if params["task_set"] == "humanoid":
        config = humanoid_config(params)
        rows = {"com": ("x", "y", "z"), "torso": ("rx", "ry", "rz"), "swing_foot": ("x", "y", "z", "rx", "ry", "rz")}
        rows.update({f"{side}_hand": tuple(config.hand_rows) for side in config.hands})
        return rows
    groups = params.group("task")
    return {name: tuple(groups.get(name, {}).get("rows", ())) for name in params["tasks"]}


def humanoid_config(params) -> HumanoidTaskConfig:
    values = {"support_foot": params["humanoid.support_foot"], "torso_frame": params["humanoid.torso_frame"],
              "hands": tuple(h for h in params["humanoid.hands"] if h), "hand_rows": tuple(params["humanoid.hand_rows"])}
    return HumanoidTaskConfig.from_params(values)


def joint_weights(params, joint_names: tuple[str, ...]) -> np.ndarray | None:
    """Weights of a weighted IK from name patterns, the humanoid defaults, or None (unweighted)."""
    patterns = [p for p in params["joint_weights.patterns"] if p]
    if patterns:
        values = params["joint_weights.values"]
        if len(values) != len(patterns):
            raise ConfigError("nd_ik.joint_weights.values", "needs one value per pattern",
                              patterns=len(patterns), values=len(values))
        return JointWeights.from_patterns(joint_names, dict(zip(patterns, values, strict=True))).weights
    if params["task_set"] == "humanoid":
        return JointWeights.from_patterns(joint_names).weights
    return None


#: The per-joint acceleration limits (rad/s^2): a list (one value, or one per joint) or a map by joint name.
ACCELERATION_LIMITS = ("approach.acceleration_rad_s2", "limits.acceleration_rad_s2")


def acceleration_limit(params, key: str, joint_names: tuple[str, ...]) -> np.ndarray:
    """The acceleration limit ``key`` per joint, in ``joint_names`` order (a list, or a map keyed by joint name)."""
    values = JointValues.from_snapshot(params, key, DEFAULTS[key], error_key=f"nd_ik.{key}")
    return values.for_joints(joint_names, noun="joint of the IK")


def _as_config_error(key: str, step):
    """Run ``step``; an IK or model error it raises becomes a ConfigError naming ``key``."""
    try:
        return step()
    except ConfigError:
        raise
    except NdError as error:
        raise ConfigError(key, str(error)) from error


def preflight(params) -> None:
    """The orchestrator's check before any process starts: the model, its frames and tasks, and every
    list that must have one entry per joint or per task row."""
    robot = ModelParams.from_snapshot(params).load("nd_ik")
    if params["task_set"] == "humanoid":
        stack = _as_config_error("nd_ik.humanoid", lambda: HumanoidTasks(robot, humanoid_config(params)).stack)
    else:
        _as_config_error("nd_ik.base_frame", lambda: robot.frame_id(params["base_frame"]))
        for name in params["tasks"]:
            rows = params.group("task").get(name, {}).get("rows", ("x", "y", "z"))  # as build_tasks
            unknown = [r for r in rows if r not in POSE_ROWS]
            if unknown or not rows:
                raise ConfigError(f"nd_ik.task.{name}.rows", f"rows must be a non-empty subset of {list(POSE_ROWS)}, "
                                  f"got {list(rows)}")
        stack = build_tasks(params, params["base_frame"])
        for task in stack.tasks:
            if isinstance(task, FrameTask):
                _as_config_error(f"nd_ik.task.{task.name}.frame", lambda t=task: robot.frame_id(t.frame))
    gains = params["clik.gain_per_s"]
    if len(gains) not in (1, stack.dim):
        raise ConfigError("nd_ik.clik.gain_per_s", f"needs 1 or {stack.dim} values (one per task row), got {len(gains)}")
    joint_weights(params, robot.joint_names)
    for key in ACCELERATION_LIMITS:
        acceleration_limit(params, key, robot.joint_names)

