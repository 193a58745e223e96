"""The trajectory node's configuration: its parameter schema (``PARAMS``), the DNN spec's keys out of a
snapshot (``dnn_params``) and ``preflight``, the orchestrator's check before any process starts.
ROS-free: nd_tools reads it without importing the node."""

from __future__ import annotations

from nd_common.errors import ConfigError
from nd_common.params import Param
from nd_trajectory.spec import SPEC_PARAMS, DnnSpec
from nd_trajectory.task_pose import COORDINATES

PARAMS = (
    Param("source", "dnn", "dnn: the trained network; analytic: the curves themselves at phase omega t",
          choices=("dnn", "analytic")),
    Param("frame_id", "base_link", "frame the tasks are expressed in"),
    Param("support_foot", "", "published once on /nd_trajectory/support_foot (latched); '' = not published"),
    Param("output.*.coordinates", ["x", "y"], f"what the task's curve components are, in order; from {COORDINATES}"),
    Param("hold_until_s", 0.0, "publish the source's start (with zero rates) until this time, then run it "
          "(e.g. a humanoid stands after its harness release before the motion starts)", minimum=0.0),
    Param("approach.wait", False, "hold the start until /nd_ik/approach says when the IK's approach to it ends "
          "(the orchestrator sets it when nd_ik runs); lock-step waits for that message before tick 1"),
    Param("via.per_cycle", 0, "via points per cycle announced ahead for via-point planners; 0 = none", minimum=0),
    Param("cache_dir", "~/.cache/nd_trajectory", "trained networks are cached here by a hash of their spec"),
    Param("weights_path", "", "if set, the trained network is also saved here (.npz, no pickle)"),
    Param("walk.enabled", False, "walk (thesis 8.5.2): the DNN's gait curves (tasks left_foot, right_foot, com) become "
          "com, torso, swing_foot [, left_hand, right_hand] in the current support foot's frame, switching at touchdown"),
    Param("walk.arm_swing", False, "gait 2: also publish left_hand and right_hand (x follows the swing-foot x curve)"),
    Param("walk.confirm_contacts", True, "a switch needs the swing foot's contact on /nd_sim/contacts (the gait waits)"),
    Param("walk.touchdown_timeout_s", 1.0, "longest wait for the touchdown contact; then the switch is forced (counted)",
          minimum=0.0),
    Param("walk.reach_down_m_s", 0.0, "while waiting for a late touchdown, lower the swing foot's target at this "
          "speed (0 = hold it at the plan)", minimum=0.0),
    Param("walk.reach_down_max_m", 0.03, "... at most this far below the plan", minimum=0.0),
    Param("walk.left_foot_frame", "l_foot", "left foot link (support frame, contact name)"),
    Param("walk.right_foot_frame", "r_foot", "right foot link (support frame, contact name)"),
    Param("walk.world_frame", "world", "frame of the planned footstep markers"),
    *SPEC_PARAMS,
)


def dnn_params(params) -> dict:
    """The spec's own keys out of the node's parameter snapshot."""
    names = {p.name for p in SPEC_PARAMS}
    patterns = [p.name.split("*")[0] for p in SPEC_PARAMS if "*" in p.name]
    return {k: v for k, v in params.items() if k in names or any(k.startswith(prefix) for prefix in patterns)}


def preflight(params) -> None:
    """The orchestrator's check before any process starts: the DNN spec and the output mapping."""
    spec = DnnSpec.from_mapping(dnn_params(params))
    outputs = params.group("output")
    for task in spec.tasks:
        coords = tuple(outputs.get(task.name, {}).get("coordinates", ()))
        if len(coords) != task.curve.dimension or any(c not in COORDINATES for c in coords):
            raise ConfigError(f"nd_trajectory.output.{task.name}.coordinates",
                              f"needs {task.curve.dimension} names from {COORDINATES}, got {list(coords)}")
