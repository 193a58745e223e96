"""Recorded runs end to end: the bag is complete (recorded count == published count, 0 lost) and
readable by both independent readers, for a robot-less DNN scenario and a full graph."""

import json
import os
import subprocess
import sys

import pytest

from nd_common.testing import scaled

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def recorded_run(tmp_path, scenario: str, duration: str | None, *extra: str) -> tuple[dict, object]:
    """``duration`` None: the scenario's own (a walk's follows its pace and step count)."""
    out = tmp_path / scenario
    timing = [] if duration is None else ["--duration", duration]
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "run", scenario, *timing, "-o", str(out),
                             "-q", *extra], capture_output=True, text=True, timeout=scaled(600))
    assert result.returncode == 0, result.stdout + result.stderr
    return json.loads((out / "metrics.json").read_text()), out


@pytest.mark.parametrize("scenario, duration, topics", [
    ("dnn_circle", "1.0", {"/clock", "/nd_trajectory/reference", "/nd_trajectory/dnn"}),
    ("three_link_linear", "0.5", {"/clock", "/joint_states", "/joint_commands", "/nd_ik/joint_reference",
                                  "/nd_ik/condition_number", "/nd/markers"}),
])
def test_the_recording_holds_every_published_message(tmp_path, scenario, duration, topics):
    metrics, out = recorded_run(tmp_path, scenario, duration)
    recording = metrics["recording"]
    assert recording["finished_cleanly"] and recording["complete"], recording
    assert recording["published_minus_recorded"] == {} and recording["lost"] == 0
    from rosbags.highlevel import AnyReader

    with AnyReader([out / "bag"]) as reader:
        counts = {c.topic: 0 for c in reader.connections}
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] += 1
    assert topics <= set(counts)
    ticks = round(float(duration) * 1000)
    assert counts["/clock"] >= ticks
    assert (out / "plots").is_dir() and list((out / "plots").glob("*.png"))


#: A humanoid's harness lowered at 0.1-0.4 s, unloaded over 0.5 s, released at 1 s (the scenarios: 4.5 s).
HARNESS_RELEASED_AT_1_S = ("-p", "nd_sim_bridge.harness.lower_start_s:=0.1", "-p", "nd_sim_bridge.harness.lower_duration_s:=0.3",
                           "-p", "nd_sim_bridge.harness.unload_duration_s:=0.5",
                           "-p", "nd_sim_bridge.harness.release_time_s:=1.0")


def assert_complete_from_the_first_tick(metrics: dict, out, topic: str) -> None:
    recording = metrics["recording"]
    assert recording["finished_cleanly"] and recording["complete"], recording
    assert recording["published_minus_recorded"] == {} and recording["lost"] == 0, recording
    from nd_tools.bag_reader import BagReader

    stamps = [m.publish_time_ns for m in BagReader(out / "bag").messages() if m.topic == topic]
    assert stamps and min(stamps) == 0, f"{topic}: the first recorded stamp is {min(stamps, default=None)}"


def test_a_dnn_that_trains_at_start_is_recorded_from_the_first_tick(tmp_path):
    """Regression: with no cached network the trajectory node trains for seconds after joining the
    graph; the recorder used to say ready before the node's publishers existed, missed its first
    answers, and the bridge stalled waiting for the recorder's progress."""
    cache = tmp_path / "empty_cache"
    metrics, out = recorded_run(tmp_path, "dnn_circle", "0.3", "-p", f"nd_trajectory.cache_dir:={cache}",
                                "-p", "nd_trajectory.oscillator.omega_rad_s:=1.3")
    assert list(cache.glob("*.npz")), "the run did not train (the cache was not a miss)"
    assert_complete_from_the_first_tick(metrics, out, "/nd_trajectory/reference")


def test_a_node_that_starts_5_s_late_is_recorded_from_the_first_tick(tmp_path):
    """A node that joins the graph and then takes 5 s before creating its publishers."""
    metrics, out = recorded_run(tmp_path, "three_link_linear", "0.2", "-p", "nd_ik.debug.start_delay_s:=5.0")
    assert metrics["exit_code"] == 0
    assert_complete_from_the_first_tick(metrics, out, "/nd_ik/joint_reference")


