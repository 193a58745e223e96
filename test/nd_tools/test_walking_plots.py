"""The walking figures (thesis figs. 8.12-8.15, 8.17-8.21 and the footsteps from above) on a synthetic
walk: a RunData made in the test (no walking code), a toy two-footed robot whose feet slide on
prismatic joints, and a bag with the footsteps' markers for the analysis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from nd_common.rotations import quaternion_from_rpy, rpy_from_quaternion
from nd_tools import analysis, metrics, plots
from nd_tools.analysis import Footstep, JointSeries, PoseSeries, RunData, TaskSeries
from nd_tools.bag_writer import BagWriter

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
DT = 0.02
DURATION = 8.0
SOLE = 0.05  # the sole frame: 5 cm ahead of the foot link (and 8 cm below)


def _foot_links(side: str, y: float) -> str:
    inertial = '<inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    return f"""
  <joint name="{side}_x" type="prismatic"><parent link="pelvis"/><child link="{side}_slider"/>
    <origin xyz="0 {y} 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
  <link name="{side}_slider">{inertial}</link>
  <joint name="{side}_z" type="prismatic"><parent link="{side}_slider"/><child link="{side}_foot"/>
    <origin xyz="0 0 -0.8"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="5"/></joint>
  <link name="{side}_foot">{inertial}</link>
  <joint name="{side}_foot_sole_joint" type="fixed"><parent link="{side}_foot"/><child link="{side}_foot_sole"/>
    <origin xyz="{SOLE} 0 -0.08"/></joint>
  <link name="{side}_foot_sole"/>"""


WALKER_URDF = f"""<?xml version="1.0"?>
<robot name="walker">
  <link name="pelvis"><inertial><mass value="10"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  {_foot_links("l", 0.135)}
  {_foot_links("r", -0.135)}
