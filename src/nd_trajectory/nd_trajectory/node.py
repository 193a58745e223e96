"""The trajectory node: the dynamic neural network (or the analytic curves it learned) as a
task reference.

On every /clock stamp the node advances its source to that time and publishes all tasks in one
MultiDOFJointTrajectory (velocities and accelerations are exact: the chain rule through the
networks and the oscillator, or the curves' analytic derivatives). With ``via.per_cycle`` > 0
the message also carries the next via point (chapter-5 planners), computed ahead on a copy of
the source. ``/nd_trajectory/dnn`` carries the oscillator state, the feedback input and the
ideal curve at the current phase, for the thesis's desired-vs-learned figures.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import Marker, MarkerArray

from nd_common.errors import ConfigError
from nd_common.msgs import task_reference_to_msg
from nd_common.node import NdNode, main_for
from nd_common.qos import CLOCK_QOS, DATA_QOS, LATCHED_QOS
from nd_common.records import TaskReference, ViaPoint
from nd_common.stamps import from_ns, seconds, to_ns
from nd_trajectory.config import TrajectoryConfig, check_rate_divisor, output_coordinates
from nd_trajectory.dnn import DnnOutput
from nd_trajectory.rate_divisor import EveryNthTick
from nd_trajectory.sources import AnalyticSource, DnnSource, ReferenceSource
from nd_trajectory.task_pose import pose_sample
from nd_trajectory.walk import Walk


def held_still(output: DnnOutput) -> DnnOutput:
    """The output with zero rates and accelerations (the reference waits at its start)."""
    tasks = {name: (value, np.zeros_like(rate), np.zeros_like(acc)) for name, (value, rate, acc) in output.tasks.items()}
    return dataclasses.replace(output, tasks=tasks)



class TrajectoryNode(NdNode):
    node_name = "nd_trajectory"

    def __init__(self, **kwargs) -> None:
        super().__init__("nd_trajectory", TrajectoryConfig, **kwargs)
        config: TrajectoryConfig = self.config
        self.spec = config.spec()
        self.task_names = tuple(t.name for t in self.spec.tasks)
        self.coordinates = output_coordinates(config, self.spec)
        self.source: ReferenceSource
        if config.source == "dnn":
            cache = Path(config.cache_dir).expanduser()
            self.source = DnnSource.trained(self.spec, cache, self.get_logger(), config.kernel)
            if config.weights_path:
                self.source.dnn.save(config.weights_path)
        else:
            self.source = AnalyticSource(self.spec)
        check_rate_divisor(config)
        if config.rate_divisor > 1:
            self.source = EveryNthTick(self.source, config.rate_divisor)
        self.period_s = 2 * math.pi / self.spec.oscillator.omega_rad_s
        self.via_per_cycle = config.via_per_cycle
        self.last_stamp: int | None = None
        self.reference_msg: MultiDOFJointTrajectory | None = None
        self.diagnostics_msg: Float64MultiArray | None = None
        self._via: ViaPoint | None = None
        self._via_key: tuple[int, float] | None = None
        self.reference_pub = self.counted_publisher(MultiDOFJointTrajectory, "/nd_trajectory/reference")
        self.dnn_pub = self.counted_publisher(Float64MultiArray, "/nd_trajectory/dnn")
        self.walk: Walk | None = None
        if config.walk.enabled:
            if self.spec.gait is None:
                raise ConfigError("nd_trajectory.walk.enabled", "needs gait tasks (task.<name>.curve: gait)")
            frames = {"left": config.walk.left_foot_frame, "right": config.walk.right_foot_frame}
            self.walk = Walk(self.spec.gait, frames, arm_swing=config.walk.arm_swing,
                             confirm_contacts=config.walk.confirm_contacts,
                             touchdown_timeout_s=config.walk.touchdown_timeout_s,
                             reach_down_m_s=config.walk.reach_down_m_s, reach_down_max_m=config.walk.reach_down_max_m,
                             touchdown_wait=config.walk.touchdown_wait)
            self._contacts: list[tuple[int, dict[str, bool]]] = []
            self.subscribe(JointState, "/nd_sim/contacts", self._on_contacts, DATA_QOS)
            self.footsteps_pub = self.counted_publisher(MarkerArray, "/nd_trajectory/footsteps", LATCHED_QOS)
            self.footsteps_pub.publish(self._footstep_markers())
        self.support_pub = None
        if config.support_foot or self.walk is not None:
            self.support_pub = self.counted_publisher(String, "/nd_trajectory/support_foot", LATCHED_QOS)
            self.support_pub.publish(String(data=self.walk.support_frame if self.walk else config.support_foot))
        self.hold_s = config.hold_until_s
        self.approach_known = not config.approach_wait
        self._pending_clock: Clock | None = None
        self._held_until_s = 0.0  # the last stamp published as held
        self._effective_hold_s = self.hold_s
        if config.approach_wait:
            self.subscribe(Float64, "/nd_ik/approach", self._on_approach, LATCHED_QOS)
        self.subscribe(Clock, "/clock", self._on_clock, CLOCK_QOS, required=True)
        self.get_logger().info(f"{config.source} source, tasks {list(self.task_names)}, "
                               f"period {self.period_s:.3f} s, via points per cycle {self.via_per_cycle}, "
                               f"stepped every {config.rate_divisor} tick(s)")

    # -- the step ---------------------------------------------------------------------------------
    def _on_approach(self, msg: Float64) -> None:
        """The IK's approach ends at msg.data (s): hold the start until then (and at least as long as held)."""
        if self.approach_known:
            return
        self.approach_known = True
        self.hold_s = max(self.config.hold_until_s, float(msg.data), self._held_until_s)
        self.get_logger().info(f"holding the start until t = {self.hold_s:.3f} s")
        pending, self._pending_clock = self._pending_clock, None
        if pending is not None:
            self._on_clock(pending)

    def _on_clock(self, msg: Clock) -> None:
        stamp = to_ns(msg.clock)
        if self.last_stamp is not None and stamp <= self.last_stamp:
            if stamp == self.last_stamp and self.lockstep:  # a re-sent state: answer again, do not advance
                self.reference_pub.publish(self.reference_msg)  # (the unstamped diagnostics once: ReplyCache)
            return
        if not self.approach_known and self.last_stamp is not None and self.lockstep:
            self._pending_clock = msg  # tick 1 waits for the IK's word on the approach (deterministic)
            return
        with self.timed():
            # the IK decides on the approach at tick 0, so the first stamp is the start either way
            hold_s = self.hold_s if self.approach_known or self.last_stamp is None else math.inf
            self._effective_hold_s = hold_s
            t_s = seconds(stamp)
            walk = self.walk
            if self.last_stamp is None:
                output = self.source.start(max(0.0, t_s - hold_s))
                self._held = output
                if walk is not None:
                    walk.start(output)
            elif t_s <= hold_s:
                output = self._held
            elif walk is not None:
                advance, switched = walk.decide(t_s, self._contacts_before(stamp))
                if switched:
                    self.support_pub.publish(String(data=walk.support_frame))
                    self.get_logger().info(f"t = {t_s:.3f} s: support {walk.support_frame} (step {walk.machine.state.step})")
                if advance:
                    output = walk.advanced(self.source.advance(min(t_s - hold_s, seconds(stamp - self.last_stamp))))
                else:
                    output = held_still(walk.last_output)
            else:
                output = self.source.advance(min(t_s - hold_s, seconds(stamp - self.last_stamp)))
            if t_s < hold_s:
                output = held_still(output)
                self._held_until_s = t_s
            self.last_stamp = stamp
            if walk is not None:
                self._last_output = output
                reference = TaskReference(stamp, walk.support_frame, walk.samples(output))
            else:
                reference = TaskReference(stamp, self.config.frame_id, self._samples(output), self._via_point(stamp))
            self.reference_msg = task_reference_to_msg(reference)
            self.diagnostics_msg = self._diagnostics(output)
        self.dnn_pub.publish(self.diagnostics_msg)  # first: the reference moves the graph to the next tick
        self.reference_pub.publish(self.reference_msg)

    def _on_contacts(self, msg: JointState) -> None:
        frames = self.walk.frames
        sides = {frame: side for side, frame in frames.items()}
        contacts = {sides[name]: value > 0.5 for name, value in zip(msg.name, msg.position, strict=True) if name in sides}
        self._contacts.append((to_ns(msg.header.stamp), contacts))
        del self._contacts[:-8]

    def _contacts_before(self, stamp_ns: int) -> dict[str, bool] | None:
        """The latest contact state stamped before this tick (lock-step: the previous tick's, which the bridge
        published before it stepped, so the choice does not depend on message timing)."""
        earlier = [c for s, c in self._contacts if s < stamp_ns]
        return earlier[-1] if earlier else None

    def _footstep_markers(self) -> MarkerArray:
        """The planned footsteps (sole centres, world frame): ns footsteps, id = footstep index, text = side."""
        markers = MarkerArray()
        for step in self.walk.gait.footsteps():
            marker = Marker()
            marker.header.frame_id = self.config.walk.world_frame
            marker.header.stamp = from_ns(0)
            marker.ns = "footsteps"
            marker.id = step.index
            marker.type = Marker.CUBE
            marker.action = Marker.ADD
            marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = step.sole_centre.tolist()
            marker.pose.orientation.w = 1.0
            marker.scale.x, marker.scale.y, marker.scale.z = 0.26, 0.13, 0.005
            left = step.side == "left"
            rgba = (0.2, 0.4, 1.0, 0.6) if left else (1.0, 0.3, 0.2, 0.6)
            marker.color.r, marker.color.g, marker.color.b, marker.color.a = rgba
            marker.text = step.side
            marker.frame_locked = True
            markers.markers.append(marker)
        return markers

    def _samples(self, output: DnnOutput) -> dict:
        return {task: pose_sample(task, self.coordinates[task], *output.tasks[task]) for task in self.task_names}

    def _via_point(self, stamp_ns: int) -> ViaPoint | None:
        """The next via point after ``stamp_ns``, computed on a copy of the source run ahead."""
        if not self.via_per_cycle:
            return None
        interval_s = self.period_s / self.via_per_cycle
        t_s = seconds(stamp_ns)
        index = math.floor(t_s / interval_s + 1e-9) + 1
        via_time_ns = round(index * interval_s * 1e9)
        key = (via_time_ns, self._effective_hold_s)
        if self._via is None or self._via_key != key:
            # while held the source waits at its start (its time 0): the via point is hold_s later
            lead_s = seconds(via_time_ns - stamp_ns) if t_s > key[1] else seconds(via_time_ns) - key[1]
            output = copy.deepcopy(self.source).advance(lead_s) if lead_s > 0.0 else self._held
            self._via = ViaPoint(via_time_ns, self._samples(output))
            self._via_key = key
        return self._via

    def _diagnostics(self, output: DnnOutput) -> Float64MultiArray:
        labels = ["x1", "x2", "x3", "phase", "feedback_input", "relay_input"]
        values = [*output.oscillator_state.tolist(), output.phase_rad, output.feedback_input, output.relay_input]
        if self.walk is not None:
            for label, value in self.walk.diagnostics(output).labelled():
                labels.append(label)
                values.append(value)
            return self._array(labels, values)
        for task in self.task_names:
            desired = np.atleast_1d(output.desired[task])
            for coord, value in zip(self.coordinates[task], desired, strict=True):
                labels.append(f"desired.{task}.{coord}")
                values.append(float(value))
        return self._array(labels, values)

    @staticmethod
    def _array(labels: list[str], values: list[float]) -> Float64MultiArray:
        msg = Float64MultiArray(data=[float(v) for v in values])
        msg.layout.dim = [MultiArrayDimension(label=",".join(labels), size=len(values), stride=len(values))]
        return msg

    def statistics(self) -> dict:
        stats = {"source": self.config.source, "period_s": self.period_s, **self.source.statistics()}
        if self.walk is not None:
            stats["walk"] = self.walk.statistics()
        return stats


NODE_CLASS = TrajectoryNode


def main() -> None:
    main_for(TrajectoryNode)


if __name__ == "__main__":
    main()