def assert_stood(metrics: dict, joints: int, feet: tuple[str, ...], foot_moved_max_m: float) -> None:
    """A humanoid that stood after the harness let go at 1 s: complete recording, every command
    accepted, both feet on the ground and in place, the base at its height."""
    recording = metrics["recording"]
    assert recording["complete"] and recording["lost"] == 0, recording
    assert len(metrics["joints"]["names"]) == joints and metrics["rejected_commands"] == 0
    stance = metrics["stance"]
    assert stance["from_s"] == 1.0
    for foot in feet:
        assert stance["feet"][foot]["lift_off_samples"] == 0, stance
        assert stance["foot_displacement"][foot]["max_horizontal_m"] < foot_moved_max_m, stance
    assert stance["base_height_drift_m"] < 0.01, stance


def test_atlas_in_the_graph_stands_after_a_short_harness(tmp_path):
    """The floating-base graph end to end: 28 joints, harness lowered, paid out and released at 1 s, the
    NAC with its gravity prior; the recording holds the base pose and contacts, and the stance metrics
    come from them (both feet on the ground after the release, nothing clamped or rejected); the run
    folder gets the robot's filmstrip and video (nd render, on by default for a floating base)."""
    metrics, out = recorded_run(
        tmp_path, "atlas_stand", "1.5", *HARNESS_RELEASED_AT_1_S, "-p", "nd_trajectory.hold_until_s:=1.5")
    assert_stood(metrics, 28, ("l_foot", "r_foot"), 5e-3)
    assert metrics["effort"]["controller_clamped_samples"] == 0
    rendered = metrics["render"]
    assert rendered["filmstrip"] == str(out / "render" / "filmstrip.png") and (out / "render" / "video.mp4").is_file()
    assert rendered["video_frames"] == 19 and len(rendered["filmstrip_times_s"]) >= 4, rendered


def test_talos_in_the_graph_stands_after_a_short_harness(tmp_path):
    """A second humanoid with no code of its own: Talos (example-robot-data, found by package://, meshes
    and all; 32 joints) through the same four nodes, configured by config/talos_stand.yaml alone;
    harness released at 1 s, PD + the load-shared gravity prior on its own sole frames."""
    metrics, _out = recorded_run(
        tmp_path, "talos_stand", "2.0", *HARNESS_RELEASED_AT_1_S, "-p", "nd_trajectory.hold_until_s:=2.0",
        "-p", "nd_run.render:=never", "--composed")
    assert_stood(metrics, 32, ("leg_left_6_link", "leg_right_6_link"), 2e-3)
    assert metrics["tasks"]["com"]["position_max_m"] < 5e-3, metrics["tasks"]["com"]
    assert metrics["effort"]["controller_clamped_samples"] == 0


def test_atlas_stands_with_the_balance_feedback_on_the_measured_base_pose(tmp_path):
    """The DCM balance feedback in the graph (nd_ik.balance, measurement base_pose): the IK subscribes to
    /nd_sim/base_pose, pairs every solve with the base pose of its own tick, and engages after the
    harness lets go; standing, the measured DCM stays on the plan and the robot stands as without it."""
    metrics, out = recorded_run(
        tmp_path, "atlas_stand", "2.0", *HARNESS_RELEASED_AT_1_S, "-p", "nd_trajectory.hold_until_s:=2.0",
        "-p", "nd_run.render:=never", "--composed", "-p", "nd_ik.balance.enabled:=true",
        "-p", "nd_ik.balance.start_s:=1.0", "-p", "nd_ik.balance.com_height_m:=0.86")
    balance = json.loads((out / "logs" / "nd_ik.stats.json").read_text())["balance"]
    assert balance["measurement"] == "base_pose"
    assert balance["samples"] >= 150, balance  # 1 s engaged, a solve every 5 ms
    assert balance["without_base_pose"] == 0 and balance["stale_base_pose"] == 0, balance
    assert balance["dcm_error_max_m"] < 0.02 and balance["saturated_samples"] == 0, balance
    assert 0.0 < balance["support_tilt_max_deg"] < 0.5, balance  # standing: the foot lies flat, measured
    assert_stood(metrics, 28, ("l_foot", "r_foot"), 5e-3)
    assert metrics["tasks"]["com"]["position_max_m"] < 0.01, metrics["tasks"]["com"]