</robot>"""

# two steps: the left foot swings over [1, 3] s to x = 0.35, the right over [4, 6] s to x = 0.70
SWINGS = {"l": (1.0, 3.0, 0.0, 0.35), "r": (4.0, 6.0, 0.0, 0.70)}


def _sole_track(t: np.ndarray, side: str) -> tuple[np.ndarray, np.ndarray]:
    start, end, x0, x1 = SWINGS[side]
    phase = np.clip((t - start) / (end - start), 0.0, 1.0)
    x = x0 + (x1 - x0) * phase
    z = np.where((t > start) & (t < end), 0.1 * np.sin(np.pi * phase), 0.0)
    return x, z


def _task(t, names, position, frames, rpy_deg_offset=0.0):
    n, k = len(t), len(names)
    quaternion = np.zeros((n, k, 4))
    quaternion[..., :] = quaternion_from_rpy(math.radians(rpy_deg_offset), 0.0, 0.0)
    series = TaskSeries(t, list(names), position, quaternion, np.zeros((n, k, 3)), np.zeros((n, k, 3)), frames[0][1],
                        list(frames))
    return series


def walking_run(tmp_path, hands: bool = True) -> tuple[RunData, tuple]:
    """8 s of a two-step walk: ground truth (base pose, joints, contacts) consistent with the toy
    robot, the reference and task state in the support foot's frame with switches at 3 s and 6 s,
    and four planned footsteps (the second right one planned 2 cm further than it lands)."""
    urdf = tmp_path / "walker.urdf"
    urdf.write_text(WALKER_URDF)
    t = np.round(np.arange(0.0, DURATION + DT / 2, DT), 9)
    base_x = 0.5 * t / DURATION * 0.7
    joint_names = ["l_x", "l_z", "r_x", "r_z"]
    q = np.zeros((len(t), 4))
    contact = np.zeros((len(t), 2))
    for i, side in enumerate(("l", "r")):
        x, z = _sole_track(t, side)
        q[:, 2 * i] = x - SOLE - base_x  # the sole's world x = base x + slider + SOLE
        q[:, 2 * i + 1] = z  # base at 0.88 m: the sole's world z = q_z
        contact[:, i] = (z <= 0.0).astype(float)
    data = RunData(path=tmp_path / "run" / "bag", topics={})
    data.joint_states = JointSeries(t, joint_names, q, np.zeros_like(q), np.zeros_like(q))
    data.base_pose = PoseSeries(t, np.c_[base_x, np.zeros_like(t), np.full_like(t, 0.88)], np.tile([0, 0, 0, 1.0],
                                                                                                   (len(t), 1)))
    data.contacts = JointSeries(t, ["l_foot", "r_foot"], contact, np.zeros_like(contact), np.full_like(contact, 400.0))
    data.support_foot = [(0.0, "r_foot"), (3.0, "l_foot"), (6.0, "r_foot")]
    frames = [(0.0, "r_foot"), (3.0, "l_foot"), (6.0, "r_foot")]
    names = ["com", "torso", "swing_foot"] + (["left_hand", "right_hand"] if hands else [])
    position = np.zeros((len(t), len(names), 3))
    position[:, 0] = np.c_[0.05 * np.sin(t), np.where(t < 3, 0.135, -0.135), np.full_like(t, 0.72)]
    position[:, 2, 0] = 0.1 * t
    desired = _task(t, names, position, frames)
    actual = _task(t, names, position + 0.002, frames, rpy_deg_offset=0.5)
    data.task_desired, data.task_actual = desired, actual
    data.footsteps = [Footstep(0, "left", np.array([0.0, 0.135, 0.0]), np.array([0, 0, 0, 1.0]), size=(0.26, 0.125)),
                      Footstep(1, "right", np.array([0.0, -0.135, 0.0]), np.array([0, 0, 0, 1.0]), size=(0.26, 0.125)),
                      Footstep(2, "left", np.array([0.35, 0.135, 0.0]), np.array([0, 0, 0, 1.0]), size=(0.26, 0.125)),
                      Footstep(3, "right", np.array([0.72, -0.135, 0.0]), np.array([0, 0, 0, 1.0]), size=(0.26, 0.125))]
    return data, (urdf, ("l_foot", "r_foot"))


def test_contact_onsets_ignore_bounces_and_taps():
    t = np.arange(20) * 0.01
    touching = np.array([1, 1, 1, 0, 0, 0, 0, 0, 1, 0, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1], dtype=bool)
    # 0: the first contact; 8-13: a landing with a 10 ms bounce (9); 18: a 10 ms tap at the end is dropped
    assert metrics.contact_onsets(t, touching, min_phase_s=0.02) == [0, 8]
    assert metrics.contact_onsets(t, touching, min_phase_s=0.0) == [0, 8, 10, 18]
    assert metrics.contact_onsets(t, np.zeros(20, dtype=bool)) == []


def test_footprints_are_the_soles_at_touchdown(tmp_path):
    data, foot_model = walking_run(tmp_path)
    prints = metrics.footprints(data, *foot_model)
    assert [(round(p.t, 2), p.link) for p in prints] == [(0.0, "l_foot"), (0.0, "r_foot"), (3.0, "l_foot"),
                                                         (6.0, "r_foot")]
    expected = [(0.0, 0.135), (0.0, -0.135), (0.35, 0.135), (0.70, -0.135)]
    for footprint, (x, y) in zip(prints, expected, strict=True):
        assert footprint.position == pytest.approx([x, y, 0.0], abs=1e-9)
        assert footprint.yaw == pytest.approx(0.0)
    errors = plots.placement_errors(data.footsteps, prints)
    assert errors == pytest.approx([0.0, 0.0, 0.0, 0.02], abs=1e-9)


def test_support_switches_from_the_topic_or_the_reference_frame(tmp_path):
    data, _ = walking_run(tmp_path)
    assert plots.support_switches(data) == [(3.0, "l_foot"), (6.0, "r_foot")]
    data.support_foot = [(0.0, "r_foot")]  # latched once: the frames of the reference tell
    assert plots.support_switches(data) == [(3.0, "l_foot"), (6.0, "r_foot")]
    assert plots.foot_side("l_foot") == "left" and plots.foot_side("RIGHT") == "right"
    assert plots.foot_side("pelvis") == "pelvis"


def test_rpy_matches_the_project_convention():
    rng = np.random.default_rng(3)
    quaternions = rng.normal(size=(20, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    expected = np.degrees([rpy_from_quaternion(q) for q in quaternions])
    assert plots.rpy_deg(quaternions) == pytest.approx(expected, abs=1e-9)


def _capture_figures(monkeypatch) -> dict:
    """plots._save, recording each figure's dashed vertical lines (x, per axis) before it is closed."""
    captured = {}
    save = plots._save

    def spy(fig, out_dir, name, figures):
        captured[name] = [sorted({line.get_xdata()[0] for line in ax.get_lines() if line.get_linestyle() == "--"
                                  and len(set(line.get_xdata())) == 1}) for ax in fig.axes]
        save(fig, out_dir, name, figures)

    monkeypatch.setattr(plots, "_save", spy)
    return captured


def test_walking_figures_with_dashed_switch_lines(tmp_path, monkeypatch):
    data, foot_model = walking_run(tmp_path)
    captured = _capture_figures(monkeypatch)
    figures = []
    (tmp_path / "plots").mkdir()
    plots.plot_walking(data, tmp_path / "plots", figures, foot_model)
    names = [p.stem for p in figures]
    assert names == ["base", "walk_com", "walk_swing_foot_position", "walk_swing_foot_orientation",
                     "walk_torso_orientation", "walk_hands", "walk_footsteps"]
    assert all(p.stat().st_size > 5000 for p in figures)
    for name in names[:-1]:  # every time plot: a dashed line at each switch, in every row
        assert captured[name] and all(lines == [3.0, 6.0] for lines in captured[name]), name
    assert len(captured["walk_com"]) == 3 and len(captured["walk_hands"]) == 2


