"""``nd render``: frame scheduling, the filmstrip's composition, and the robot drawn from recordings
(the committed three-link fixture, a bare copy of it, a bag without joint states, a floating base)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from rosbags.typesys import Stores, get_typestore

from nd_model.robots.atlas import ATLAS_URDF
from nd_tools import render
from nd_tools.analysis import JointSeries, PoseSeries, RunData
from nd_tools.bag_writer import BagWriter
from nd_tools.run_folder import RobotDescription, robot_description, run_folder

FIXTURE = Path(__file__).resolve().parents[1] / "data" / "three_link_neuro"
STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
SMALL = {"width": 160, "height": 120}


# -- scheduling ---------------------------------------------------------------------------------
def test_frame_times_include_the_end_on_the_grid():
    assert render.frame_times(0.0, 1.0, 0.25).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    # stamps of a 6 s run end at 5.999 s: its frame at 6 s still counts (within 5 % of a step)
    assert render.frame_times(0.0, 5.999, 2.0).tolist() == [0.0, 2.0, 4.0, 6.0]
    assert render.frame_times(0.0, 5.8, 2.0).tolist() == [0.0, 2.0, 4.0]
    assert render.frame_times(1.0, 0.5, 0.1).size == 0
    with pytest.raises(render.RenderError):
        render.frame_times(0.0, 1.0, 0.0)


def test_filmstrip_times_use_a_round_step_and_every_s():
    assert render.nice_step(230.0, 12) == 25.0  # 230 / 11 = 20.9 -> 25
    assert render.nice_step(0.399, 8) == pytest.approx(0.06)  # 0.057 -> 0.06
    assert render.nice_step(29.5, 12) == 3.0  # 2.68 -> 3: 0, 3 ... 27 s
    assert render.nice_step(10.0, 11) == 1.0
    times = render.filmstrip_times(0.0, 230.0, 12)
    assert times.tolist() == [25.0 * k for k in range(10)] and len(times) <= 12
    assert render.filmstrip_times(2.0, 10.0, every_s=4.0).tolist() == [2.0, 6.0, 10.0]
    with pytest.raises(render.RenderError, match="at most"):
        render.filmstrip_times(0.0, 100.0, every_s=0.5)


def test_video_times_follow_fps_and_speed():
    assert len(render.video_times(0.0, 10.0, 12.0)) == 121  # real time: 12 frames per sim second
    assert len(render.video_times(0.0, 10.0, 12.0, speed=4.0)) == 31  # 4x: 3 frames per sim second
    with pytest.raises(render.RenderError):
        render.video_times(0.0, 1.0, 0.0)


def test_hold_indices_take_the_latest_sample_at_or_before():
    t = np.array([0.0, 0.1, 0.2, 0.3])
    assert render.hold_indices(t, np.array([-1.0, 0.0, 0.05, 0.1, 0.29, 5.0])).tolist() == [0, 0, 0, 1, 2, 3]


def test_time_labels_tell_frames_apart():
    assert render.decimals(5.0) == 0 and render.decimals(2.5) == 1 and render.decimals(0.05) == 2
    assert render.time_label(12.0, 5.0) == "t = 12 s" and render.time_label(0.15, 0.05) == "t = 0.15 s"


# -- composition --------------------------------------------------------------------------------
def test_filmstrip_grid_sizes_and_labels():
    frames = [np.full((30, 40, 3), 40 * k, np.uint8) for k in range(5)]
    labels = [f"t = {k} s" for k in range(5)]
    one_row = render.compose_filmstrip(frames, labels, gap=2)
    assert one_row.shape == (30, 5 * 40 + 4 * 2, 3)
    grid = render.compose_filmstrip(frames, labels, columns=2, gap=3)
    assert grid.shape == (3 * 30 + 2 * 3, 2 * 40 + 3, 3)
    # the gaps and the empty last cell are white; each tile keeps its frame away from the label
    assert (grid[30:33] == 255).all() and (grid[2 * 33:, 43:] == 255).all()
    assert (grid[29, 39] == 0).all() and (grid[29, 43 + 39] == 40).all()
    # the label: a white box with dark text in the tile's corner
    corner = grid[:8, :20]
    assert (corner == 255).any() and (corner < 100).any()
    assert render.compose_filmstrip(frames * 3, labels * 3).shape[1] == 4 * 40 + 3 * 4  # > 6 frames: 4 columns
    with pytest.raises(render.RenderError):
        render.compose_filmstrip(frames, labels[:2])
    with pytest.raises(render.RenderError):
        render.compose_filmstrip([frames[0], np.zeros((10, 10, 3), np.uint8)], labels[:2])


def test_the_command_defaults_are_the_renderers():
    from nd_tools.commands import render as command

    ours = (command.DEFAULT_FPS, command.DEFAULT_SIZE, command.DEFAULT_FILMSTRIP_FRAMES, command.DEFAULT_YAW_DEG)
    assert ours == (render.DEFAULT_FPS, render.DEFAULT_SIZE, render.DEFAULT_FILMSTRIP_FRAMES, render.Camera.yaw_deg)


def test_options_reject_odd_sizes_and_unknown_formats():
    with pytest.raises(render.RenderError, match="even"):
        render.RenderOptions(width=161)
    with pytest.raises(render.RenderError):
        render.RenderOptions(video="avi")
    with pytest.raises(render.RenderError):
        render.Camera(mode="orbit")


# -- the run folder ------------------------------------------------------------------------------
def test_the_fixture_run_folder_names_the_arm():
    assert run_folder(FIXTURE / "bag") == FIXTURE
    assert run_folder(FIXTURE / "bag" / "bag_0.mcap") == FIXTURE
    robot = robot_description(FIXTURE / "bag")
    assert robot.urdf.name == "three_link.urdf" and robot.fixed_base and not robot.ground_plane
    assert set(robot.initial_positions) == {"joint1", "joint2", "joint3"}
    assert robot.foot_model is None


# -- rendering recordings ------------------------------------------------------------------------
def _video_frames(path: Path) -> list[np.ndarray]:
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    return [np.frombuffer(f, np.uint8).reshape(height, width, 3) for f in reader]


def test_render_the_arm_fixture_into_a_filmstrip_and_an_mp4(tmp_path):
    """0.4 s of three_link_neuro: 5 filmstrip frames 0.1 s apart, a 25 fps real-time video (11 frames, 0 ... 0.4 s);
    the arm moves, so the frames differ."""
    options = render.RenderOptions(fps=25.0, filmstrip_frames=5, **SMALL)
    result = render.render(FIXTURE / "bag", tmp_path, options)
    assert result.filmstrip == tmp_path / "filmstrip.png" and result.video == tmp_path / "video.mp4"
    assert result.filmstrip_times_s == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    strip = np.asarray(Image.open(result.filmstrip).convert("RGB"))
    assert strip.shape == (120, 5 * 160 + 4 * 4, 3)
    tiles = [strip[:, k * 164:k * 164 + 160].astype(int) for k in range(5)]
    below_label = slice(20, None)
    assert np.abs(tiles[0][below_label] - tiles[-1][below_label]).max() > 100  # the arm moved
    assert result.video_frames == 11
    frames = _video_frames(result.video)
    assert len(frames) == 11 and frames[0].shape == (120, 160, 3)
    assert np.abs(frames[0][20:].astype(int) - frames[-1][20:].astype(int)).mean() > 0.5
    assert result.render_ms_per_frame > 0 and result.as_dict()["video"] == str(result.video)


def test_render_a_gif_and_a_bare_mcap_with_a_given_robot(tmp_path):
    bare = tmp_path / "loose" / "run.mcap"
    bare.parent.mkdir()
    shutil.copy(FIXTURE / "bag" / "bag_0.mcap", bare)
    options = render.RenderOptions(fps=10.0, video="gif", filmstrip=False, **SMALL)
    with pytest.raises(render.RenderError, match="no robot description"):
        render.render(bare, tmp_path / "out", options)
    robot = RobotDescription(urdf=robot_description(FIXTURE / "bag").urdf, fixed_base=True)
    result = render.render(bare, tmp_path / "out", options, robot=robot)
    assert result.filmstrip is None and result.video == tmp_path / "out" / "video.gif"
    gif = Image.open(result.video)
    assert gif.n_frames == 5 and gif.size == (160, 120)


def test_a_bag_without_joint_states_is_a_clear_error(tmp_path):
    writer = BagWriter(tmp_path / "run" / "bag")
    channel = writer.add_topic("/nd_ik/condition_number", "std_msgs/msg/Float64")
    writer.write(channel, bytes(STORE.serialize_cdr(T["std_msgs/msg/Float64"](data=1.0), "std_msgs/msg/Float64")),
                 1_000_000)
    writer.close()
    with pytest.raises(render.RenderError, match="no /joint_states") as error:
        render.render(tmp_path / "run" / "bag", tmp_path / "out")
    assert "/nd_ik/condition_number" in str(error.value)
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "render", str(tmp_path / "run" / "bag")],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 1 and "nd render: the bag has no /joint_states" in result.stderr


def test_a_floating_base_is_placed_at_the_recorded_pose_and_followed(tmp_path):
    """Atlas at the recorded base pose: a fixed camera sees it move 1 m along x, the following camera
    keeps it where it was (only the ground moves under it)."""
    robot = RobotDescription(urdf=ATLAS_URDF, fixed_base=False, ground_plane=True,
                             contact_links=("l_foot", "r_foot"))
    t = np.array([0.0, 1.0])
    data = RunData(path=tmp_path / "bag", topics={})
    data.joint_states = JointSeries(t, ["l_leg_kny"], np.array([[0.3], [0.3]]), np.zeros((2, 1)), np.zeros((2, 1)))
    data.base_pose = PoseSeries(t, np.array([[0.0, 0.0, 0.9], [1.0, 0.0, 0.9]]), np.array([[0, 0, 0, 1.0]] * 2))
    scene = render.Scene(robot, 160, 120)
    try:
        poses = render.Poses.from_run(data)
        scene.pose(*poses.at(1.0))
        low, high = scene.bounds()
        assert 0.7 < 0.5 * (low[0] + high[0]) < 1.3 and high[2] > 1.5  # standing, 1 m forward
        follow = render.plan_framing(scene, poses, render.Camera("follow"), t)
        fixed = render.plan_framing(scene, poses, render.Camera("fixed"), t)
        assert follow.target_at(poses.at(1.0)[1])[0] - follow.target_at(poses.at(0.0)[1])[0] == pytest.approx(1.0)
        assert fixed.target_at(poses.at(1.0)[1]).tolist() == fixed.target_at(poses.at(0.0)[1]).tolist()
        assert fixed.distance > follow.distance  # fixed frames the whole motion
    finally:
        scene.close()
    result = render.render(data, tmp_path / "out", render.RenderOptions(video="none", every_s=1.0, **SMALL,
                                                                        camera=render.Camera("fixed")), robot=robot)
    strip = np.asarray(Image.open(result.filmstrip).convert("RGB")).astype(int)
    assert strip.shape == (120, 2 * 160 + 4, 3)
    assert np.abs(strip[20:, :160] - strip[20:, 164:]).max() > 100
