"""The joint-trajectory (IK) node: task reference in, joint reference out.

Lock-step: stamp k is answered once the task reference k and the measured state k are in. The
first stamp initialises the solver at the measured configuration. Solvers (``solver``):
``clik`` (closed-loop IK, eq. 2.9, with the Jacobian inverse chosen by ``inverse.kind``: the
M-ZNN or a baseline) and ``via_points`` (chapter 5: IK at via points announced by the
trajectory node, joint paths between them by linear interpolation or the APF planner).
Diagnostics: cond(J) at the reference, the M-ZNN residual, the task error ||x_d - f(q_d)||, the
actual task poses from the measured joints, and markers for the visualisation.

Safe start (``approach.*``, ``nd_ik.approach``): when the first task reference is farther than
``approach.start_tolerance_m`` from the measured pose, the node first moves along a minimum-jerk
joint path to the IK solution of that reference within the joint limits, announces on
/nd_ik/approach (latched) when that ends (the trajectory node holds its start until then), and
starts the solver there. Every published joint reference passes the velocity / acceleration
limiter (``limits.*``), counted in the statistics.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
import pinocchio as pin
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from nd_common.errors import ConfigError
from nd_common.extrapolation import constant_acceleration
from nd_common.lockstep import LockstepInputs
from nd_common.msgs import JointIndex, joint_reference_to_msg, joint_state_to_sample, msg_to_task_reference, task_reference_to_msg
from nd_common.node import NdNode, main_for
from nd_common.qos import DATA_QOS, LATCHED_QOS
from nd_common.records import JointReference, JointSample, TaskReference, TaskSample
from nd_common.stamps import from_ns, ns_from_seconds, seconds, to_ns
from nd_ik.approach import Approach, JointLimiter, joint_velocity_limits, per_joint, plan_approach, solve_start
from nd_ik.balance import (
    DcmFeedback,
    DifferencedVelocity,
    TiltStatistics,
    point_in_level_frame,
    tilt_angle_rad,
    tilt_of,
)
from nd_ik.clik import ClikResult, ClikSolver, IkDiagnostics, make_inverse
from nd_ik.config import IkConfig, acceleration_limit, build_tasks, joint_weights
from nd_ik.humanoid import HumanoidTasks
from nd_ik.inverses import WeightedInverse, conditioning
from nd_ik.via_points import ViaPointPlanner
from nd_model.robot_model import Configuration

BASE_POSES_KEPT = 8  # measured base poses kept by stamp, to pair each with the joint state of its tick


class IkNode(NdNode):
    node_name = "nd_ik"

    def __init__(self, **kwargs) -> None:
        super().__init__("nd_ik", IkConfig, **kwargs)
        config: IkConfig = self.config
        self.robot = config.model.load("nd_ik")
        self.humanoid: HumanoidTasks | None = None
        self.switches: list[dict] = []
        self.balance: DcmFeedback | None = None
        config.balance.check(config.task_set)
        if config.task_set == "humanoid":
            self.humanoid = HumanoidTasks(self.robot, config.humanoid_tasks())
            if config.balance.enabled:
                self.balance = DcmFeedback(config.balance.feedback_config())
            self.stack = self.humanoid.stack
            self.base_frame = self.humanoid.base_frame
        else:
            self.base_frame = config.base_frame
            self.robot.frame_id(self.base_frame)
            self.stack = build_tasks(config, self.base_frame)
        self.index = JointIndex(self.robot.joint_names)
        if config.solver == "clik":
            inverse = make_inverse(config.inverse)
            weights = joint_weights(config, self.robot.joint_names)
            if weights is not None:
                inverse = WeightedInverse(inverse, weights)
            self.solver = ClikSolver.from_params(self.robot, self.stack, inverse, config.clik)
        else:
            self.solver = ViaPointPlanner.from_params(self.robot, self.stack, config.via)
        self.inputs = LockstepInputs(["reference", "state"], lambda i: self._answer(i["reference"], i["state"]))
        self.cache = self.inputs.cache
        self.previous: TaskReference | None = None
        self.latest_reference: TaskReference | None = None
        self.last_result: JointReference | None = None
        self.rate_divisor = config.rate_divisor
        self.ticks = 0
        self.solved_ticks = 0
        n = self.robot.n_joints
        self.velocity_limit = joint_velocity_limits(self.robot)
        names = self.robot.joint_names
        self.limiter = JointLimiter(self.velocity_limit * config.limits.velocity_fraction,
                                    per_joint(acceleration_limit(config.limits.acceleration_rad_s2, names), n,
                                              "nd_ik.limits.acceleration_rad_s2"),
                                    enforce=config.limits.enforce)
        self.approach_acceleration = per_joint(acceleration_limit(config.approach.acceleration_rad_s2, names), n,
                                               "nd_ik.approach.acceleration_rad_s2")
        self.approach: Approach | None = None
        self.approach_end_ns: int | None = None  # set on the first tick
        self.approach_ticks = 0
        self.approach_report: dict = {}
        self.published_stamp_ns: int | None = None
        self.approach_pub = self.counted_publisher(Float64, "/nd_ik/approach", LATCHED_QOS)
        self.joint_reference_pub = self.counted_publisher(JointTrajectory, "/nd_ik/joint_reference")
        self.task_state_pub = self.counted_publisher(MultiDOFJointTrajectory, "/nd_ik/task_state")
        self.condition_pub = self.counted_publisher(Float64, "/nd_ik/condition_number")
        self.residual_pub = self.counted_publisher(Float64, "/nd_ik/mzn_residual")
        self.task_error_pub = self.counted_publisher(Float64, "/nd_ik/task_error")
        self.markers_pub = self.counted_publisher(MarkerArray, "/nd/markers")
        self.subscribe(MultiDOFJointTrajectory, "/nd_trajectory/reference", self._on_reference, DATA_QOS,
                       required=True)
        self.subscribe(JointState, "/joint_states", self._on_state, DATA_QOS, required=True)
        self.base_poses: OrderedDict[int, pin.SE3] = OrderedDict()  # by stamp, the latest few
        self.com_rate = DifferencedVelocity()
        self.balance_counts = {"without_base_pose": 0, "stale_base_pose": 0}
        self.support_tilt = TiltStatistics()  # measurement base_pose
        if self.balance is not None and config.balance.measurement == "base_pose":
            self.subscribe(PoseStamped, "/nd_sim/base_pose", self._on_base_pose, DATA_QOS, required=True)
        self.get_logger().info(f"{config.solver} on {self.stack.dim} task rows x {self.robot.n_joints} joints "
                               f"in {self.base_frame}")

    # -- inputs -------------------------------------------------------------------------------
    def _on_reference(self, msg: MultiDOFJointTrajectory) -> None:
        reference = msg_to_task_reference(msg)
        if not self.lockstep:
            self.latest_reference = reference
            return
        self.inputs.offer("reference", reference.stamp_ns, reference)

    def _on_state(self, msg: JointState) -> None:
        state = joint_state_to_sample(msg)
        if not self.lockstep:
            if self.latest_reference is not None:
                self._answer(self.latest_reference, state)
            return
        self.inputs.offer("state", state.stamp_ns, state)

    def _on_base_pose(self, msg: PoseStamped) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        self.base_poses[to_ns(msg.header.stamp)] = pin.XYZQUATToSE3(np.array([p.x, p.y, p.z, q.x, q.y, q.z, q.w]))
        while len(self.base_poses) > BASE_POSES_KEPT:
            self.base_poses.popitem(last=False)

    # -- the step -------------------------------------------------------------------------------
    def _answer(self, reference: TaskReference, state: JointSample) -> None:
        with self.timed():
            self._compute_and_publish(reference, state)

    def _compute_and_publish(self, reference: TaskReference, state: JointSample) -> None:
        self.ticks += 1
        q_measured = self.index.reorder(state.names, state.position)
        qdot_measured = self.index.reorder(state.names, state.velocity)
        t_s = seconds(reference.stamp_ns)
        if self.approach_end_ns is None:
            self._decide_approach(q_measured, reference, t_s)
        if reference.stamp_ns < self.approach_end_ns:
            self.approach_ticks += 1
            self._publish(reference, self._approach_result(reference, t_s),
                          self.stack.measure(self.robot.configuration(q_measured, qdot_measured)))
            return
        if self.last_result is not None and (self.ticks - 1 - self.approach_ticks) % self.rate_divisor:
            self._publish_extrapolated(reference.stamp_ns)
            return
        if reference.frame_id != self.base_frame and self.humanoid is not None:
            self._switch_support(reference, t_s)
        measured = self.stack.measure(self.robot.configuration(q_measured, qdot_measured))
        if self.balance is not None:
            reference = self._balanced(reference, measured["com"], q_measured, state.stamp_ns, t_s)
        if self.previous is None:
            start = self.approach.q1 if self.approach is not None else q_measured
            result = self.solver.start(start, reference, t_s)
        else:
            dt_s = t_s - seconds(self.previous.stamp_ns)
            if dt_s <= 0.0:
                return
            result = self.solver.advance(self.previous, reference, t_s, dt_s)
        self.previous = reference
        self.solved_ticks += 1
        self.last_result = JointReference(reference.stamp_ns, self.robot.joint_names, result.q, result.qdot,
                                          result.qddot)
        self._publish(reference, result, measured)

    def _measured_support(self, q_measured: np.ndarray, stamp_ns: int) -> tuple[Configuration, pin.SE3] | None:
        """The configuration with the base pose of this tick (the latest if it has none yet; counted) and
        the support foot's pose in the world; None before the first base pose."""
        pose = self.base_poses.get(stamp_ns)
        if pose is None:
            if not self.base_poses:
                self.balance_counts["without_base_pose"] += 1
                return None
            self.balance_counts["stale_base_pose"] += 1
            pose = next(reversed(self.base_poses.values()))
        configuration = self.robot.configuration(q_measured, None, pose)
        return configuration, configuration.frame_pose(self.base_frame)

    def _balanced(self, reference: TaskReference, com_from_joints: TaskSample, q_measured: np.ndarray,
                  stamp_ns: int, t_s: float) -> TaskReference:
        """The reference with its COM target corrected by the measured DCM (``nd_ik.balance``); with the
        base pose, the support foot's tilt is measured too (statistics)."""
        assert self.balance is not None
        dt_s = t_s - seconds(self.previous.stamp_ns) if self.previous is not None else 0.0
        engaged = t_s >= self.config.balance.start_s
        if self.config.balance.measurement == "joints":
            measured = com_from_joints
        else:
            support = self._measured_support(q_measured, stamp_ns)
            if support is None:
                return reference
            configuration, foot = support
            measured = self._com_in_level_frame(configuration, foot, dt_s)
            self.support_tilt.add(tilt_angle_rad(tilt_of(foot.rotation)))
        tasks = dict(reference.tasks)
        tasks["com"] = self.balance.correct(tasks["com"], measured, dt_s, engaged=engaged)
        return TaskReference(reference.stamp_ns, reference.frame_id, tasks)

    def _com_in_level_frame(self, configuration: Configuration, foot: pin.SE3, dt_s: float) -> TaskSample:
        """The measured COM in the support foot's level frame, its rate differenced between solves."""
        assert self.balance is not None
        position = point_in_level_frame(configuration.com(), foot.rotation, foot.translation)
        velocity = self.com_rate.update(position, dt_s)
        if velocity is None:  # the first sample on this foot: the filtered rate carries on
            velocity = self.balance.com_velocity_m_s if self.balance.com_velocity_m_s is not None else np.zeros(3)
        return TaskSample("com", position, linear_velocity=velocity)

    # -- the safe start (nd_ik.approach) ------------------------------------------------------------
    def _decide_approach(self, q_measured: np.ndarray, reference: TaskReference, t_s: float) -> None:
        """On the first tick: approach the first reference point if the robot is not already on it."""
        config: IkConfig = self.config
        start_error = float(np.linalg.norm(self.stack.error(self.robot.configuration(q_measured), reference.tasks)))
        self.approach_report = {"enabled": config.approach.enabled, "start_task_error_m": start_error,
                                "needed": start_error > config.approach.start_tolerance_m}
        self.approach_end_ns = reference.stamp_ns
        if config.approach.enabled and self.approach_report["needed"]:
            target = solve_start(self.robot, self.stack, q_measured, reference.tasks)
            velocity = self.velocity_limit * config.approach.velocity_fraction
            self.approach = plan_approach(q_measured, target.q, t_s, velocity, self.approach_acceleration)
            self.approach_end_ns = reference.stamp_ns + ns_from_seconds(self.approach.duration_s)
            self.approach_report.update({
                "duration_s": self.approach.duration_s, "end_s": seconds(self.approach_end_ns),
                "target_task_error_m": target.task_error, "target_converged": target.converged,
                "joint_distance_rad": float(np.max(np.abs(target.q - q_measured))),
                "planned_peak_velocity_over_limit": float(np.max(
                    1.875 * np.abs(target.q - q_measured) / self.approach.duration_s / self.velocity_limit))
                if self.approach.duration_s > 0 else 0.0})
            self.get_logger().info(f"approach: start {start_error * 1e3:.1f} mm off the first reference point; "
                                   f"{self.approach.duration_s:.3f} s to it, then the solver starts")
        self.approach_pub.publish(Float64(data=seconds(self.approach_end_ns)))

    def _approach_result(self, reference: TaskReference, t_s: float) -> ClikResult:
        """The approach path at t_s, with the diagnostics a solver reports."""
        q, qdot, qddot = self.approach.sample(t_s)
        configuration = self.robot.configuration(q)
        condition_number, sigma_min = conditioning(self.stack.jacobian(configuration))
        return ClikResult(q, qdot, qddot, IkDiagnostics(
            condition_number, float(np.linalg.norm(self.stack.error(configuration, reference.tasks))), sigma_min))

    def _limited(self, joint_reference: JointReference) -> JointReference:
        """The joint reference through the velocity / acceleration limiter."""
        previous, self.published_stamp_ns = self.published_stamp_ns, joint_reference.stamp_ns
        dt_s = seconds(joint_reference.stamp_ns - previous) if previous is not None else 0.0
        q, qdot, qddot, changed = self.limiter.limit(joint_reference.position, joint_reference.velocity,
                                                     joint_reference.acceleration, dt_s)
        if not changed:
            return joint_reference
        return JointReference(joint_reference.stamp_ns, joint_reference.names, q, qdot, qddot)

    def _publish(self, reference: TaskReference, result: ClikResult, measured: dict[str, TaskSample]) -> None:
        stamp = from_ns(reference.stamp_ns)
        joint_reference = self._limited(JointReference(reference.stamp_ns, self.robot.joint_names, result.q,
                                                       result.qdot, result.qddot))
        diagnostics = result.diagnostics
        # diagnostics first: the joint reference lets the graph move on to the next tick, and unstamped
        # samples get the time of the latest /clock
        self.cache.start(reference.stamp_ns)
        self.cache.send(self.task_state_pub.publish,
                        task_reference_to_msg(TaskReference(reference.stamp_ns, self.base_frame, measured)))
        self.cache.send(self.condition_pub.publish, Float64(data=float(diagnostics.condition_number)))
        residual = diagnostics.mzn_residual
        self.cache.send(self.residual_pub.publish, Float64(data=0.0 if residual is None else float(residual)))
        self.cache.send(self.task_error_pub.publish, Float64(data=float(diagnostics.task_error)))
        period = self.config.markers_period_ticks
        if period and (self.solved_ticks + self.approach_ticks - 1) % period == 0:
            self.cache.send(self.markers_pub.publish, self._markers(stamp, reference, measured))
        self.cache.send(self.joint_reference_pub.publish, joint_reference_to_msg(joint_reference, self.base_frame))

    def _switch_support(self, reference: TaskReference, t_s: float) -> None:
        """The reference arrives in the other foot's frame: make it the base (support) foot. The previous
        reference (the start of this step's interpolation) and the M-ZNN state are re-expressed through the
        pose of the new support foot in the old one at the joint reference q_d (``HumanoidTasks.switch_support``,
        ``ClikSolver.rebase``), so q_d' does not jump."""
        humanoid = self.humanoid
        if reference.frame_id != humanoid.swing_frame:
            raise ConfigError("nd_ik.humanoid.support_foot", f"reference in frame {reference.frame_id!r}: neither foot",
                              feet=[humanoid.base_frame, humanoid.swing_frame])
        q_d = getattr(self.solver, "q", None)
        configuration = self.robot.configuration(q_d) if q_d is not None else None
        previous = None
        if self.previous is not None:
            previous = humanoid.switch_support(self.previous.tasks, configuration)
        else:
            humanoid.switch_support({"swing_foot": reference.tasks["swing_foot"]}, configuration)
        if self.balance is not None and configuration is not None:
            self.balance.rebase(configuration.relative_pose(humanoid.swing_frame, humanoid.base_frame).rotation)
            self.com_rate.reset()
        report = self.solver.rebase(humanoid.stack) if hasattr(self.solver, "rebase") else {}
        self.stack = humanoid.stack
        self.base_frame = humanoid.base_frame
        if previous is not None:
            self.previous = TaskReference(self.previous.stamp_ns, self.base_frame, previous)
        self.switches.append({"t_s": t_s, "support": self.base_frame, **report})
        self.get_logger().info(f"t = {t_s:.3f} s: support foot {self.base_frame}; "
                               + ", ".join(f"{k} {v:.3g}" for k, v in report.items()))

    def _publish_extrapolated(self, stamp_ns: int) -> None:
        """Between solves: q_d + q_d' h + q_d'' h^2 / 2, q_d' + q_d'' h (h = time since the solve)."""
        last = self.last_result
        position, velocity, acceleration = constant_acceleration(last.position, last.velocity, last.acceleration,
                                                                 seconds(stamp_ns - last.stamp_ns))
        extrapolated = JointReference(stamp_ns, last.names, position, velocity, acceleration)
        self.cache.start(stamp_ns)
        self.cache.send(self.joint_reference_pub.publish,
                        joint_reference_to_msg(self._limited(extrapolated), self.base_frame))

    def _markers(self, stamp, reference: TaskReference, measured) -> MarkerArray:
        """Desired task points as blue cubes, actual ones as green spheres (thesis fig. 8.8)."""
        markers = MarkerArray()
        for i, name in enumerate(self.stack.names):
            for role, sample, shape, rgb in (("desired", reference.tasks[name], Marker.CUBE, (0.1, 0.3, 1.0)),
                                             ("actual", measured[name], Marker.SPHERE, (0.1, 0.9, 0.2))):
                marker = Marker()
                marker.header.stamp = stamp
                marker.header.frame_id = self.base_frame
                marker.ns = f"{name}/{role}"
                marker.id = 2 * i + (role == "actual")
                marker.type = shape
                marker.action = Marker.ADD
                marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = sample.position.tolist()
                marker.pose.orientation.w = 1.0
                marker.scale.x = marker.scale.y = marker.scale.z = 0.05
                marker.color.r, marker.color.g, marker.color.b = rgb
                marker.color.a = 0.8
                markers.markers.append(marker)
        return markers

    def statistics(self) -> dict:
        return {"solver": self.config.solver, "ticks": self.ticks, "solved_ticks": self.solved_ticks,
                "support_switches": self.switches, **self.solver.statistics(),
                "approach": {**self.approach_report, "ticks": self.approach_ticks},
                **({"balance": {**self.balance.statistics(), "measurement": self.config.balance.measurement,
                                **self.balance_counts,
                                **self.support_tilt.statistics()}} if self.balance is not None else {}),
                "limits": {**self.limiter.statistics(), "joints": list(self.robot.joint_names),
                           "velocity_limit_rad_s": self.limiter.velocity_limit.tolist(),
                           "acceleration_limit_rad_s2": self.limiter.acceleration_limit.tolist()}}


NODE_CLASS = IkNode


def main() -> None:
    main_for(IkNode)


if __name__ == "__main__":
    main()
