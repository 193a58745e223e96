"""A recording as numpy time series, per topic of docs/ARCHITECTURE.md (Topics) (what metrics and plots use).

Times are simulation seconds: the header stamp for stamped messages; for the unstamped
std_msgs/Float64 diagnostics the recorder's log time minus its offset, i.e. the sim time of the
/clock published last before the diagnostic was (see ``recorder_node``). A node that publishes a
diagnostic after its main output can be overtaken by the next /clock, so such a sample may carry
the time of a later tick: its time is then late by a tick or a few.

Lock-step resends (the bridge re-sends state k when a message is lost, every node re-sends its
stamped answer; its unstamped diagnostics go out once, ``nd_common.lockstep.ReplyCache``) put a
stamp twice on a topic: each stamped series keeps the first message of every stamp, each unstamped
one drops a message whose bytes repeat at the same log time (``duplicates`` counts what was dropped).

Missing topics give ``None`` series; nothing here assumes a particular robot or scenario.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from nd_tools.bag_format import BagError, stamp_ns_from_cdr
from nd_tools.bag_reader import BagMessage, BagReader

TASK_REFERENCE = "/nd_trajectory/reference"
TASK_STATE = "/nd_ik/task_state"
JOINT_REFERENCE = "/nd_ik/joint_reference"
JOINT_STATES = "/joint_states"
JOINT_COMMANDS = "/joint_commands"
BASE_POSE = "/nd_sim/base_pose"
CONTACTS = "/nd_sim/contacts"
ZMP = "/nd_sim/zmp"
PUSHES = "/nd_sim/pushes"
SUPPORT_FOOT = "/nd_trajectory/support_foot"
FOOTSTEPS = "/nd_trajectory/footsteps"
DNN = "/nd_trajectory/dnn"
CONDITION_NUMBER = "/nd_ik/condition_number"
MZN_RESIDUAL = "/nd_ik/mzn_residual"
TASK_ERROR = "/nd_ik/task_error"
FILTERED_ERROR = "/nd_control/filtered_error"
WEIGHT_NORM = "/nd_control/weight_norm"

#: The message type of every graph topic the analysis decodes; a recording that holds one of these
#: topics with another type is refused (BagError) rather than misread.
GRAPH_TYPES = {
    TASK_REFERENCE: "trajectory_msgs/msg/MultiDOFJointTrajectory", TASK_STATE: "trajectory_msgs/msg/MultiDOFJointTrajectory",
    JOINT_REFERENCE: "trajectory_msgs/msg/JointTrajectory", JOINT_STATES: "sensor_msgs/msg/JointState",
    JOINT_COMMANDS: "sensor_msgs/msg/JointState", BASE_POSE: "geometry_msgs/msg/PoseStamped",
    CONTACTS: "sensor_msgs/msg/JointState", ZMP: "geometry_msgs/msg/PointStamped",
    PUSHES: "geometry_msgs/msg/WrenchStamped", SUPPORT_FOOT: "std_msgs/msg/String",
    DNN: "std_msgs/msg/Float64MultiArray",
    **{topic: "std_msgs/msg/Float64" for topic in (CONDITION_NUMBER, MZN_RESIDUAL, TASK_ERROR, FILTERED_ERROR,
                                                   WEIGHT_NORM)},
}


@dataclass
class TaskSeries:
    """Task poses and twists over time: arrays (N, tasks, 3) and (N, tasks, 4) for quaternions (xyzw)."""

    t: np.ndarray
    names: list[str]
    position: np.ndarray
    quaternion: np.ndarray
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray
    frame_id: str = ""  # of the first sample
    frame_changes: list[tuple[float, str]] = field(default_factory=list)  # (time, frame_id): the first, then each change

    def task(self, name: str) -> int:
        return self.names.index(name)


@dataclass
class JointSeries:
    """Named joint vectors over time, (N, joints); ``second``/``third`` are velocity and effort for
    JointState, velocity and acceleration for JointTrajectory."""

    t: np.ndarray
    names: list[str]
    position: np.ndarray
    second: np.ndarray
    third: np.ndarray

    @property
    def velocity(self) -> np.ndarray:
        return self.second

    @property
    def effort(self) -> np.ndarray:
        return self.third

    def reorder(self, names: list[str]) -> JointSeries:
        index = [self.names.index(n) for n in names]
        return JointSeries(self.t, list(names), self.position[:, index], self.second[:, index], self.third[:, index])


@dataclass
class ScalarSeries:
    t: np.ndarray
    value: np.ndarray


@dataclass
class PoseSeries:
    t: np.ndarray
    position: np.ndarray  # (N, 3)
    quaternion: np.ndarray  # (N, 4) xyzw


@dataclass
class PointSeries:
    t: np.ndarray
    position: np.ndarray  # (N, 3); NaN rows: no value at that time (e.g. no COP without load)


@dataclass
class WrenchSeries:
    """Wrenches over time, one row per message (several may share a time: one per frame)."""

    t: np.ndarray
    frames: list[str]  # header.frame_id per row
    force: np.ndarray  # (N, 3)


@dataclass
class LabelledSeries:
    """A Float64MultiArray topic whose layout.dim[0].label names its columns (comma-separated)."""

    t: np.ndarray
    labels: list[str]
    values: np.ndarray  # (N, len(labels))

    def column(self, label: str) -> np.ndarray:
        return self.values[:, self.labels.index(label)]


@dataclass
class Footstep:
    """One planned footstep of ``/nd_trajectory/footsteps`` (a marker of ns ``footsteps``): the
    step index (marker id), the side (the marker's text, ``left``/``right``), the planned sole centre
    and orientation in ``frame_id`` (the world), and the sole's size (marker scale x, y; 0 = unknown)."""

    index: int
    side: str
    position: np.ndarray  # (3,)
    quaternion: np.ndarray  # (4,) xyzw
    frame_id: str = "world"
    size: tuple[float, float] = (0.0, 0.0)


@dataclass
class RunData:
    """Everything the metrics and plots use, from one recording."""

    path: Path
    topics: dict[str, str]
    task_desired: TaskSeries | None = None
    task_actual: TaskSeries | None = None
    joint_reference: JointSeries | None = None
    joint_states: JointSeries | None = None
    joint_commands: JointSeries | None = None
    base_pose: PoseSeries | None = None
    contacts: JointSeries | None = None  # per foot: position = in contact (0/1), velocity = slip m/s, effort = N
    zmp: PointSeries | None = None  # the feet's measured centre of pressure (world)
    pushes: WrenchSeries | None = None  # the scripted pushes (world-frame forces; frame = the pushed link)
    support_foot: list[tuple[float, str]] = field(default_factory=list)
    footsteps: list[Footstep] = field(default_factory=list)  # the latest plan, by step index
    dnn: LabelledSeries | None = None
    scalars: dict[str, ScalarSeries] = field(default_factory=dict)
    duplicates: dict[str, int] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)
    finished_cleanly: bool = True

    def scalar(self, topic: str) -> ScalarSeries | None:
        return self.scalars.get(topic)


