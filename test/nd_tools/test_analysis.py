"""Analysis, metrics and plots from recordings: hand-made bags with known content (rosbags'
serializer, no ROS processes), and the session's recording of synthetic graph traffic."""

import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from nd_tools import analysis, metrics, plots
from nd_tools.bag_writer import BagWriter

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
OFFSET = 1_800_000_000_000_000_000
MS = 1_000_000


def cdr(msg, type_name: str) -> bytes:
    return bytes(STORE.serialize_cdr(msg, type_name))


def header(k_ms: int, frame: str = "base_link"):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=k_ms // 1000, nanosec=(k_ms % 1000) * MS),
                                    frame_id=frame)


def joint_state(k, q):
    return cdr(T["sensor_msgs/msg/JointState"](header=header(k), name=["j1", "j2"], position=np.array(q, dtype=float),
                                               velocity=np.array([0.5 * k, -1.0]), effort=np.array([3.0, -4.0])),
               "sensor_msgs/msg/JointState")


def joint_reference(k, q):
    point = T["trajectory_msgs/msg/JointTrajectoryPoint"](
        positions=np.array(q, dtype=float), velocities=np.zeros(2), accelerations=np.zeros(2), effort=np.array([], dtype=float),
        time_from_start=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0))
    return cdr(T["trajectory_msgs/msg/JointTrajectory"](header=header(k), joint_names=["j1", "j2"], points=[point]),
               "trajectory_msgs/msg/JointTrajectory")


def task_message(k, x, y, yaw=0.0, preview=False):
    q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))

    def point(px):
        return T["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
            transforms=[T["geometry_msgs/msg/Transform"](translation=T["geometry_msgs/msg/Vector3"](x=px, y=y, z=0.0),
                                                         rotation=q)],
            velocities=[], accelerations=[], time_from_start=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0))

    points = [point(x)] + ([point(x + 100.0)] if preview else [])  # a via-point preview must be ignored
    return cdr(T["trajectory_msgs/msg/MultiDOFJointTrajectory"](header=header(k), joint_names=["ee"], points=points),
               "trajectory_msgs/msg/MultiDOFJointTrajectory")


def float64(v):
    return cdr(T["std_msgs/msg/Float64"](data=float(v)), "std_msgs/msg/Float64")


@pytest.fixture
def arm_bag(tmp_path):
    """20 ticks (1 ms): task error 0.03 m along x, joint error (0.01, -0.02) rad, orientation 10 deg;
    ticks 5 and 12 re-sent: stamped messages with other content (the first one counts), the
    unstamped diagnostic with the same bytes (dropped); one extra diagnostic at the last tick."""
    writer = BagWriter(tmp_path / "bag", custom_data={"nd.log_time_offset_ns": str(OFFSET)})
    ch = {topic: writer.add_topic(topic, type_name) for topic, type_name in (
        ("/joint_states", "sensor_msgs/msg/JointState"), ("/nd_ik/joint_reference", "trajectory_msgs/msg/JointTrajectory"),
        ("/nd_trajectory/reference", "trajectory_msgs/msg/MultiDOFJointTrajectory"),
        ("/nd_ik/task_state", "trajectory_msgs/msg/MultiDOFJointTrajectory"),
        ("/nd_ik/condition_number", "std_msgs/msg/Float64"))}
    for k in range(20):
        sends = 2 if k in (5, 12) else 1
        for copy in range(sends):
            junk = 50.0 * copy  # a resend with other content: the first one counts
            q_d = [0.1 * k, 0.2]
            writer.write(ch["/nd_ik/joint_reference"], joint_reference(k, q_d), OFFSET + k * MS)
            writer.write(ch["/joint_states"], joint_state(k, [q_d[0] - 0.01 + junk, q_d[1] + 0.02]), OFFSET + k * MS)
            writer.write(ch["/nd_trajectory/reference"], task_message(k, 0.5 + 0.01 * k, 0.2, preview=True), OFFSET + k * MS)
            writer.write(ch["/nd_ik/task_state"], task_message(k, 0.53 + 0.01 * k + junk, 0.2, yaw=math.radians(10)),
                         OFFSET + k * MS)
            writer.write(ch["/nd_ik/condition_number"], float64(10.0 + k), OFFSET + k * MS)  # cached answer: same bytes
    # a different diagnostic that the next /clock overtook: same log time, other bytes, kept
    writer.write(ch["/nd_ik/condition_number"], float64(99.0), OFFSET + 19 * MS)
    writer.close()
    return tmp_path / "bag"


