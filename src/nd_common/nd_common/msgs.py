"""Conversions between ROS messages and the records of ``nd_common.records``."""

from __future__ import annotations

import array
from collections.abc import Sequence

import numpy as np
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Quaternion, Transform, Twist, Vector3
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import (
    JointTrajectory,
    JointTrajectoryPoint,
    MultiDOFJointTrajectory,
    MultiDOFJointTrajectoryPoint,
)

from nd_common.errors import NdError
from nd_common.records import JointReference, JointSample, TaskReference, TaskSample, ViaPoint
from nd_common.stamps import from_ns, to_ns


class MessageError(NdError):
    """A message does not have the shape the contract promises."""


def float_array(values: np.ndarray) -> array.array:
    """A float64[] field value: the generated message setters take an array('d') as it is, where a
    list is checked element by element in Python (about 3x slower for 28 joints); same values."""
    return array.array("d", np.ascontiguousarray(values, dtype=float).tobytes())


class JointStateBuffer:
    """One JointState re-filled for every tick (the names are set once: their setter checks each
    string). A publish serialises the message, so re-filling it after the publish is safe."""

    def __init__(self, names: Sequence[str]) -> None:
        self.msg = JointState()
        self.msg.name = list(names)

    def fill(self, stamp, position: np.ndarray | None, velocity: np.ndarray | None, effort: np.ndarray) -> JointState:
        """The message with this stamp and these values (None: the field stays empty)."""
        msg = self.msg
        msg.header.stamp = stamp
        if position is not None:
            msg.position = float_array(position)
        if velocity is not None:
            msg.velocity = float_array(velocity)
        msg.effort = float_array(effort)
        return msg


def _v3(values: np.ndarray) -> Vector3:
    return Vector3(x=float(values[0]), y=float(values[1]), z=float(values[2]))


def _a3(vector: Vector3) -> np.ndarray:
    return np.array([vector.x, vector.y, vector.z])


def joint_state_to_sample(msg: JointState) -> JointSample:
    n = len(msg.name)
    if len(msg.position) != n or len(msg.velocity) != n:
        raise MessageError("JointState arrays do not match its names", names=n,
                           position=len(msg.position), velocity=len(msg.velocity))
    effort = np.asarray(msg.effort, dtype=float) if len(msg.effort) == n else np.zeros(n)
    return JointSample(to_ns(msg.header.stamp), tuple(msg.name), np.asarray(msg.position, dtype=float),
                       np.asarray(msg.velocity, dtype=float), effort)


def sample_to_joint_state(sample: JointSample) -> JointState:
    msg = JointState()
    msg.header.stamp = from_ns(sample.stamp_ns)
    msg.name = list(sample.names)
    msg.position = float_array(sample.position)
    msg.velocity = float_array(sample.velocity)
    msg.effort = float_array(sample.effort)
    return msg


def joint_reference_to_msg(ref: JointReference, frame_id: str = "") -> JointTrajectory:
    msg = JointTrajectory()
    msg.header.stamp = from_ns(ref.stamp_ns)
    msg.header.frame_id = frame_id
    msg.joint_names = list(ref.names)
    point = JointTrajectoryPoint()
    point.positions = float_array(ref.position)
    point.velocities = float_array(ref.velocity)
    point.accelerations = float_array(ref.acceleration)
    msg.points = [point]
    return msg


def msg_to_joint_reference(msg: JointTrajectory) -> JointReference:
    if len(msg.points) != 1:
        raise MessageError("joint reference must carry exactly one point", points=len(msg.points))
    point = msg.points[0]
    n = len(msg.joint_names)
    if len(point.positions) != n:
        raise MessageError("joint reference positions do not match joint_names", names=n, positions=len(point.positions))
    velocity = np.asarray(point.velocities, dtype=float) if len(point.velocities) == n else np.zeros(n)
    acceleration = np.asarray(point.accelerations, dtype=float) if len(point.accelerations) == n else np.zeros(n)
    return JointReference(to_ns(msg.header.stamp), tuple(msg.joint_names), np.asarray(point.positions, dtype=float),
                          velocity, acceleration)