class _Dedup:
    """Keeps the first message of each time per topic."""

    def __init__(self) -> None:
        self.seen: dict[str, set[int]] = {}
        self.duplicates: dict[str, int] = {}

    def first(self, topic: str, key_ns: int) -> bool:
        seen = self.seen.setdefault(topic, set())
        if key_ns in seen:
            self.duplicates[topic] = self.duplicates.get(topic, 0) + 1
            return False
        seen.add(key_ns)
        return True


def _task_series(rows: list[tuple[float, Any]]) -> TaskSeries | None:
    rows = [(t, m) for t, m in rows if m.points and m.joint_names]
    if not rows:
        return None
    names = list(rows[0][1].joint_names)
    rows = [(t, m) for t, m in rows if list(m.joint_names) == names and len(m.points[0].transforms) == len(names)]
    n, k = len(rows), len(names)
    pos, quat = np.zeros((n, k, 3)), np.zeros((n, k, 4))
    lin, ang = np.zeros((n, k, 3)), np.zeros((n, k, 3))
    for i, (_, msg) in enumerate(rows):
        point = msg.points[0]  # a second point is a via-point preview: ignored
        for j, tf in enumerate(point.transforms):
            pos[i, j] = (tf.translation.x, tf.translation.y, tf.translation.z)
            quat[i, j] = (tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w)
        if len(point.velocities) == k:
            for j, tw in enumerate(point.velocities):
                lin[i, j] = (tw.linear.x, tw.linear.y, tw.linear.z)
                ang[i, j] = (tw.angular.x, tw.angular.y, tw.angular.z)
    changes: list[tuple[float, str]] = []
    for t, msg in rows:
        if not changes or msg.header.frame_id != changes[-1][1]:
            changes.append((t, msg.header.frame_id))
    return TaskSeries(np.array([t for t, _ in rows]), names, pos, quat, lin, ang, rows[0][1].header.frame_id, changes)


def _vector(values: Any, n: int) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    return array if array.shape == (n,) else np.full(n, np.nan)