def test_series_are_deduplicated_and_timed_by_stamp(arm_bag):
    data = analysis.load_run(arm_bag)
    assert data.duplicates == {topic: 2 for topic in ("/joint_states", "/nd_ik/joint_reference", "/nd_trajectory/reference",
                                                      "/nd_ik/task_state", "/nd_ik/condition_number")}
    assert data.joint_states.t.tolist() == pytest.approx([k * 1e-3 for k in range(20)])
    assert data.joint_states.names == ["j1", "j2"]
    assert data.scalar("/nd_ik/condition_number").value.tolist() == [10.0 + k for k in range(20)] + [99.0]
    assert data.task_desired.position[:, 0, 0].tolist() == pytest.approx([0.5 + 0.01 * k for k in range(20)])  # points[0]


def test_metrics_equal_the_errors_put_in(arm_bag):
    result = metrics.compute(arm_bag)
    ee = result["tasks"]["ee"]
    assert ee["position_rms_m"] == pytest.approx(0.03) and ee["position_max_m"] == pytest.approx(0.03)
    assert ee["orientation_rms_deg"] == pytest.approx(10.0) and ee["samples"] == 20
    joints = result["joints"]
    assert joints["tracking_rms_rad"] == pytest.approx({"j1": 0.01, "j2": 0.02})
    assert joints["tracking_rms_rad_all"] == pytest.approx(math.sqrt((0.01**2 + 0.02**2) / 2))
    assert joints["max_abs_velocity_rad_s"] == pytest.approx({"j1": 0.5 * 19, "j2": 1.0})
    assert result["condition_number"]["max"] == 99.0 and result["condition_number"]["median"] == pytest.approx(20.0)
    assert result["effort"]["max_abs_applied_nm"] == {"j1": 3.0, "j2": 4.0}
    assert result["recording"]["duplicates_dropped"]["/joint_states"] == 2
    assert "walking" not in result and result["mzn_residual"] is None


def test_metrics_use_the_nodes_statistics(arm_bag):
    stats = {"nd_sim_bridge": {"real_time_factor": 3.5, "rejected_commands_total": 2,
                               "saturation_counts": {"j1": 4, "j2": 0}, "published": {"/joint_states": 22}},
             "nd_ik": {"published": {"/nd_ik/joint_reference": 25}, "ticks_timed": 25, "compute_ms_mean": 1.5,
                       "compute_ms_p50": 1.25, "compute_ms_p95": 3.0, "compute_ms_max": float("nan")}}
    result = metrics.compute(arm_bag, stats)
    assert result["node_compute_ms_per_tick"] == {"nd_ik": {"mean": 1.5, "p50": 1.25, "p95": 3.0, "max": None, "ticks": 25}}
    assert result["real_time_factor"] == 3.5 and result["rejected_commands"] == 2
    assert result["effort"]["saturation_total"] == 4
    assert result["recording"]["published_minus_recorded"] == {"/nd_ik/joint_reference": 3}
    assert result["recording"]["complete"] is False


def test_walking_metrics(tmp_path):
    writer = BagWriter(tmp_path / "walk")
    pose = writer.add_topic("/nd_sim/base_pose", "geometry_msgs/msg/PoseStamped")
    foot = writer.add_topic("/nd_trajectory/support_foot", "std_msgs/msg/String")
    heights = [0.9] * 10 + [0.3] * 3 + [0.9] * 5 + [0.2] * 2  # two falls
    for k, z in enumerate(heights):
        msg = T["geometry_msgs/msg/PoseStamped"](header=header(k, "world"), pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=0.05 * k, y=0.0, z=z),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
        writer.write(pose, cdr(msg, "geometry_msgs/msg/PoseStamped"), OFFSET + k * MS)
    for k, side in enumerate(["left", "left", "right", "left", "right"]):
        writer.write(foot, cdr(T["std_msgs/msg/String"](data=side), "std_msgs/msg/String"), OFFSET + k * 4 * MS)
    writer.close()
    walking = metrics.compute(tmp_path / "walk")["walking"]
    assert walking["support_switches"] == 3 and walking["steps"] == 3
    assert walking["distance_m"] == pytest.approx(0.05 * 19)
    assert walking["falls"] == 2