def _task_point(tasks: dict[str, TaskSample], time_from_start_ns: int = 0) -> MultiDOFJointTrajectoryPoint:
    point = MultiDOFJointTrajectoryPoint()
    for sample in tasks.values():
        q = sample.quaternion_xyzw
        point.transforms.append(Transform(translation=_v3(sample.position),
                                          rotation=Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))))
        point.velocities.append(Twist(linear=_v3(sample.linear_velocity), angular=_v3(sample.angular_velocity)))
        point.accelerations.append(Twist(linear=_v3(sample.linear_acceleration), angular=_v3(sample.angular_acceleration)))
    point.time_from_start = Duration(sec=time_from_start_ns // 1_000_000_000, nanosec=time_from_start_ns % 1_000_000_000)
    return point


def task_reference_to_msg(ref: TaskReference) -> MultiDOFJointTrajectory:
    """points[0] is the current sample; a second point, when present, is the next via point with
    its time_from_start (an addition to the one-point contract that one-point readers ignore)."""
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = from_ns(ref.stamp_ns)
    msg.header.frame_id = ref.frame_id
    msg.joint_names = list(ref.tasks)
    msg.points = [_task_point(ref.tasks)]
    if ref.via_point is not None:
        msg.points.append(_task_point(ref.via_point.tasks, ref.via_point.time_ns - ref.stamp_ns))
    return msg


def _point_to_tasks(names: Sequence[str], point: MultiDOFJointTrajectoryPoint) -> dict[str, TaskSample]:
    n = len(names)
    if len(point.transforms) != n:
        raise MessageError("task reference transforms do not match joint_names", names=n, transforms=len(point.transforms))
    tasks: dict[str, TaskSample] = {}
    for i, name in enumerate(names):
        tf = point.transforms[i]
        sample = TaskSample(name, _a3(tf.translation),
                            np.array([tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w]))
        if len(point.velocities) == n:
            sample.linear_velocity = _a3(point.velocities[i].linear)
            sample.angular_velocity = _a3(point.velocities[i].angular)
        if len(point.accelerations) == n:
            sample.linear_acceleration = _a3(point.accelerations[i].linear)
            sample.angular_acceleration = _a3(point.accelerations[i].angular)
        tasks[name] = sample
    return tasks


def msg_to_task_reference(msg: MultiDOFJointTrajectory) -> TaskReference:
    if len(msg.points) not in (1, 2):
        raise MessageError("task reference must carry one point (and optionally a via point)", points=len(msg.points))
    stamp = to_ns(msg.header.stamp)
    tasks = _point_to_tasks(msg.joint_names, msg.points[0])
    via = None
    if len(msg.points) == 2:
        ahead = msg.points[1].time_from_start
        via = ViaPoint(stamp + ahead.sec * 1_000_000_000 + ahead.nanosec, _point_to_tasks(msg.joint_names, msg.points[1]))
    return TaskReference(stamp, msg.header.frame_id, tasks, via)


class JointIndex:
    """Maps a message's joint order onto a node's internal order, caching the permutation."""

    def __init__(self, internal_names: Sequence[str]) -> None:
        self.names = tuple(internal_names)
        self._cache: dict[tuple[str, ...], np.ndarray] = {}

    def permutation(self, names: Sequence[str]) -> np.ndarray:
        key = tuple(names)
        perm = self._cache.get(key)
        if perm is None:
            lookup = {name: i for i, name in enumerate(key)}
            missing = [n for n in self.names if n not in lookup]
            if missing:
                raise MessageError("message lacks joints", missing=missing)
            perm = np.array([lookup[n] for n in self.names], dtype=int)
            self._cache[key] = perm
        return perm

    def reorder(self, names: Sequence[str], values: np.ndarray) -> np.ndarray:
        return np.asarray(values, dtype=float)[self.permutation(names)]
