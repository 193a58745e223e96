"""The bridge node's configuration, declared once as a frozen record (``BridgeConfig``; the parameter
schema ``PARAMS`` derives from it), and ``preflight``, the orchestrator's check before any process
starts (names against the URDF, parallel lists, the push schedule). ROS-free: nd_tools reads it without importing the node."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from nd_common.config_records import ConfigRecord, JointValues, joint_values, named_groups, nested, setting
from nd_common.errors import ConfigError
from nd_model.robots import resolve_urdf, urdf_names
from nd_sim_bridge.pushes import PUSH_STARTS, Push, PushSchedule, PushTrigger, check_schedule

#: Message types the bridge accepts as the lock-step answer (``lockstep.answer_type``).
ANSWER_TYPE_NAMES = ("sensor_msgs/JointState", "trajectory_msgs/MultiDOFJointTrajectory")

@dataclass(frozen=True)
class RobotParams(ConfigRecord):
    """``robot.*``"""

    urdf: str = setting("", "URDF path, absolute or relative to nd_model/robots; empty = clock only (no robot)")
    fixed_base: bool = setting(True, "fix the URDF root to the world")
    base_position_m: tuple[float, ...] = setting([0.0, 0.0, 0.0], "initial pose of the base link frame in the world",
                                                 length=3)
    base_orientation_xyzw: tuple[float, ...] = setting([0.0, 0.0, 0.0, 1.0], "initial base orientation (quaternion)",
                                                       length=4)
    joints: tuple[str, ...] = setting([""], "simulated joints in the order of /joint_states and array commands; [''] "
                                      "= all")
    initial_positions: JointValues = joint_values([0.0], "initial joint positions (rad): a map keyed by joint name "
                                                  "(every simulated joint), or a list: one value for all, one per "
                                                  "simulated joint, or one per robot.initial_joint_names")
    initial_velocities: JointValues = joint_values([0.0], "initial joint velocities (rad/s, to start on a moving "
                                                   "reference), as robot.initial_positions; [0.0] = at rest")
    initial_joint_names: tuple[str, ...] = setting([""], "the list form's joints: robot.initial_positions / "
                                                   "initial_velocities hold one value per name (the others start at "
                                                   "0); [''] = the lists are per simulated joint")


@dataclass(frozen=True)
class PhysicsParams(ConfigRecord):
    """``physics.*``"""

    time_step_s: float = setting(0.001, "physics step", minimum=1e-05, maximum=0.05)
    gravity_m_s2: tuple[float, ...] = setting([0.0, 0.0, -9.81], "gravity in the world frame", length=3)
    solver_iterations: int = setting(50, "PyBullet constraint solver iterations", minimum=1)


@dataclass(frozen=True)
class WorldParams(ConfigRecord):
    """``world.*``"""

    ground_plane: bool = setting(False, "add a ground plane at z = 0")
    ground_friction: float = setting(1.0, "lateral friction of the ground", minimum=0.0)
    robot_friction: float = setting(0.5, "lateral friction of every robot link (PyBullet's default 0.5); Bullet "
                                    "multiplies the two: a foot's friction coefficient is ground_friction x this",
                                    minimum=0.0)


@dataclass(frozen=True)
class ContactsParams(ConfigRecord):
    """``contacts.*``"""

    links: tuple[str, ...] = setting([""], "links whose ground contact is published on /nd_sim/contacts")
    threshold_n: float = setting(5.0, "normal force above which a link is in contact", minimum=0.0)
    report_other: bool = setting(False, "also publish 'other': any other robot link touching the ground (a fall)")


@dataclass(frozen=True)
class HarnessParams(ConfigRecord):
    """``harness.*``"""

    enabled: bool = setting(False, "hold the floating base with a constraint at start")
    lower_start_s: float = setting(0.5, "when the harness starts lowering the robot", minimum=0.0)
    lower_duration_s: float = setting(1.0, "how long lowering takes", minimum=0.0)
    lower_by_m: float = setting(0.0, "how far the harness lowers the base", minimum=0.0)
    release_time_s: float = setting(2.0, "when the harness lets go", minimum=0.0)
    max_force_n: float = setting(5000.0, "harness constraint force limit", minimum=0.0)
    unload_duration_s: float = setting(0.0, "the force limit falls linearly to 0 over this time before the release",
                                       minimum=0.0)


@dataclass(frozen=True)
class PlantParams(ConfigRecord):
    """``plant.*``"""

    mass_scale: float = setting(1.0, "model uncertainty: the simulated links' masses and inertias times this", minimum=0.01)
    payload_kg: float = setting(0.0, "model uncertainty: an unmodelled payload (solid sphere) on plant.payload_link",
                                minimum=0.0)
    payload_link: str = setting("ee_link", "link that carries the payload")
    viscous_friction_n_m_s: float = setting(0.0, "joint viscous friction of the simulated plant only", minimum=0.0)
    coulomb_friction_n_m: float = setting(0.0, "joint Coulomb friction of the simulated plant only", minimum=0.0)


def _positive(value: float) -> str | None:
    return None if value > 0 else f"must be > 0, got {value!r}"


@dataclass(frozen=True)
class PushParams(ConfigRecord):
    """``perturbation.push.<name>.*``: one scripted push (nd_sim_bridge.pushes)."""

    link: str = setting("", "link pushed at its centre of mass", required=True)
    time_s: float = setting(0.0, "when the push starts (simulated time); after lift_off / touchdown: when it starts "
                            "watching for that event", required=True, minimum=0.0)
    force_n: tuple[float, ...] = setting([0.0, 0.0, 0.0], "the force (x, y, z, N) in the world frame", length=3,
                                         required=True)
    duration_s: float = setting(0.1, "how long the force acts: [start, start + duration_s)", check=_positive)
    after: str = setting("time", "what starts the push: time (at time_s), or lift_off / touchdown: delay_s after "
                         "contact_link's first such event at or after time_s (a gait phase, whatever the "
                         "controller's timing)", choices=PUSH_STARTS)
    contact_link: str = setting("", "after lift_off / touchdown: the contact link (contacts.links) whose event starts "
                                "the push")
    delay_s: float = setting(0.0, "after lift_off / touchdown: from the event to the push's start (>= hold_s)",
                             minimum=0.0)
    hold_s: float = setting(0.02, "after lift_off / touchdown: an event counts once the old contact state and then "
                            "the new one each held this long (a landing or lifting foot's contact flickers)",
                            minimum=0.0)


#: The key prefix of the pushes, as errors name it.
PUSH_KEY = "nd_sim_bridge.perturbation.push"


@dataclass(frozen=True)
class PerturbationParams(ConfigRecord):
    """``perturbation.*``: external disturbances of the simulated robot."""

    push: Mapping[str, PushParams] = named_groups(PushParams)

    def pushes(self) -> tuple[Push, ...]:
        """The configured pushes in configuration order (unchecked: see :meth:`schedule`)."""
        return tuple(Push(name, push.link, float(push.time_s), float(push.duration_s),
                          (float(push.force_n[0]), float(push.force_n[1]), float(push.force_n[2])),
                          None if push.after == "time" else PushTrigger(push.after, push.contact_link,
                                                                        float(push.delay_s), float(push.hold_s)))
                     for name, push in self.push.items())

    def schedule(self, links: Iterable[str], contact_links: Iterable[str] = ()) -> PushSchedule:
        """The checked schedule (links against ``links``, a trigger's contact link against ``contact_links``;
        overlaps of timed pushes on one link are an error naming the key)."""
        return check_schedule(self.pushes(), links, PUSH_KEY, contact_links)


@dataclass(frozen=True)
class RunParams(ConfigRecord):
    """``run.*``"""

    duration_s: float = setting(0.0, "stop after this much simulated time; 0 = run until stopped", minimum=0.0)
    status_path: str = setting("", "if set, a JSON progress file (sim time, real-time factor) rewritten every "
                               "run.status_period_s")
    status_period_s: float = setting(0.5, "how often the progress file is rewritten (wall time)", minimum=0.01)
    gui: bool = setting(False, "open the PyBullet GUI instead of DIRECT")


@dataclass(frozen=True)
class LockstepParams(ConfigRecord):
    """``lockstep.*``"""

    answer_topic: str = setting("/joint_commands", "topic whose message stamped k lets the bridge step past k")
    answer_type: str = setting("sensor_msgs/JointState", "message type of the answer topic",
                               choices=("sensor_msgs/JointState", "trajectory_msgs/MultiDOFJointTrajectory"))
    resend_period_s: float = setting(0.2, "publish the current state again if unanswered for this long", minimum=0.01)
    timeout_s: float = setting(10.0, "fail the run if a state stays unanswered this long", minimum=0.1)
    startup_timeout_s: float = setting(120.0, "like timeout_s, for the first state (nodes are starting)", minimum=0.1)
    wait_for_recorder: bool = setting(False, "do not publish the first state before the recorder is ready (in "
                                      "realtime too: the recorder is ready once every node of the graph is, so the "
                                      "run starts with the graph)")
    wait_for_graph: bool = setting(False, "without a recorder: do not publish the first state before every node of "
                                   "graph_nodes said on /nd/node_ready that it is ready (in realtime, the clock "
                                   "starts with the graph)")
    recorder_window_steps: int = setting(0, "never run more than this many ticks ahead of the recorder; 0 = off", minimum=0)
    graph_nodes: tuple[str, ...] = setting([""], "the other nodes of the graph (the orchestrator sets them): a "
                                           "lock-step timeout names those missing from the ROS graph, and a command "
                                           "publisher from any other node stops the run")
    max_rejected_commands: int = setting(100, "fail the run after this many rejected commands; 0 = never", minimum=0)


@dataclass(frozen=True)
class RealtimeParams(ConfigRecord):
    """``realtime.*``"""

    rate_factor: float = setting(1.0, "realtime mode: simulated seconds per wall second", minimum=0.01)
    command_timeout_s: float = setting(0.1, "realtime mode: go to the safe state after this long without a command",
                                       minimum=0.001)
    safe_damping_n_m_s: float = setting(5.0, "realtime mode: joint damping applied in the safe state", minimum=0.0)
    max_command_age_s: float = setting(0.5, "realtime mode: ignore a command stamped more than this (sim time) "
                                       "before the current tick: stale, never applied late", minimum=0.0)


@dataclass(frozen=True)
class BridgeConfig(ConfigRecord):
    """The bridge's configuration: the simulated robot and world, the lock-step protocol, the run."""

    NODE = "nd_sim_bridge"

    robot: RobotParams = nested(RobotParams)
    physics: PhysicsParams = nested(PhysicsParams)
    world: WorldParams = nested(WorldParams)
    contacts: ContactsParams = nested(ContactsParams)
    harness: HarnessParams = nested(HarnessParams)
    plant: PlantParams = nested(PlantParams)
    perturbation: PerturbationParams = nested(PerturbationParams)
    run: RunParams = nested(RunParams)
    control_period_steps: int = setting(1, "physics steps per published state / command (the control period)",
                                        name="control.period_steps", minimum=1)
    lockstep: LockstepParams = nested(LockstepParams)
    commands_max_abs_effort_n_m: float = setting(1e4, "reject a command with a larger effort magnitude (N m; N for "
                                                 "a prismatic joint): junk, not a torque the URDF's limit would "
                                                 "merely clamp", name="commands.max_abs_effort_n_m", minimum=0.0)
    graph_check_period_s: float = setting(0.25, "check the publishers of the bridge's topics this often (wall time); "
                                          "0 = never", name="graph.check_period_s", minimum=0.0)
    realtime: RealtimeParams = nested(RealtimeParams)