def test_stance_metrics_from_base_pose_and_contacts(tmp_path):
    writer = BagWriter(tmp_path / "stand")
    pose = writer.add_topic("/nd_sim/base_pose", "geometry_msgs/msg/PoseStamped")
    contacts = writer.add_topic("/nd_sim/contacts", "sensor_msgs/msg/JointState")
    for k in range(40):  # held at 0.9 m until 10 ms, then sinks 0.1 mm per ms; the right foot slides at 2 mm/s
        z = 0.9 - 1e-4 * max(k - 10, 0)
        msg = T["geometry_msgs/msg/PoseStamped"](header=header(k, "world"), pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=0.0, y=1e-4 * k, z=z),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
        writer.write(pose, cdr(msg, "geometry_msgs/msg/PoseStamped"), OFFSET + k * MS)
        lifted = k in (30, 31, 32)
        state = T["sensor_msgs/msg/JointState"](header=header(k, "world"), name=["l_foot", "r_foot"],
                                                position=np.array([1.0, 0.0 if lifted else 1.0]),
                                                velocity=np.array([0.0, 2e-3]),
                                                effort=np.array([400.0, 0.0 if lifted else 380.0]))
        writer.write(contacts, cdr(state, "sensor_msgs/msg/JointState"), OFFSET + k * MS)
    writer.close()
    stance = metrics.compute(tmp_path / "stand", stance_from_s=0.010)["stance"]
    assert stance["base_height_at_start_m"] == pytest.approx(0.9)
    assert stance["base_height_drift_m"] == pytest.approx(29e-4)
    assert stance["base_horizontal_drift_m"] == pytest.approx(29e-4)
    left, right = stance["feet"]["l_foot"], stance["feet"]["r_foot"]
    assert left["lift_off_samples"] == 0 and left["contact_fraction"] == 1.0 and left["slip_path_m"] == 0.0
    assert right["lift_off_samples"] == 3 and right["contact_fraction"] == pytest.approx(27 / 30)
    assert right["slip_path_m"] == pytest.approx(2e-3 * 0.029) and right["min_normal_force_n"] == 0.0


PROBE_URDF = """<?xml version="1.0"?>
<robot name="probe">
  <link name="body"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="body"/><child link="foot"/><origin xyz="0 0 -0.5"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="foot"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="sole_joint" type="fixed"><parent link="foot"/><child link="sole"/><origin xyz="0 0 -0.3"/></joint>
  <link name="sole"/>
</robot>"""