def _joint_state_series(rows: list[tuple[float, Any]]) -> JointSeries | None:
    if not rows:
        return None
    names = list(rows[0][1].name)
    rows = [(t, m) for t, m in rows if list(m.name) == names]
    n = len(names)
    return JointSeries(np.array([t for t, _ in rows]), names,
                       np.array([_vector(m.position, n) for _, m in rows]).reshape(len(rows), n),
                       np.array([_vector(m.velocity, n) for _, m in rows]).reshape(len(rows), n),
                       np.array([_vector(m.effort, n) for _, m in rows]).reshape(len(rows), n))


def _joint_trajectory_series(rows: list[tuple[float, Any]]) -> JointSeries | None:
    rows = [(t, m) for t, m in rows if m.points]
    if not rows:
        return None
    names = list(rows[0][1].joint_names)
    rows = [(t, m) for t, m in rows if list(m.joint_names) == names]
    n = len(names)
    points = [m.points[0] for _, m in rows]
    return JointSeries(np.array([t for t, _ in rows]), names,
                       np.array([_vector(p.positions, n) for p in points]).reshape(len(rows), n),
                       np.array([_vector(p.velocities, n) for p in points]).reshape(len(rows), n),
                       np.array([_vector(p.accelerations, n) for p in points]).reshape(len(rows), n))


def _labelled_series(rows: list[tuple[float, Any]]) -> LabelledSeries | None:
    rows = [(t, m) for t, m in rows if m.layout.dim]
    if not rows:
        return None
    labels = [s.strip() for s in rows[0][1].layout.dim[0].label.split(",")]
    rows = [(t, m) for t, m in rows if len(m.data) == len(labels)]
    if not rows:
        return None
    return LabelledSeries(np.array([t for t, _ in rows]), labels, np.array([list(m.data) for _, m in rows]))


_MARKER_ADD, _MARKER_DELETE, _MARKER_DELETEALL = 0, 2, 3
FOOTSTEP_NS = "footsteps"


def _footsteps(rows: list[tuple[float, Any]]) -> list[Footstep]:
    """The plan after every MarkerArray in order: ADD/MODIFY sets a step, DELETE removes it,
    DELETEALL clears the plan (markers of other namespaces are ignored)."""
    plan: dict[int, Footstep] = {}
    for _, array in rows:
        for marker in array.markers:
            if marker.action == _MARKER_DELETEALL:
                plan.clear()
                continue
            if marker.ns != FOOTSTEP_NS:
                continue
            if marker.action == _MARKER_DELETE:
                plan.pop(int(marker.id), None)
                continue
            pose = marker.pose
            plan[int(marker.id)] = Footstep(
                int(marker.id), marker.text.strip().lower(),
                np.array([pose.position.x, pose.position.y, pose.position.z]),
                np.array([pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w]),
                marker.header.frame_id or "world", (float(marker.scale.x), float(marker.scale.y)))
    return [plan[i] for i in sorted(plan)]


class _Decoder:
    """Decodes with rosbags' generated CDR code (about 2x faster than rclpy for the trajectory
    types), Float64 with one struct read; types rosbags does not know fall back to rclpy."""

    def __init__(self, reader: BagReader) -> None:
        from rosbags.typesys import Stores, get_typestore

        self._store = get_typestore(Stores.ROS2_JAZZY)
        self._known = set(self._store.types)
        self._reader = reader

    def __call__(self, message: BagMessage) -> Any:
        from rosbags.serde import SerdeError

        try:
            if message.type == "std_msgs/msg/Float64":
                return _Float64(_DOUBLE[message.data[1] & 1].unpack_from(message.data, 4)[0])
            if message.type in self._known:
                return self._store.deserialize_cdr(message.data, message.type)
        except (SerdeError, struct.error, IndexError) as error:
            raise BagError(f"cannot deserialize message: {error}", topic=message.topic, type=message.type,
                           log_time_ns=message.log_time_ns) from error
        return message.decode()


class _Float64:
    __slots__ = ("data",)

    def __init__(self, data: float) -> None:
        self.data = data


_DOUBLE = {1: struct.Struct("<d"), 0: struct.Struct(">d")}


