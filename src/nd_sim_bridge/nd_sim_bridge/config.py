"""The bridge node's configuration: its parameter schema (``PARAMS``) and ``preflight``, the
orchestrator's check before any process starts (names against the URDF, parallel lists). ROS-free:
nd_tools reads it without importing the node."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from nd_common.config_records import JointValues, joint_value_params
from nd_common.errors import ConfigError
from nd_common.params import Param
from nd_model.robots import resolve_urdf, urdf_names

#: Message types the bridge accepts as the lock-step answer (``lockstep.answer_type``).
ANSWER_TYPE_NAMES = ("sensor_msgs/JointState", "trajectory_msgs/MultiDOFJointTrajectory")

PARAMS = (
    Param("robot.urdf", "", "URDF path, absolute or relative to nd_model/robots; empty = clock only (no robot)"),
    Param("robot.fixed_base", True, "fix the URDF root to the world"),
    Param("robot.base_position_m", [0.0, 0.0, 0.0], "initial pose of the base link frame in the world", length=3),
    Param("robot.base_orientation_xyzw", [0.0, 0.0, 0.0, 1.0], "initial base orientation (quaternion)", length=4),
    Param("robot.joints", [""], "simulated joints in the order of /joint_states and array commands; [''] = all"),
    *joint_value_params("robot.initial_positions", [0.0], "initial joint positions (rad): a map keyed by joint name "
                        "(every simulated joint), or a list: one value for all, one per simulated joint, or one per "
                        "robot.initial_joint_names"),
    *joint_value_params("robot.initial_velocities", [0.0], "initial joint velocities (rad/s, to start on a moving "
                        "reference), as robot.initial_positions; [0.0] = at rest"),
    Param("robot.initial_joint_names", [""], "the list form's joints: robot.initial_positions / initial_velocities "
          "hold one value per name (the others start at 0); [''] = the lists are per simulated joint"),
    Param("physics.time_step_s", 0.001, "physics step", minimum=1e-5, maximum=0.05),
    Param("physics.gravity_m_s2", [0.0, 0.0, -9.81], "gravity in the world frame", length=3),
    Param("physics.solver_iterations", 50, "PyBullet constraint solver iterations", minimum=1),
    Param("world.ground_plane", False, "add a ground plane at z = 0"),
    Param("world.ground_friction", 1.0, "lateral friction of the ground", minimum=0.0),
    Param("contacts.links", [""], "links whose ground contact is published on /nd_sim/contacts"),
    Param("contacts.threshold_n", 5.0, "normal force above which a link is in contact", minimum=0.0),
    Param("contacts.report_other", False, "also publish 'other': any other robot link touching the ground (a fall)"),
    Param("harness.enabled", False, "hold the floating base with a constraint at start"),
    Param("harness.lower_start_s", 0.5, "when the harness starts lowering the robot", minimum=0.0),
    Param("harness.lower_duration_s", 1.0, "how long lowering takes", minimum=0.0),
    Param("harness.lower_by_m", 0.0, "how far the harness lowers the base", minimum=0.0),
    Param("harness.release_time_s", 2.0, "when the harness lets go", minimum=0.0),
    Param("harness.max_force_n", 5000.0, "harness constraint force limit", minimum=0.0),
    Param("harness.unload_duration_s", 0.0, "the force limit falls linearly to 0 over this time before the release",
          minimum=0.0),
    Param("plant.mass_scale", 1.0, "model uncertainty: the simulated links' masses and inertias times this",
          minimum=0.01),
    Param("plant.payload_kg", 0.0, "model uncertainty: an unmodelled payload (solid sphere) on plant.payload_link",
          minimum=0.0),
    Param("plant.payload_link", "ee_link", "link that carries the payload"),
    Param("plant.viscous_friction_n_m_s", 0.0, "joint viscous friction of the simulated plant only", minimum=0.0),
    Param("plant.coulomb_friction_n_m", 0.0, "joint Coulomb friction of the simulated plant only", minimum=0.0),
    Param("run.duration_s", 0.0, "stop after this much simulated time; 0 = run until stopped", minimum=0.0),
    Param("run.status_path", "", "if set, a JSON progress file (sim time, real-time factor) rewritten every "
          "run.status_period_s"),
    Param("run.status_period_s", 0.5, "how often the progress file is rewritten (wall time)", minimum=0.01),
    Param("run.gui", False, "open the PyBullet GUI instead of DIRECT"),
    Param("control.period_steps", 1, "physics steps per published state / command (the control period)", minimum=1),
    Param("lockstep.answer_topic", "/joint_commands", "topic whose message stamped k lets the bridge step past k"),
    Param("lockstep.answer_type", "sensor_msgs/JointState", "message type of the answer topic",
          choices=ANSWER_TYPE_NAMES),
    Param("lockstep.resend_period_s", 0.2, "publish the current state again if unanswered for this long", minimum=0.01),
    Param("lockstep.timeout_s", 10.0, "fail the run if a state stays unanswered this long", minimum=0.1),
    Param("lockstep.startup_timeout_s", 120.0, "like timeout_s, for the first state (nodes are starting)", minimum=0.1),
    Param("lockstep.wait_for_recorder", False, "do not publish the first state before the recorder is ready (in "
          "realtime too: the recorder is ready once every node of the graph is, so the run starts with the graph)"),
    Param("lockstep.recorder_window_steps", 0, "never run more than this many ticks ahead of the recorder; 0 = off",
          minimum=0),
    Param("lockstep.graph_nodes", [""], "the other nodes of the graph (the orchestrator sets them): a lock-step timeout "
          "names those missing from the ROS graph, and a command publisher from any other node stops the run"),
    Param("lockstep.max_rejected_commands", 100, "fail the run after this many rejected commands; 0 = never", minimum=0),
    Param("commands.max_abs_effort_n_m", 1e4, "reject a command with a larger effort magnitude (N m; N for a "
          "prismatic joint): junk, not a torque the URDF's limit would merely clamp", minimum=0.0),
    Param("graph.check_period_s", 0.25, "check the publishers of the bridge's topics this often (wall time); "
          "0 = never", minimum=0.0),
    Param("realtime.rate_factor", 1.0, "realtime mode: simulated seconds per wall second", minimum=0.01),
    Param("realtime.command_timeout_s", 0.1, "realtime mode: go to the safe state after this long without a command",
          minimum=0.001),
    Param("realtime.safe_damping_n_m_s", 5.0, "realtime mode: joint damping applied in the safe state", minimum=0.0),
    Param("realtime.max_command_age_s", 0.5, "realtime mode: ignore a command stamped more than this (sim time) "
          "before the current tick: stale, never applied late", minimum=0.0),
)


def names(values: list[str]) -> tuple[str, ...]:
    """The non-empty entries of a name list ([''] = none)."""
    return tuple(v for v in values if v)


def preflight(params) -> None:
    """The orchestrator's check before any process starts: names against the URDF, parallel lists,
    the base orientation."""
    urdf = params["robot.urdf"]
    if not urdf:
        return  # clock only
    urdf_has = urdf_names(resolve_urdf(urdf, "nd_sim_bridge.robot.urdf"), "nd_sim_bridge.robot.urdf")
    for key in ("robot.joints", "robot.initial_joint_names"):
        unknown = [n for n in names(params[key]) if n not in urdf_has.joints]
        if unknown:
            raise ConfigError(f"nd_sim_bridge.{key}", f"joints not in the URDF: {unknown}", known=list(urdf_has.joints))
    initial_state(params, names(params["robot.joints"]) or urdf_has.joints)
    for link in names(params["contacts.links"]):
        if link not in urdf_has.links:
            raise ConfigError("nd_sim_bridge.contacts.links", f"link {link!r} is not in the URDF", known=list(urdf_has.links))
    if params["plant.payload_kg"] > 0.0 and params["plant.payload_link"] not in urdf_has.links:
        raise ConfigError("nd_sim_bridge.plant.payload_link", f"link {params['plant.payload_link']!r} is not in the URDF",
                          known=list(urdf_has.links))
    if not np.linalg.norm(params["robot.base_orientation_xyzw"]) > 1e-9:
        raise ConfigError("nd_sim_bridge.robot.base_orientation_xyzw", "a quaternion must not be zero")


def initial_state(params: Mapping[str, Any], joints: Sequence[str]) -> tuple[dict[str, float], dict[str, float]]:
    """(positions, velocities) by joint name of the simulated ``joints`` at the start:
    the maps ``robot.initial_positions.<joint>`` / ``robot.initial_velocities.<joint>`` (every simulated
    joint), or the lists, paired with ``robot.initial_joint_names`` when that names joints. A list left
    at its default [0.0] gives no entry (every joint starts at rest at 0)."""
    listed = names(params["robot.initial_joint_names"])
    state = []
    for key in ("robot.initial_positions", "robot.initial_velocities"):
        values = JointValues.from_snapshot(params, key, [0.0], error_key=f"nd_sim_bridge.{key}")
        if values.by_joint and listed:
            raise ConfigError(values.key, "is a map keyed by joint name: leave robot.initial_joint_names empty")
        if listed and (key == "robot.initial_positions" or values.values != values.default):
            if len(values.values) != len(listed):
                raise ConfigError(values.key, f"needs one value per robot.initial_joint_names ({len(listed)}), got "
                                  f"{len(values.values)}")
            state.append(dict(zip(listed, values.values, strict=True)))
        elif not values.by_joint and values.values == values.default:
            state.append({})  # at rest at 0
        else:
            state.append(dict(zip(joints, values.for_joints(joints, noun="simulated joint").tolist(), strict=True)))
    return state[0], state[1]
