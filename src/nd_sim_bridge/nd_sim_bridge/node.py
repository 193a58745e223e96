"""The simulator bridge node: PyBullet in Gazebo's place.

Lock-step (default): publish /clock and the state for stamp k, wait for the command stamped k,
apply it, step, publish k+1. Time stays at 0 until the graph answers the first state; a state
whose answer does not come within ``lockstep.resend_period_s`` is published again (messages
are lost while subscriptions are still matching); no answer within the timeout ends the run
with an error naming the topic and the node that publishes it. Realtime: step on a wall-clock
timer, hold the last valid command, go to a safe state (zero effort plus joint damping) after a
command timeout, and count the ticks whose command did not come in time (deadline misses).

Commands are validated (``commands``): a malformed one is rejected and counted, a well-formed one
stamped for another tick is ignored and counted; neither is ever applied. The bridge also checks the
graph (``graph_check``) every ``graph.check_period_s``: a second publisher of its own topics (a second
graph on the ROS domain) or a publisher of the command topics from outside the graph stops the run
with a message naming it.

Contacts are published on /nd_sim/contacts as sensor_msgs/JointState used as a named array:
``name`` = contact link, ``position`` = 1.0 in contact / 0.0 not, ``velocity`` = slip speed of
the link in the ground plane (m/s), ``effort`` = total normal force (N). With contact links, the
feet's centre of pressure (the measured ZMP, world frame) goes out on /nd_sim/zmp every tick (NaN
when their total normal force is not above ``contacts.threshold_n``). With ``perturbation.push.*``,
each push active at a tick is published on /nd_sim/pushes (``frame_id`` = the link, force in the
world frame), and a zero wrench at the first tick after its end; a push may start at a contact link's
lift-off or touchdown (``after``; nd_sim_bridge.pushes).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from geometry_msgs.msg import PointStamped, PoseStamped, WrenchStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64MultiArray, String
from trajectory_msgs.msg import MultiDOFJointTrajectory

from nd_common.msgs import JointStateBuffer
from nd_common.node import EXIT_FAILURE, EXIT_OK, NODE_READY_READER_QOS, NODE_READY_TOPIC, NdNode, main_for
from nd_common.qos import DATA_QOS, LATCHED_QOS
from nd_common.stamps import from_ns, seconds, to_ns
from nd_model.perturbation import PlantPerturbation, write_perturbed_urdf
from nd_model.robots import resolve_urdf, urdf_names
from nd_sim_bridge.commands import CommandValidator, Rejection
from nd_sim_bridge.config import ANSWER_TYPE_NAMES, BridgeConfig, initial_state
from nd_sim_bridge.config import names as _names
from nd_sim_bridge.graph_check import (
    describe_foreign,
    foreign_command_publishers,
    node_label,
    second_state_publishers,
)
from nd_sim_bridge.lockstep_protocol import LockstepProtocol, LockstepTiming, PollAction, WaitingFor
from nd_sim_bridge.world import FrictionSpec, HarnessSpec, SimWorld, WorldSpec

EXIT_TIMEOUT = 3
EXIT_FOREIGN_PUBLISHER = 4
ARRAY_COMMAND_TOPIC = "/effort_controller/commands"
RECORDER_PROGRESS_TOPIC = "/nd_record/progress"
#: After seeing a foreign publisher, stop stepping but stay visible this many graph checks before exiting.
GRAPH_LINGER_CHECKS = 8
ANSWER_TYPES = dict(zip(ANSWER_TYPE_NAMES, (JointState, MultiDOFJointTrajectory), strict=True))

class SimBridge(NdNode):
    """Owns the PyBullet world; publishes the state and applies validated effort commands."""
    node_name = "nd_sim_bridge"


    def __init__(self, **kwargs) -> None:
        super().__init__("nd_sim_bridge", BridgeConfig, **kwargs)
        config: BridgeConfig = self.config
        self.dt_s = config.physics.time_step_s
        self.period_steps = config.control_period_steps
        self.tick_ns = round(self.dt_s * 1e9) * self.period_steps
        self.world: SimWorld | None = None
        joint_names: tuple[str, ...] = ()
        self._temporary_urdf: Path | None = None
        if config.robot.urdf:
            self.world = SimWorld(self._world_spec())
            joint_names = self.world.joint_names
            if self._temporary_urdf is not None:
                self._temporary_urdf.unlink(missing_ok=True)  # PyBullet has read it
        self.validator = CommandValidator(joint_names, config.commands_max_abs_effort_n_m)
        self.protocol: LockstepProtocol[np.ndarray] = LockstepProtocol(LockstepTiming(
            tick_ns=self.tick_ns, resend_period_s=config.lockstep.resend_period_s,
            timeout_s=config.lockstep.timeout_s, startup_timeout_s=config.lockstep.startup_timeout_s,
            wait_for_recorder=config.lockstep.wait_for_recorder,
            # without a recorder, the graph's nodes give the start signal (none to wait for: start at once)
            wait_for_graph=(config.lockstep.wait_for_graph and not config.lockstep.wait_for_recorder
                            and bool(_names(config.lockstep.graph_nodes))),
            recorder_window_steps=config.lockstep.recorder_window_steps), time.monotonic())
        self.last_command = np.zeros(len(joint_names))
        self.last_command_wall = -np.inf
        self.safe_state_ticks = 0
        self.deadline_misses = 0  # realtime: ticks without a new command since the previous one
        self._command_since_tick = False
        self._commanded_once = False
        self.stale_after_ns = round(config.realtime.max_command_age_s * 1e9)
        self.wall_start = time.monotonic()
        self.physics_wall_s = 0.0
        self.first_step_wall: float | None = None
        self._last_status = 0.0

        self.clock_pub = self.counted_publisher(Clock, "/clock")
        self.state_pub = self.counted_publisher(JointState, "/joint_states")
        self._state_buffer: JointStateBuffer | None = None  # the /joint_states message, re-filled every tick
        self.base_pub = None
        if self.world is not None and not config.robot.fixed_base:
            self.base_pub = self.counted_publisher(PoseStamped, "/nd_sim/base_pose")
        self.contacts_pub = None
        self.zmp_pub = None
        if self.world is not None and self.world.spec.contact_links:
            self.contacts_pub = self.counted_publisher(JointState, "/nd_sim/contacts")
            self.zmp_pub = self.counted_publisher(PointStamped, "/nd_sim/zmp")
        self.pushes_pub = None
        if self.world is not None and self.world.spec.pushes.pushes:
            self.pushes_pub = self.counted_publisher(WrenchStamped, "/nd_sim/pushes")

        answer_type = ANSWER_TYPES[config.lockstep.answer_type]
        self.answer_topic = config.lockstep.answer_topic
        # with graph nodes to answer, the bridge is ready once their answer topic has a publisher
        self.subscribe(answer_type, self.answer_topic, self._on_answer, DATA_QOS,
                       required=bool(_names(config.lockstep.graph_nodes)))
        self.command_topics = [self.answer_topic]
        if self.world is not None:
            self.subscribe(Float64MultiArray, ARRAY_COMMAND_TOPIC, self._on_array_command, DATA_QOS)
            self.command_topics.append(ARRAY_COMMAND_TOPIC)
        # this graph's nodes: only they may publish the command topics ([] = only a second one of a name is foreign)
        others = _names(config.lockstep.graph_nodes)
        self.graph_nodes = [self.get_name(), *others] if others else []
        self._graph_not_ready: set[str] = set()  # wait_for_graph: the graph's nodes not ready yet
        self._refusal: tuple[float, str] | None = None  # (since, message): a foreign publisher was seen
        if config.graph_check_period_s > 0:
            self.create_timer(config.graph_check_period_s, self._check_graph)
        if config.lockstep.wait_for_recorder:
            self.subscribe(Bool, "/nd_record/ready", self._on_recorder_ready, LATCHED_QOS)
        elif self.protocol.timing.wait_for_graph:
            self._graph_not_ready = set(others)
            self.create_subscription(String, NODE_READY_TOPIC, self._on_node_ready, NODE_READY_READER_QOS)
        if config.lockstep.recorder_window_steps > 0:
            # latched: a progress report sent before this subscription matched is not lost
            self.subscribe(Clock, RECORDER_PROGRESS_TOPIC, self._on_recorder_progress, LATCHED_QOS)

        if self.lockstep:
            self.create_timer(min(0.05, config.lockstep.resend_period_s / 2), self._watchdog)
            self._publish_state_if_allowed()
        else:
            period = self.tick_ns * 1e-9 / config.realtime.rate_factor
            self.create_timer(period, self._realtime_tick)
        self.get_logger().info(
            f"{'lock-step' if self.lockstep else 'realtime'} bridge: {len(joint_names)} joints, "
            f"dt {self.dt_s * 1e3:.3g} ms x {self.period_steps} per tick, answer on {self.answer_topic}")

    # -- configuration ----------------------------------------------------------------------
    def _world_spec(self) -> WorldSpec:
        config: BridgeConfig = self.config
        urdf = resolve_urdf(config.robot.urdf, "nd_sim_bridge.robot.urdf")
        urdf_has = urdf_names(urdf, "nd_sim_bridge.robot.urdf")
        initial, initial_velocities = initial_state(config, _names(config.robot.joints) or urdf_has.joints)
        pushes = config.perturbation.schedule(urdf_has.links, _names(config.contacts.links))
        if config.plant.mass_scale != 1.0 or config.plant.payload_kg > 0.0:
            # the simulated plant differs from the URDF the other nodes model (friction: see FrictionSpec)
            perturbation = PlantPerturbation(mass_scale=config.plant.mass_scale, payload_kg=config.plant.payload_kg,
                                             payload_link=config.plant.payload_link, damping_n_m_s=0.0,
                                             friction_n_m=0.0)
            urdf = self._temporary_urdf = write_perturbed_urdf(urdf, perturbation)
            self.get_logger().info(f"plant differs from the model: {perturbation}")
        return WorldSpec(
            urdf_path=str(urdf),
            fixed_base=config.robot.fixed_base,
            time_step_s=self.dt_s,
            gravity_m_s2=tuple(config.physics.gravity_m_s2),
            base_position_m=tuple(config.robot.base_position_m),
            base_orientation_xyzw=tuple(config.robot.base_orientation_xyzw),
            joint_names=_names(config.robot.joints),
            initial_positions=initial,
            initial_velocities=initial_velocities,
            ground_plane=config.world.ground_plane,
            ground_friction=config.world.ground_friction,
            robot_friction=config.world.robot_friction,
            solver_iterations=config.physics.solver_iterations,
            contact_links=_names(config.contacts.links),
            contact_threshold_n=config.contacts.threshold_n,
            report_other_contacts=config.contacts.report_other,
            harness=HarnessSpec(config.harness.enabled, config.harness.lower_start_s,
                                config.harness.lower_duration_s, config.harness.lower_by_m,
                                config.harness.release_time_s, config.harness.max_force_n,
                                config.harness.unload_duration_s),
            friction=FrictionSpec(config.plant.viscous_friction_n_m_s, config.plant.coulomb_friction_n_m),
            pushes=pushes,
            gui=config.run.gui,
        )

    @property
    def tick(self) -> int:
        return self.protocol.tick

    @property
    def stamp_ns(self) -> int:
        return self.protocol.stamp_ns

    # -- publishing -------------------------------------------------------------------------
    def _publish_state(self, resend: bool = False) -> None:
        stamp = from_ns(self.stamp_ns)
        self.clock_pub.publish(Clock(clock=stamp))
        if self.world is not None:
            position, velocity = self.world.joint_positions_velocities()
            if self._state_buffer is None:
                self._state_buffer = JointStateBuffer(self.world.joint_names)
            self.state_pub.publish(self._state_buffer.fill(stamp, position, velocity, self.world.applied_effort))
            if self.base_pub is not None:
                base_position, base_orientation = self.world.base_pose()
                pose = PoseStamped()
                pose.header.stamp = stamp
                pose.header.frame_id = "world"
                p, q = pose.pose.position, pose.pose.orientation
                p.x, p.y, p.z = base_position.tolist()
                q.x, q.y, q.z, q.w = base_orientation.tolist()
                self.base_pub.publish(pose)
            if self.contacts_pub is not None:
                contacts = self.world.contacts()
                msg = JointState()
                msg.header.stamp = stamp
                msg.name = [c.link for c in contacts]
                msg.position = [1.0 if c.in_contact else 0.0 for c in contacts]
                msg.velocity = [c.slip_speed_m_s for c in contacts]
                msg.effort = [c.normal_force_n for c in contacts]
                self.contacts_pub.publish(msg)
            if self.zmp_pub is not None:
                self._publish_zmp(stamp)
            if self.pushes_pub is not None:
                self._publish_pushes(stamp)
        self.protocol.published(time.monotonic(), resend)

    def _publish_zmp(self, stamp) -> None:
        """The feet's centre of pressure (world frame); NaN when they carry no load to speak of."""
        assert self.world is not None and self.zmp_pub is not None
        cop = self.world.center_of_pressure()
        msg = PointStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = "world"
        msg.point.x, msg.point.y, msg.point.z = (cop.tolist() if cop is not None else [float("nan")] * 3)
        self.zmp_pub.publish(msg)

    def _publish_pushes(self, stamp) -> None:
        """Each push acting on the next step (its force, world frame, on ``frame_id`` = its link), and
        a zero wrench for each push that ended since the previous tick."""
        assert self.world is not None and self.pushes_pub is not None
        now = self.world.time_s
        previous = now - self.period_steps * self.dt_s
        ended = self.world.pushes.ending(previous, now) if now > 0 else []
        for link, force in [*((push.link, (0.0, 0.0, 0.0)) for push in ended),
                            *((push.link, push.force_n) for push in self.world.active_pushes())]:
            msg = WrenchStamped()
            msg.header.stamp = stamp
            msg.header.frame_id = link
            msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z = force
            self.pushes_pub.publish(msg)

    def _publish_state_if_allowed(self) -> None:
        if self.protocol.may_publish:
            self._publish_state()

    def finish(self, exit_code: int = EXIT_OK, reason: str = "") -> None:
        self.protocol.halt()
        super().finish(exit_code, reason)

    def _write_status(self, force: bool = False) -> None:
        path = self.config.run.status_path
        now = time.monotonic()
        if not path or (not force and now - self._last_status < self.config.run.status_period_s):
            return
        self._last_status = now
        wall = now - self.wall_start
        payload = {"sim_time_s": seconds(self.stamp_ns), "wall_time_s": wall,
                   "real_time_factor": seconds(self.stamp_ns) / wall if wall > 0 else 0.0,
                   "ticks": self.tick, "resends": self.protocol.resends, "rejected_commands": self.validator.rejected_total,
                   "ignored_commands": self.validator.ignored_total, "accepted_commands": self.validator.accepted}
        tmp = Path(path).with_suffix(".tmp")
        tmp.write_text(json.dumps(payload))
        tmp.replace(path)

    # -- stepping -----------------------------------------------------------------------------
    def _advance(self, efforts: np.ndarray | None) -> None:
        """Apply ``efforts`` for one control period, step the physics, move to the next tick."""
        with self.timed():
            self._step_and_publish(efforts)

    def _step_and_publish(self, efforts: np.ndarray | None) -> None:
        start = time.monotonic()
        if self.first_step_wall is None:
            self.first_step_wall = start
        for _ in range(self.period_steps):
            if self.world is not None:
                self.world.apply_efforts(efforts if efforts is not None else np.zeros(len(self.world.joints)))
                self.world.step()
        self.physics_wall_s += time.monotonic() - start
        self.protocol.stepped()
        self._write_status()
        duration = self.config.run.duration_s
        if duration > 0 and seconds(self.stamp_ns) >= duration - 1e-12:
            self._write_status(force=True)
            self.finish(reason=f"simulated {seconds(self.stamp_ns):.3f} s: done")
            return
        if self.lockstep:
            self._publish_state_if_allowed()

    def _accept(self, efforts: np.ndarray | Rejection) -> np.ndarray | None:
        if isinstance(efforts, Rejection):
            self.get_logger().warning(f"rejected command ({efforts.reason}): {efforts.detail}", throttle_duration_sec=1.0)
            limit = self.config.lockstep.max_rejected_commands
            if limit and self.validator.rejected_total >= limit and not self.finished:
                self.finish(EXIT_FAILURE, f"{self.validator.rejected_total} rejected commands "
                                          f"({self.validator.summary()}) on {', '.join(self.command_topics)}; "
                                          f"{self._describe_command_publishers()}: stopping the run")
            return None
        self.last_command = efforts
        self.last_command_wall = time.monotonic()
        self._command_since_tick = self._commanded_once = True
        return efforts

    def _lockstep_answer(self, stamp_ns: int | None, efforts: np.ndarray | None) -> None:
        """The graph answered the current state (stamp None: an unstamped array command)."""
        if not self.lockstep:
            return
        # a rejected command is never applied: hold the last valid one
        command = self.protocol.answered(efforts if efforts is not None else self.last_command, time.monotonic())
        if command is not None:
            self._advance(command)

    def _on_answer(self, msg) -> None:
        stamp_ns = to_ns(msg.header.stamp)
        self._commanded_once = True  # from now on a tick without a fresh command is a deadline miss
        # lock-step: only the current tick is answered (an older stamp answers a re-sent state again)
        if self.validator.check_stamp(stamp_ns, self.stamp_ns, 0 if self.lockstep else self.stale_after_ns):
            return
        efforts = None
        if isinstance(msg, JointState) and self.world is not None:
            efforts = self._accept(self.validator.from_joint_state(msg.name, msg.effort))
        self._lockstep_answer(stamp_ns, efforts)

    def _on_array_command(self, msg: Float64MultiArray) -> None:
        efforts = self._accept(self.validator.from_array(msg.data))
        if efforts is not None:  # unstamped: only a valid command is an answer (a stamped one proves its tick)
            self._lockstep_answer(None, efforts)

    def _on_recorder_ready(self, msg: Bool) -> None:
        if msg.data and not self.protocol.start_signalled:
            self.get_logger().info("recorder ready: starting")
            self._start()

    def _on_node_ready(self, msg: String) -> None:
        self._graph_not_ready.discard(msg.data.rsplit("/", 1)[-1])
        if not self._graph_not_ready and not self.protocol.start_signalled:
            self.get_logger().info("every node of the graph is ready: starting")
            self._start()

    def _start(self) -> None:
        if self.protocol.start_signal() and self.lockstep:
            self._publish_state()

    def _on_recorder_progress(self, msg: Clock) -> None:
        command = self.protocol.recorder_progressed(to_ns(msg.clock))
        if command is not None:
            self._advance(command)

    # -- the graph ------------------------------------------------------------------------------
    def _publisher_nodes(self, topic: str) -> list[str]:
        return [node_label(i.node_name, i.node_namespace) for i in self.get_publishers_info_by_topic(topic)]

    def _describe_command_publishers(self) -> str:
        foreign = foreign_command_publishers({t: self._publisher_nodes(t) for t in self.command_topics}, self.graph_nodes)
        if foreign:
            return describe_foreign(foreign, self.graph_nodes)
        nodes = sorted({n for t in self.command_topics for n in self._publisher_nodes(t)})
        return f"published by {', '.join(nodes) or 'no node'} (this graph's)"

    def _check_graph(self) -> None:
        """Stop the run if a second graph or a foreign node publishes on the bridge's topics. The bridge
        stops stepping at once but keeps its publishers for GRAPH_LINGER_CHECKS periods, so that the
        other graph (whose discovery of this one may lag) sees the conflict too and refuses as well."""
        if self.finished:
            return
        if self._refusal is not None:
            since, message = self._refusal
            if time.monotonic() - since >= GRAPH_LINGER_CHECKS * self.config.graph_check_period_s:
                self.finish(EXIT_FOREIGN_PUBLISHER, message)
            return
        state_topics = [p.topic for p in (self.clock_pub, self.state_pub, self.base_pub, self.contacts_pub,
                                          self.zmp_pub, self.pushes_pub) if p]
        problem = second_state_publishers({t: self._publisher_nodes(t) for t in state_topics})
        if problem is None:
            foreign = foreign_command_publishers({t: self._publisher_nodes(t) for t in self.command_topics},
                                                 self.graph_nodes)
            problem = describe_foreign(foreign, self.graph_nodes) if foreign else None
        if problem is not None:
            message = (f"{problem}: stopping the run rather than mix them (rejected {self.validator.rejected_total} "
                       f"commands{f' ({self.validator.summary()})' if self.validator.rejected else ''}, ignored "
                       f"{self.validator.ignored_total}, applied none of them)")
            self.get_logger().error(message)
            self._refusal = (time.monotonic(), message)
            self.protocol.halt()

    def _watchdog(self) -> None:
        """Re-send an unanswered state; fail the run when the graph stays silent."""
        poll = self.protocol.poll(time.monotonic())
        if poll.action is PollAction.RESEND:
            self._publish_state(resend=True)
        elif poll.action is PollAction.TIMEOUT:
            if poll.waiting_for is WaitingFor.RECORDER_READY:
                what = "the recorder's ready signal on /nd_record/ready"
            elif poll.waiting_for is WaitingFor.GRAPH_READY:
                what = f"the ready signal on {NODE_READY_TOPIC} of {', '.join(sorted(self._graph_not_ready))}"
            elif poll.waiting_for is WaitingFor.RECORDER_PROGRESS:
                nodes = sorted(set(self._publisher_nodes(RECORDER_PROGRESS_TOPIC)))
                what = f"the recorder's progress on {RECORDER_PROGRESS_TOPIC} from {', '.join(nodes) or 'the recorder'}"
            else:
                nodes = sorted(set(self._publisher_nodes(self.answer_topic)))
                what = f"an answer on {self.answer_topic} from {', '.join(nodes) or 'any node (it has no publisher)'}"
            self.finish(EXIT_TIMEOUT, f"lock-step timeout: waited for {what} for stamp t={seconds(self.stamp_ns):.3f} s "
                                      f"within {poll.timeout_s:.1f} s; {self._graph_report()}")

    def _graph_report(self) -> str:
        """Which nodes a lock-step timeout is waiting for: those of the graph that are not in the ROS graph
        (a node that died or whose host is unreachable leaves it when its DDS participant's lease runs out)
        and the publishers of the answer topic."""
        expected = _names(self.config.lockstep.graph_nodes)
        present = {name for name, _namespace in self.get_node_names_and_namespaces()}
        missing = [name for name in expected if name not in present]
        answering = sorted({info.node_name for info in self.get_publishers_info_by_topic(self.answer_topic)})
        parts = []
        if missing:
            parts.append(f"missing from the ROS graph: {', '.join(missing)}")
        parts.append(f"{self.answer_topic} is published by {', '.join(answering)}" if answering
                     else f"nothing publishes {self.answer_topic}")
        if not missing:
            parts.append("is every node of the graph running and answering?")
        return "; ".join(parts)

    def _realtime_tick(self) -> None:
        if not self.protocol.may_publish:
            return
        fresh = time.monotonic() - self.last_command_wall <= self.config.realtime.command_timeout_s
        if self._commanded_once and not self._command_since_tick:
            self.deadline_misses += 1
        self._command_since_tick = False
        if self.world is not None and not fresh:
            # safe state: no effort, joint damping
            _, velocity = self.world.joint_positions_velocities()
            command = -self.config.realtime.safe_damping_n_m_s * velocity
            self.safe_state_ticks += 1
        else:
            command = self.last_command
        self._advance(command)
        self._publish_state()

    # -- shutdown ---------------------------------------------------------------------------
    def statistics(self) -> dict:
        wall = time.monotonic() - self.wall_start
        stats = {
            "ticks": self.tick, "sim_time_s": seconds(self.stamp_ns), "wall_time_s": wall,
            "real_time_factor": seconds(self.stamp_ns) / wall if wall > 0 else 0.0,
            "physics_wall_s": self.physics_wall_s, "lockstep_wait_wall_s": self.protocol.wait_s,
            "stepping_wall_s": time.monotonic() - self.first_step_wall if self.first_step_wall is not None else 0.0,
            "resends": self.protocol.resends, "rejected_commands": dict(self.validator.rejected),
            "rejected_commands_total": self.validator.rejected_total,
            "ignored_commands": dict(self.validator.ignored), "ignored_commands_total": self.validator.ignored_total,
            "accepted_commands": self.validator.accepted, "safe_state_ticks": self.safe_state_ticks,
            "deadline_misses": self.deadline_misses,
        }
        if self.world is not None:
            stats["saturation_counts"] = dict(zip(self.world.joint_names, self.world.saturation_counts.tolist(),
                                                  strict=True))
            stats["pushes_started"] = [push.name for push in self.world.pushes.windows]
            stats["pushes_not_started"] = self.world.pushes.not_started  # a triggered push whose event never came
        return stats

    def on_shutdown(self) -> None:
        self._write_status(force=True)
        if self.world is not None:
            self.world.close()


NODE_CLASS = SimBridge


def main() -> None:
    main_for(SimBridge)


if __name__ == "__main__":
    main()