def load_run(bag: str | Path, topics: Iterable[str] | None = None) -> RunData:
    """Read and decode the graph's topics of a recording (any subset of them may be missing);
    ``topics`` limits the decoding to those (e.g. the joint states and base pose ``nd render`` needs)."""
    reader = BagReader(bag)
    info = reader.info
    for name, topic in info.topics.items():
        expected = GRAPH_TYPES.get(name)
        if expected is not None and topic.type != expected:
            raise BagError(f"topic {name} has type {topic.type}, the graph publishes {expected}", bag=str(bag))
    try:
        offset = int(info.custom_data.get("nd.log_time_offset_ns", "0") or 0)
    except ValueError as error:
        raise BagError("the recording's nd.log_time_offset_ns is not an integer", bag=str(bag)) from error
    stamped = {TASK_REFERENCE, TASK_STATE, JOINT_REFERENCE, JOINT_STATES, JOINT_COMMANDS, BASE_POSE, CONTACTS, ZMP}
    float_topics = {name for name, t in info.topics.items() if t.type == "std_msgs/msg/Float64"}
    wanted = [t for t in info.topics
              if t in stamped or t in float_topics or t in (SUPPORT_FOOT, DNN, FOOTSTEPS, PUSHES)]
    if topics is not None:
        only = set(topics)
        wanted = [t for t in wanted if t in only]
    rows: dict[str, list[tuple[float, Any]]] = {t: [] for t in wanted}
    dedup = _Dedup()
    decode = _Decoder(reader)
    for message in reader.messages(wanted):
        # The stamp decides about a resend before anything is decoded; an unstamped message is a
        # resend only if its bytes repeat at the same log time (see the module docstring).
        if message.topic in stamped:
            key = stamp_ns_from_cdr(message.data)
            first = dedup.first(message.topic, key)
        elif message.topic == PUSHES:  # one message per pushed link and stamp: a resend repeats the bytes
            key = stamp_ns_from_cdr(message.data)
            first = dedup.first(message.topic, hash((key, message.data)))
        else:
            key = message.log_time_ns - offset
            first = dedup.first(message.topic, hash((key, message.data)))
        if first:
            rows[message.topic].append((key * 1e-9, decode(message)))
    for series in rows.values():
        series.sort(key=lambda row: row[0])
    data = RunData(path=Path(bag), topics={n: t.type for n, t in info.topics.items()},
                   counts={n: t.message_count for n, t in info.topics.items()}, duplicates=dedup.duplicates,
                   finished_cleanly=info.finished_cleanly)
    data.task_desired = _task_series(rows.get(TASK_REFERENCE, []))
    data.task_actual = _task_series(rows.get(TASK_STATE, []))
    data.joint_reference = _joint_trajectory_series(rows.get(JOINT_REFERENCE, []))
    data.joint_states = _joint_state_series(rows.get(JOINT_STATES, []))
    data.joint_commands = _joint_state_series(rows.get(JOINT_COMMANDS, []))
    if rows.get(CONTACTS):
        data.contacts = _joint_state_series(rows[CONTACTS])
    if rows.get(BASE_POSE):
        data.base_pose = PoseSeries(np.array([t for t, _ in rows[BASE_POSE]]),
                                    np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z]
                                              for _, m in rows[BASE_POSE]]),
                                    np.array([[m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                                               m.pose.orientation.w] for _, m in rows[BASE_POSE]]))
    if rows.get(ZMP):
        data.zmp = PointSeries(np.array([t for t, _ in rows[ZMP]]),
                               np.array([[m.point.x, m.point.y, m.point.z] for _, m in rows[ZMP]], dtype=float))
    if rows.get(PUSHES):
        data.pushes = WrenchSeries(np.array([t for t, _ in rows[PUSHES]]), [m.header.frame_id for _, m in rows[PUSHES]],
                                   np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z]
                                             for _, m in rows[PUSHES]], dtype=float))
    data.support_foot = [(t, m.data) for t, m in rows.get(SUPPORT_FOOT, [])]
    if FOOTSTEPS in rows and info.topics[FOOTSTEPS].type == "visualization_msgs/msg/MarkerArray":
        data.footsteps = _footsteps(rows[FOOTSTEPS])
    if DNN in rows and info.topics[DNN].type == "std_msgs/msg/Float64MultiArray":
        data.dnn = _labelled_series(rows[DNN])
    for name in sorted(float_topics & set(rows)):
        data.scalars[name] = ScalarSeries(np.array([t for t, _ in rows[name]]),
                                          np.array([m.data for _, m in rows[name]], dtype=float))
    return data


def match_times(t_a: np.ndarray, t_b: np.ndarray, tolerance_s: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Indices (ia, ib) of the samples of two sorted time axes that share a time (within tolerance)."""
    if len(t_a) == 0 or len(t_b) == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    ib = np.clip(np.searchsorted(t_b, t_a), 0, len(t_b) - 1)
    left = np.clip(ib - 1, 0, len(t_b) - 1)
    closer = np.abs(t_b[left] - t_a) < np.abs(t_b[ib] - t_a)
    ib = np.where(closer, left, ib)
    ok = np.abs(t_b[ib] - t_a) <= tolerance_s
    return np.nonzero(ok)[0], ib[ok]