def test_foot_displacement_in_the_world_from_base_pose_and_joints(tmp_path):
    """The base slides 1 mm per ms along x from 10 ms on and the hinge turns the foot by 0.002 rad per
    ms: its sole (0.3 m below the hinge) moves by the slide plus the swing of the foot."""
    urdf = tmp_path / "probe.urdf"
    urdf.write_text(PROBE_URDF)
    writer = BagWriter(tmp_path / "slide")
    pose = writer.add_topic("/nd_sim/base_pose", "geometry_msgs/msg/PoseStamped")
    states = writer.add_topic("/joint_states", "sensor_msgs/msg/JointState")
    for k in range(31):
        x = 1e-3 * max(k - 10, 0)
        msg = T["geometry_msgs/msg/PoseStamped"](header=header(k, "world"), pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=x, y=0.0, z=1.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
        writer.write(pose, cdr(msg, "geometry_msgs/msg/PoseStamped"), OFFSET + k * MS)
        state = T["sensor_msgs/msg/JointState"](header=header(k), name=["hinge"], position=np.array([0.002 * k]),
                                                velocity=np.zeros(1), effort=np.zeros(1))
        writer.write(states, cdr(state, "sensor_msgs/msg/JointState"), OFFSET + k * MS)
    writer.close()
    data = analysis.load_run(tmp_path / "slide")
    moved = metrics.foot_displacement(data, urdf, ["sole"], from_s=0.010, stride=1)["sole"]
    # largest at 30 ms: base +20 mm; the hinge 0.02 -> 0.06 rad about y moves the sole (0, 0, -0.3) by
    # -0.3 sin(q) in x and 0.3 (1 - cos q) up
    dx = 0.020 - 0.3 * (np.sin(0.06) - np.sin(0.02))
    dz = 0.3 * (np.cos(0.02) - np.cos(0.06))
    assert moved["max_horizontal_m"] == pytest.approx(dx, rel=1e-6)
    assert moved["max_vertical_m"] == pytest.approx(dz, rel=1e-6)
    assert metrics.foot_displacement(data, urdf, [], from_s=0.0) is None


def test_match_times_and_quaternion_angle():
    ia, ib = analysis.match_times(np.array([0.0, 1.0, 2.0, 3.0]), np.array([1.0, 3.0, 4.0]))
    assert ia.tolist() == [1, 3] and ib.tolist() == [0, 1]
    q = np.array([[0.0, 0.0, math.sin(0.25), math.cos(0.25)]])
    assert metrics.quaternion_angle_deg(np.array([[0, 0, 0, 1.0]]), q)[0] == pytest.approx(math.degrees(0.5))
    assert metrics.quaternion_angle_deg(q, -q)[0] == pytest.approx(0.0, abs=1e-6)  # q and -q: the same rotation


def test_plots_draw_what_is_there(arm_bag, tmp_path):
    names = {p.name for p in plots.plot_run(arm_bag, tmp_path / "plots")}
    assert {"task_ee_time.png", "joint_positions.png", "joint_velocities.png", "joint_efforts.png",
            "condition_number.png"} <= names
    assert "com_xyz.png" not in names and "dnn_time.png" not in names
    assert all((tmp_path / "plots" / n).stat().st_size > 1000 for n in names)


def test_dnn_figures_from_labelled_columns(tmp_path):
    writer = BagWriter(tmp_path / "dnn")
    channel = writer.add_topic("/nd_trajectory/dnn", "std_msgs/msg/Float64MultiArray")
    labels = "x1,x2,phase,feedback_input,feedback_learned,desired.ee.x,desired.ee.y,learned.ee.x,learned.ee.y"
    layout = T["std_msgs/msg/MultiArrayLayout"](dim=[T["std_msgs/msg/MultiArrayDimension"](label=labels, size=9, stride=9)],
                                                data_offset=0)
    for k in range(50):
        t = 0.1 * k
        values = [math.sin(t), math.cos(t), t, 0.1, 0.11, math.cos(t), math.sin(t), 1.01 * math.cos(t), math.sin(t)]
        msg = T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.array(values))
        writer.write(channel, cdr(msg, "std_msgs/msg/Float64MultiArray"), OFFSET + k * 100 * MS)
    writer.close()
    data = analysis.load_run(tmp_path / "dnn")
    assert data.dnn.labels[:3] == ["x1", "x2", "phase"] and data.dnn.values.shape == (50, 9)
    names = {p.name for p in plots.plot_run(data, tmp_path / "plots")}
    assert names == {"dnn_time.png", "dnn_plane_ee.png", "dnn_feedback.png", "dnn_signals.png"}


@pytest.mark.ros
def test_metrics_of_the_recorded_synthetic_graph(recorded_run, tmp_path):
    spec = recorded_run.spec
    result = metrics.compute(recorded_run.bag, {"nd_traffic": {"published": recorded_run.published},
                                                "nd_recorder": recorded_run.stats})
    assert result["recording"]["complete"] is True and result["recording"]["lost"] == 0
    assert result["tasks"]["ee"]["position_rms_m"] == pytest.approx(spec.task_offset_m)
    assert result["joints"]["tracking_rms_rad_all"] == pytest.approx(spec.joint_offset_rad)
    t_end = (recorded_run.ticks - 1) * spec.period_s
    assert result["condition_number"]["max"] == pytest.approx(2.0 + math.sin(t_end))
    assert result["sim_duration_s"] == pytest.approx(t_end)
    figures = {p.name for p in plots.plot_run(recorded_run.bag, tmp_path / "plots")}
    assert {"task_ee_time.png", "task_ee_plane.png", "condition_number.png", "diagnostics.png"} <= figures