SHORT_HARNESS = (*HARNESS_RELEASED_AT_1_S, "-p", "nd_trajectory.hold_until_s:=1.5")
SMALL_DNN = ("-p", "nd_trajectory.training.samples_per_cycle:=120", "-p", "nd_trajectory.training.max_iterations:=40")


def assert_walked(metrics: dict, steps: int, moved_m: float, moved_tolerance_m: float, slip_m: float,
                  learned_com_max_m: float) -> None:
    """A walk measured on the simulated robot: complete recording, no fall, ``steps`` support switches and
    touchdowns that each moved the foot ``moved_m`` (two step lengths), the stances of the walk holding
    within ``slip_m``, no spike of |q_d'| at the switches, the DNN's COM within ``learned_com_max_m``."""
    assert metrics["recording"]["complete"], metrics["recording"]
    walk = metrics["walk"]
    assert not walk["fell"], walk["fall"]
    assert walk["switches"] == steps and walk["steps_completed"] == steps, walk["touchdowns"]
    for touchdown in walk["touchdowns"]:
        assert touchdown["moved_m"] == pytest.approx(moved_m, abs=moved_tolerance_m), touchdown
    # the first stance includes the settling after a short harness (it can slide by a few cm); the
    # stances of the walk itself hold
    first_touchdown_s = walk["touchdowns"][0]["t_s"]
    walking = [s for s in walk["stance_slip_m"] if s["from_s"] >= first_touchdown_s - 0.05]
    assert walking and max(s["slip_m"] for s in walking) < slip_m, walk["stance_slip_m"]
    spikes = walk["at_switches"]["joint_reference_speed_step_rad_s"]
    assert spikes["max_near_switches"] <= 2.0 * spikes["max_elsewhere"], spikes
    assert metrics["dnn_learned_vs_desired"]["com"]["max_m"] < learned_com_max_m


def test_atlas_walks_two_dynamic_steps_switching_the_support_foot(tmp_path):
    """The dynamic gait in the graph (atlas_walk_dynamic, 2 of its 10 steps): the COM from ZMP preview
    control, learned by small, quickly trained networks, 1.5 s per step, a support-foot switch at each
    confirmed touchdown (trajectory node, IK base foot, controller gravity prior), PD at K_p 5000.
    Measured on the simulated robot: two touchdowns that moved each foot two step lengths (0.4 m), no
    fall, the stance feet hold (the 10-step walk's worst is 74 mm: README), no spike of |q_d'| at the
    switches, and the learned COM within 0.5 mm of the designed one (start and stop added analytically)."""
    metrics, _out = recorded_run(
        tmp_path, "atlas_walk_dynamic", None, "-p", "nd_trajectory.gait.steps:=2", *SMALL_DNN, *SHORT_HARNESS,
        "-p", "nd_run.duration_after_walk_s:=1.0", "-p", "nd_run.render:=never", "--composed")
    assert metrics["duration_s"] == pytest.approx(1.5 + 1.6 + 2 * 1.5 + 1.5 + 1.0)  # hold, lead, steps, settle, after
    assert_walked(metrics, steps=2, moved_m=0.4, moved_tolerance_m=0.05, slip_m=0.03, learned_com_max_m=5e-4)