def test_walking_figures_skip_what_is_missing(tmp_path, monkeypatch):
    data, foot_model = walking_run(tmp_path, hands=False)
    data.task_actual = None
    figures = []
    out = tmp_path / "plots"
    out.mkdir()
    plots.plot_walking(data, out, figures, foot_model)
    assert "walk_hands" not in [p.stem for p in figures] and "walk_com" in [p.stem for p in figures]
    # footsteps alone (no tasks, no ground truth): only the top view
    bare = RunData(path=tmp_path / "bag", topics={}, footsteps=data.footsteps)
    figures = []
    plots.plot_walking(bare, out, figures)
    assert [p.stem for p in figures] == ["walk_footsteps"]
    # a standing run (one support foot, no footsteps): no walking figures
    data.support_foot = [(0.0, "l_foot")]
    data.task_desired.frame_changes = data.task_desired.frame_changes[:1]
    data.footsteps = []
    figures = []
    plots.plot_walking(data, out, figures, foot_model)
    assert [p.stem for p in figures] == ["base"]


def _marker(index: int, side: str, x: float, ns: str = "footsteps", action: int = 0):
    pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=0.1, z=0.0),
                                       orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
    zero = T["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
    return T["visualization_msgs/msg/Marker"](
        header=T["std_msgs/msg/Header"](stamp=zero, frame_id="world"), ns=ns, id=index, type=1, action=action,
        pose=pose, scale=T["geometry_msgs/msg/Vector3"](x=0.26, y=0.12, z=0.01),
        color=T["std_msgs/msg/ColorRGBA"](r=0.0, g=0.0, b=1.0, a=1.0),
        lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False, points=[], colors=[],
        texture_resource="", texture=T["sensor_msgs/msg/CompressedImage"](
            header=T["std_msgs/msg/Header"](stamp=zero, frame_id=""), format="", data=np.zeros(0, np.uint8)),
        uv_coordinates=[], text=side, mesh_resource="",
        mesh_file=T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, np.uint8)),
        mesh_use_embedded_materials=False)


def test_footsteps_and_reference_frames_from_a_bag(tmp_path):
    writer = BagWriter(tmp_path / "bag")
    steps = writer.add_topic("/nd_trajectory/footsteps", "visualization_msgs/msg/MarkerArray")
    reference = writer.add_topic("/nd_trajectory/reference", "trajectory_msgs/msg/MultiDOFJointTrajectory")
    plan = [_marker(0, "left", 0.0), _marker(1, "right", 0.35), _marker(2, "left", 0.7), _marker(5, "x", 9.0, ns="other")]
    replan = [_marker(2, "left", 0.75), _marker(1, "", 0.0, action=2)]  # step 2 moved, step 1 deleted
    for k, markers in enumerate((plan, replan)):
        msg = T["visualization_msgs/msg/MarkerArray"](markers=markers)
        writer.write(steps, bytes(STORE.serialize_cdr(msg, "visualization_msgs/msg/MarkerArray")), (k + 1) * 1_000_000)
    for k, frame in enumerate(("l_foot", "l_foot", "r_foot", "r_foot", "l_foot")):
        stamp = T["builtin_interfaces/msg/Time"](sec=k, nanosec=0)
        point = T["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
            transforms=[T["geometry_msgs/msg/Transform"](translation=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
                                                         rotation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0,
                                                                                                     w=1.0))],
            velocities=[], accelerations=[], time_from_start=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0))
        msg = T["trajectory_msgs/msg/MultiDOFJointTrajectory"](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame),
                                                              joint_names=["com"], points=[point])
        writer.write(reference, bytes(STORE.serialize_cdr(msg, "trajectory_msgs/msg/MultiDOFJointTrajectory")),
                     (k + 1) * 1_000_000_000)
    writer.close()
    data = analysis.load_run(tmp_path / "bag")
    assert [(s.index, s.side, s.position[0]) for s in data.footsteps] == [(0, "left", 0.0), (2, "left", 0.75)]
    assert data.footsteps[0].size == pytest.approx((0.26, 0.12)) and data.footsteps[0].frame_id == "world"
    assert data.task_desired.frame_changes == [(0.0, "l_foot"), (2.0, "r_foot"), (4.0, "l_foot")]
    assert plots.support_switches(data) == [(2.0, "r_foot"), (4.0, "l_foot")]
    only = analysis.load_run(tmp_path / "bag", topics=["/nd_trajectory/footsteps"])
    assert only.task_desired is None and len(only.footsteps) == 2
