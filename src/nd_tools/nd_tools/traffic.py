"""Synthetic graph traffic for tests and benchmarks: publishes, tick by tick, the topics of
docs/ARCHITECTURE.md (Topics) with the contract's types and QoS, and deterministic content with known
errors, so recordings, analysis and metrics can be checked without the real nodes.

Tick k (sim time t = k * period_s) publishes: ``/clock``; ``/joint_states`` (q = q_d + joint_offset);
``/nd_trajectory/reference`` (task ``ee`` on a circle of ``radius`` m at 1 rad/s);
``/nd_ik/task_state`` (the reference shifted by ``task_offset_m`` along x); ``/nd_ik/joint_reference``
(q_d_i = 0.1 (i+1) sin t); four std_msgs/Float64 diagnostics (cond(J) = 2 + sin t, residual,
task error, filtered error); ``/joint_commands`` (effort = sin t); every 20th tick ``/nd/markers``.
``/nd_trajectory/support_foot`` (latched String) is published once.

``python -m nd_tools.traffic --ticks N [--rate HZ] [--lockstep WINDOW]`` waits for the recorder's ready
topic (``--wait-ready``), publishes, and prints as JSON the count published per topic and the wall times.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import time
from collections import Counter
from dataclasses import dataclass

import rclpy
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Quaternion, Transform, Twist, Vector3
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, Float64, String
from trajectory_msgs.msg import (
    JointTrajectory,
    JointTrajectoryPoint,
    MultiDOFJointTrajectory,
    MultiDOFJointTrajectoryPoint,
)
from visualization_msgs.msg import Marker, MarkerArray

from nd_common.env import ensure_loopback_discovery
from nd_common.fastdds import use_project_profile
from nd_common.node import NODE_READY_TOPIC
from nd_common.qos import LATCHED_QOS, PUBLISHED_DATA_QOS

DIAGNOSTIC_TOPICS = ("/nd_ik/condition_number", "/nd_ik/mzn_residual", "/nd_ik/task_error",
                     "/nd_control/filtered_error")
TICK_TOPICS = ("/clock", "/joint_states", "/nd_trajectory/reference", "/nd_ik/task_state",
               "/nd_ik/joint_reference", *DIAGNOSTIC_TOPICS, "/joint_commands")
MARKER_TOPIC = "/nd/markers"
SUPPORT_TOPIC = "/nd_trajectory/support_foot"
MARKER_EVERY = 20


@dataclass(frozen=True)
class TrafficSpec:
    """What the synthetic graph publishes; the expected metrics follow from these numbers."""

    joints: int = 3
    period_s: float = 0.001
    radius_m: float = 0.25
    task_offset_m: float = 0.01
    joint_offset_rad: float = 0.002

    @property
    def joint_names(self) -> list[str]:
        return [f"joint{i + 1}" for i in range(self.joints)]

    def desired_joints(self, t: float) -> list[float]:
        return [0.1 * (i + 1) * math.sin(t) for i in range(self.joints)]

    def desired_task(self, t: float) -> tuple[float, float]:
        return self.radius_m * math.cos(t), self.radius_m * math.sin(t)


def _time(t_ns: int) -> Time:
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def _task_msg(stamp: Time, x: float, y: float, vx: float, vy: float) -> MultiDOFJointTrajectory:
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = stamp
    msg.header.frame_id = "base_link"
    msg.joint_names = ["ee"]
    point = MultiDOFJointTrajectoryPoint()
    point.transforms = [Transform(translation=Vector3(x=x, y=y, z=0.0), rotation=Quaternion(w=1.0))]
    point.velocities = [Twist(linear=Vector3(x=vx, y=vy, z=0.0))]
    point.accelerations = [Twist()]
    msg.points = [point]
    return msg


class TrafficNode(Node):
    """Publishes one synthetic lock-step tick per ``publish_tick`` call and counts what it sent."""

    def __init__(self, spec: TrafficSpec = TrafficSpec(), depth: int = 10, **kwargs) -> None:
        super().__init__("nd_traffic", **kwargs)
        self.spec = spec
        self.published: Counter[str] = Counter()
        qos = {topic: PUBLISHED_DATA_QOS for topic in (*TICK_TOPICS, MARKER_TOPIC)}
        if depth != 10:  # a deeper writer history than the contract's, for unpaced bursts
            qos = {topic: QoSProfile(depth=depth, durability=PUBLISHED_DATA_QOS.durability) for topic in qos}
        self._pubs = {topic: self.create_publisher(self._type_of(topic), topic, qos[topic]) for topic in qos}
        self._support = self.create_publisher(String, SUPPORT_TOPIC, LATCHED_QOS)
        self.ready = False
        self.match_wait_s = 0.0
        self.progress_ns = -1
        self.create_subscription(Bool, "/nd_record/ready", self._on_ready, LATCHED_QOS)
        self.create_subscription(Clock, "/nd_record/progress", self._on_progress, LATCHED_QOS)
        # every publisher exists: say so, as the graph's nodes do (the recorder waits for it)
        self._announce = self.create_publisher(String, NODE_READY_TOPIC, LATCHED_QOS)
        self._announce.publish(String(data=self.get_fully_qualified_name()))
        self.published[NODE_READY_TOPIC] += 1

    @staticmethod
    def _type_of(topic: str) -> type:
        if topic == "/clock":
            return Clock
        if topic in ("/joint_states", "/joint_commands"):
            return JointState
        if topic in ("/nd_trajectory/reference", "/nd_ik/task_state"):
            return MultiDOFJointTrajectory
        if topic == "/nd_ik/joint_reference":
            return JointTrajectory
        if topic == MARKER_TOPIC:
            return MarkerArray
        return Float64

    def all_matched(self) -> bool:
        return all(p.get_subscription_count() >= 1 for p in self._pubs.values())

    def _on_ready(self, msg: Bool) -> None:
        self.ready = self.ready or bool(msg.data)

    def _on_progress(self, msg: Clock) -> None:
        self.progress_ns = max(self.progress_ns, msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    def _publish(self, topic: str, msg) -> None:
        self._pubs[topic].publish(msg)
        self.published[topic] += 1

    def publish_support(self, foot: str = "left_foot") -> None:
        self._support.publish(String(data=foot))
        self.published[SUPPORT_TOPIC] += 1

    def tick_stamp_ns(self, k: int) -> int:
        return round(k * self.spec.period_s * 1e9)

    def publish_tick(self, k: int) -> None:
        spec = self.spec
        t_ns = self.tick_stamp_ns(k)
        t = t_ns * 1e-9
        stamp = _time(t_ns)
        self._publish("/clock", Clock(clock=stamp))
        q_d = spec.desired_joints(t)
        state = JointState(name=spec.joint_names, position=[q + spec.joint_offset_rad for q in q_d],
                           velocity=[0.1 * (i + 1) * math.cos(t) for i in range(spec.joints)],
                           effort=[math.sin(t)] * spec.joints)
        state.header.stamp = stamp
        self._publish("/joint_states", state)
        x, y = spec.desired_task(t)
        vx, vy = -spec.radius_m * math.sin(t), spec.radius_m * math.cos(t)
        self._publish("/nd_trajectory/reference", _task_msg(stamp, x, y, vx, vy))
        self._publish("/nd_ik/task_state", _task_msg(stamp, x + spec.task_offset_m, y, vx, vy))
        reference = JointTrajectory(joint_names=spec.joint_names)
        reference.header.stamp = stamp
        reference.points = [JointTrajectoryPoint(positions=q_d, velocities=[0.0] * spec.joints,
                                                 accelerations=[0.0] * spec.joints)]
        self._publish("/nd_ik/joint_reference", reference)
        values = (2.0 + math.sin(t), 1e-6, spec.task_offset_m, abs(math.sin(t)))
        for topic, value in zip(DIAGNOSTIC_TOPICS, values, strict=True):
            self._publish(topic, Float64(data=value))
        if k % MARKER_EVERY == 0:
            markers = MarkerArray()
            for i, (mx, my) in enumerate(((x, y), (x + spec.task_offset_m, y))):
                marker = Marker(ns="ee", id=i, type=Marker.SPHERE, action=Marker.ADD)
                marker.header.stamp = stamp
                marker.header.frame_id = "base_link"
                marker.pose.position = Point(x=mx, y=my, z=0.0)
                marker.pose.orientation.w = 1.0
                marker.scale = Vector3(x=0.03, y=0.03, z=0.03)
                marker.color.a = 1.0
                marker.color.b = 1.0 if i == 0 else 0.0
                marker.color.g = 0.0 if i == 0 else 1.0
                markers.markers.append(marker)
            self._publish(MARKER_TOPIC, markers)
        command = JointState(name=spec.joint_names, effort=[math.sin(t)] * spec.joints)
        command.header.stamp = stamp
        self._publish("/joint_commands", command)


def _spin_until(executor, predicate, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.01)
    return True


@dataclass
class TrafficResult:
    """What one run of the generator published, and how long it took (wall time)."""

    published: dict[str, int]
    loop_wall_s: float  # first tick to last tick
    until_recorded_wall_s: float | None  # first tick to the recorder's progress reaching the last tick


def run_traffic(ticks: int, rate_hz: float = 0.0, lockstep_window: int = 0, wait_ready_s: float = 0.0,
                spec: TrafficSpec = TrafficSpec(), resend_every: int = 0, linger_s: float = 0.5, depth: int = 10,
                final_wait_s: float = 0.0, context=None) -> TrafficResult:
    """Publish ``ticks`` ticks (at ``rate_hz`` if > 0, else as fast as possible; with
    ``lockstep_window`` > 0, never more than that many ticks ahead of the recorder's progress).
    ``resend_every`` > 0 publishes every such tick twice (what a lock-step resend looks like).
    ``final_wait_s`` > 0: after the last tick, wait (that long at most) until the recorder's progress
    reached it. The publishers stay alive ``linger_s`` more so reliable delivery completes."""
    from rclpy.experimental import EventsExecutor

    node = TrafficNode(spec, depth, context=context)
    executor = EventsExecutor(context=context)
    executor.add_node(node)
    try:
        if wait_ready_s > 0:
            if not _spin_until(executor, lambda: node.ready, wait_ready_s):
                raise TimeoutError(f"no recorder ready message within {wait_ready_s} s")
            # The recorder's readers matched our writers; make sure our writers matched them too.
            t0 = time.monotonic()
            if not _spin_until(executor, node.all_matched, wait_ready_s):
                raise TimeoutError(f"publishers not matched within {wait_ready_s} s")
            node.match_wait_s = time.monotonic() - t0
        node.publish_support()
        start = time.perf_counter()
        for k in range(ticks):
            if rate_hz > 0:
                delay = start + k / rate_hz - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            if lockstep_window > 0:
                needed = node.tick_stamp_ns(k - lockstep_window)
                if not _spin_until(executor, lambda n=needed: node.progress_ns >= n, 10.0):
                    raise TimeoutError(f"recorder progress stalled at {node.progress_ns} ns (tick {k})")
            node.publish_tick(k)
            if resend_every > 0 and k % resend_every == 0:
                node.publish_tick(k)
            executor.spin_once(timeout_sec=0.0)
        loop_wall_s = time.perf_counter() - start
        recorded_wall_s = None
        if lockstep_window > 0 or final_wait_s > 0:
            last = node.tick_stamp_ns(ticks - 1)
            if _spin_until(executor, lambda: node.progress_ns >= last, final_wait_s or 10.0):
                recorded_wall_s = time.perf_counter() - start
        end = time.monotonic() + linger_s
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        return TrafficResult(dict(node.published), loop_wall_s, recorded_wall_s)
    finally:
        executor.shutdown()
        node.destroy_node()


class TrafficThread(threading.Thread):
    """run_traffic in a background thread with its own rclpy context."""

    def __init__(self, **kwargs) -> None:
        super().__init__(daemon=True)
        self.kwargs = kwargs
        self.outcome: TrafficResult | None = None
        self.error: BaseException | None = None

    def run(self) -> None:
        context = rclpy.Context()
        rclpy.init(context=context)
        try:
            self.outcome = run_traffic(context=context, **self.kwargs)
        except BaseException as error:  # reported by result()
            self.error = error
        finally:
            rclpy.try_shutdown(context=context)

    def result(self, timeout_s: float = 60.0) -> TrafficResult:
        self.join(timeout_s)
        if self.error is not None:
            raise self.error
        if self.outcome is None:
            raise TimeoutError(f"traffic did not finish within {timeout_s} s")
        return self.outcome


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ticks", type=int, default=1000)
    parser.add_argument("--rate", type=float, default=0.0, help="ticks per second (0: as fast as possible)")
    parser.add_argument("--lockstep", type=int, default=0, metavar="WINDOW",
                        help="stay at most WINDOW ticks ahead of the recorder's progress")
    parser.add_argument("--wait-ready", type=float, default=0.0, metavar="S")
    parser.add_argument("--joints", type=int, default=3)
    parser.add_argument("--resend-every", type=int, default=0)
    parser.add_argument("--depth", type=int, default=10, help="writer history depth (the contract's is 10)")
    parser.add_argument("--final-wait", type=float, default=0.0, metavar="S",
                        help="after the last tick, wait up to S s for the recorder's progress to reach it")
    parser.add_argument("--linger", type=float, default=0.5, help="seconds to keep the publishers after the end")
    args = parser.parse_args(argv)
    ensure_loopback_discovery()
    use_project_profile()
    rclpy.init()
    try:
        result = run_traffic(args.ticks, args.rate, args.lockstep, args.wait_ready, TrafficSpec(joints=args.joints),
                             args.resend_every, args.linger, args.depth, args.final_wait)
    except TimeoutError as error:
        print(f"traffic: {error}", file=sys.stderr)
        return 1
    finally:
        rclpy.try_shutdown()
    print(json.dumps({"published": result.published, "loop_wall_s": result.loop_wall_s,
                      "until_recorded_wall_s": result.until_recorded_wall_s}, sort_keys=True), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