#: The node's configuration record and its parameter schema (derived from it).
CONFIG = BridgeConfig
PARAMS = BridgeConfig.params()


def names(values: Sequence[str]) -> tuple[str, ...]:
    """The non-empty entries of a name list ([''] = none)."""
    return tuple(v for v in values if v)


def preflight(config: BridgeConfig) -> None:
    """The orchestrator's check before any process starts: names against the URDF, parallel lists,
    the base orientation."""
    urdf = config.robot.urdf
    if not urdf:
        return  # clock only
    urdf_has = urdf_names(resolve_urdf(urdf, "nd_sim_bridge.robot.urdf"), "nd_sim_bridge.robot.urdf")
    for key, values in (("robot.joints", config.robot.joints),
                        ("robot.initial_joint_names", config.robot.initial_joint_names)):
        unknown = [n for n in names(values) if n not in urdf_has.joints]
        if unknown:
            raise ConfigError(f"nd_sim_bridge.{key}", f"joints not in the URDF: {unknown}", known=list(urdf_has.joints))
    initial_state(config, names(config.robot.joints) or urdf_has.joints)
    for link in names(config.contacts.links):
        if link not in urdf_has.links:
            raise ConfigError("nd_sim_bridge.contacts.links", f"link {link!r} is not in the URDF", known=list(urdf_has.links))
    if config.plant.payload_kg > 0.0 and config.plant.payload_link not in urdf_has.links:
        raise ConfigError("nd_sim_bridge.plant.payload_link", f"link {config.plant.payload_link!r} is not in the URDF",
                          known=list(urdf_has.links))
    config.perturbation.schedule(urdf_has.links, names(config.contacts.links))
    if not np.linalg.norm(config.robot.base_orientation_xyzw) > 1e-9:
        raise ConfigError("nd_sim_bridge.robot.base_orientation_xyzw", "a quaternion must not be zero")