def test_atlas_walks_two_dynamic_steps_on_the_contact_consistent_inverse_dynamics(tmp_path):
    """Computed torque's model on the robot's feet in the graph (atlas_walk_dynamic_ct, 2 of its 10 steps):
    the PD on top of the contact-consistent inverse dynamics of the joint reference, the COP limit and the
    arc swing of atlas_walk_dynamic_cop. A late touchdown holds only the swing foot, reaching down at 5 cm/s
    (walk.touchdown_wait: swing_foot): the scenario's gait-clock wait steps the joint references at the
    switches, which the suite's check refuses (README; the 10-step walk with this wait: 10 of 10, torso 0.75
    deg, slip 2.7 mm). Measured on the simulated robot: two touchdowns of two step lengths, no fall, every
    stance of the walk within 1 cm (the issue's slip figure), no spike of |q_d'| at the switches, no torque at
    the effort limits, the torso within 3 degrees."""
    metrics, _out = recorded_run(
        tmp_path, "atlas_walk_dynamic_ct", None, "-p", "nd_trajectory.gait.steps:=2", *SMALL_DNN, *SHORT_HARNESS,
        "-p", "nd_trajectory.walk.touchdown_wait:=swing_foot", "-p", "nd_trajectory.walk.reach_down_m_s:=0.05",
        "-p", "nd_run.duration_after_walk_s:=1.0", "-p", "nd_run.render:=never", "--composed")
    assert_walked(metrics, steps=2, moved_m=0.4, moved_tolerance_m=0.05, slip_m=0.01, learned_com_max_m=5e-4)
    assert metrics["effort"]["controller_clamped_samples"] == 0
    assert metrics["walk"]["errors"]["all"]["torso_orientation_deg"]["max"] < 3.0


@pytest.mark.skipif(os.environ.get("ND_TEST_TALOS_WALK") != "1",
                    reason="opt-in (ND_TEST_TALOS_WALK=1): 11.6 s of Talos, about 4 min")
def test_talos_walks_four_dynamic_steps(tmp_path):
    """The second humanoid walks with the same nodes, from config alone (talos_walk_dynamic: 4 steps of
    0.1 m at 1.5 s per step, the ZMP-preview gait learned by the DNN, PD + the gravity prior)."""
    metrics, _out = recorded_run(tmp_path, "talos_walk_dynamic", None, *SHORT_HARNESS, "-p", "nd_run.render:=never",
                                 "--composed")
    assert metrics["duration_s"] == pytest.approx(1.5 + 1.6 + 4 * 1.5 + 1.5 + 1.0)
    assert_walked(metrics, steps=4, moved_m=0.21, moved_tolerance_m=0.03, slip_m=0.015, learned_com_max_m=5e-4)
    assert metrics["effort"]["controller_clamped_samples"] < 100


@pytest.mark.skipif(os.environ.get("ND_TEST_QUASI_STATIC_WALK") != "1",
                    reason="opt-in (ND_TEST_QUASI_STATIC_WALK=1): 18.5 s of Atlas, about 5 min")
def test_atlas_walks_two_steps_switching_the_support_foot(tmp_path):
    """Issue 11 in the graph: the DNN gait (small, quickly trained networks) at 8 s per step, two steps with
    a support-foot switch at each confirmed touchdown (trajectory node, IK base foot, controller gravity);
    measured on the simulated robot: two touchdowns that moved each foot about two step lengths, no fall, the
    stance feet hold, and no spike of |q_d'| at the switches (the default controller: NAC + gravity prior)."""
    metrics, _out = recorded_run(
        tmp_path, "atlas_walk_gait1", None, "-p", "nd_trajectory.gait.step_period_s:=8.0", "-p", "nd_trajectory.gait.steps:=2",
        *SMALL_DNN, *SHORT_HARNESS, "-p", "nd_run.duration_after_walk_s:=1.0", "-p", "nd_run.render:=never", "--composed")
    assert metrics["duration_s"] == pytest.approx(1.5 + 2 * 8.0 + 1.0)
    assert_walked(metrics, steps=2, moved_m=0.7, moved_tolerance_m=0.1, slip_m=0.015, learned_com_max_m=5e-3)