def initial_state(config: BridgeConfig, joints: Sequence[str]) -> tuple[dict[str, float], dict[str, float]]:
    """(positions, velocities) by joint name of the simulated ``joints`` at the start:
    the maps ``robot.initial_positions.<joint>`` / ``robot.initial_velocities.<joint>`` (every simulated
    joint), or the lists, paired with ``robot.initial_joint_names`` when that names joints. A list left
    at its default [0.0] gives no entry (every joint starts at rest at 0)."""
    listed = names(config.robot.initial_joint_names)
    state = []
    for given in (config.robot.initial_positions, config.robot.initial_velocities):
        values = dataclasses.replace(given, key=f"nd_sim_bridge.{given.key}")  # errors name the node
        if values.by_joint and listed:
            raise ConfigError(values.key, "is a map keyed by joint name: leave robot.initial_joint_names empty")
        if listed and (given is config.robot.initial_positions or values.values != values.default):
            if len(values.values) != len(listed):
                raise ConfigError(values.key, f"needs one value per robot.initial_joint_names ({len(listed)}), got "
                                  f"{len(values.values)}")
            state.append(dict(zip(listed, values.values, strict=True)))
        elif not values.by_joint and values.values == values.default:
            state.append({})  # at rest at 0
        else:
            state.append(dict(zip(joints, values.for_joints(joints, noun="simulated joint").tolist(), strict=True)))
    return state[0], state[1]
