"""Pushes and the measured ZMP in the metrics and plots: the support polygon's geometry, and a
hand-made recording (two boxes for feet, a known ZMP, pushes on two links at once, a fall)."""

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from nd_model.robots import ROBOTS_DIR
from nd_tools import analysis, metrics, plots
from nd_tools.bag_writer import BagWriter
from nd_tools.support_polygon import convex_hull, signed_margin, sole_box, sole_corners

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types
OFFSET = 1_800_000_000_000_000_000
MS = 1_000_000


def test_convex_hull_and_signed_margin():
    square = [(0, 0), (2, 0), (2, 1), (0, 1), (1, 0.5), (1, 0)]  # an interior point and one on an edge
    hull = convex_hull(square)
    assert len(hull) == 4 and {tuple(p) for p in hull} == {(0, 0), (2, 0), (2, 1), (0, 1)}
    assert signed_margin((1.0, 0.5), hull) == pytest.approx(0.5)
    assert signed_margin((1.9, 0.5), hull) == pytest.approx(0.1)
    assert signed_margin((3.0, 0.5), hull) == pytest.approx(-1.0)
    assert signed_margin((3.0, 2.0), hull) == pytest.approx(-np.sqrt(2.0))
    assert np.isnan(signed_margin((0.0, 0.0), np.zeros((0, 2))))


def test_the_sole_is_the_foot_collision_box():
    centre, size = sole_box(ROBOTS_DIR / "atlas" / "atlas.urdf", "l_foot")
    assert centre == pytest.approx((0.048, 0.0, -0.081119)) and size == pytest.approx((0.26, 0.124887))
    turned = sole_corners(centre, size, np.zeros((1, 3)), np.array([[[0, -1, 0], [1, 0, 0], [0, 0, 1]]]))
    assert turned[0, 0] == pytest.approx([-0.124887 / 2, 0.048 + 0.13])  # 90 deg about z


FEET_URDF = """<?xml version="1.0"?>
<robot name="feet">
  <link name="body"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="body"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="arm"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  {feet}
</robot>"""
FOOT = """<joint name="{name}_joint" type="fixed"><parent link="body"/><child link="{name}"/><origin xyz="0 {y} -0.4"/></joint>
  <link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><origin xyz="0 0 -0.025"/><geometry><box size="0.2 0.1 0.05"/></geometry></collision></link>"""


def header(k_ms, frame="world"):
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=k_ms // 1000, nanosec=(k_ms % 1000) * MS),
                                    frame_id=frame)


def write_stand(folder, fall_at_ms=None):
    """50 ticks of 1 ms: both feet down, ZMP between them; from 30 ms on the left foot alone with the
    ZMP under its centre until 40 ms, then 0.02 m outside it. Pushes: 100 N (+y) on body over
    [10, 15) ms, -50 N (x) on arm over [12, 14) ms; both end with a zero wrench. A fall: the base drops."""
    writer = BagWriter(folder)
    topics = {name: writer.add_topic(name, kind) for name, kind in (
        ("/nd_sim/base_pose", "geometry_msgs/msg/PoseStamped"), ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/nd_sim/contacts", "sensor_msgs/msg/JointState"), ("/nd_sim/zmp", "geometry_msgs/msg/PointStamped"),
        ("/nd_sim/pushes", "geometry_msgs/msg/WrenchStamped"))}

    def write(topic, msg, kind, k):
        writer.write(topics[topic], bytes(STORE.serialize_cdr(msg, kind)), OFFSET + k * MS)

    for k in range(50):
        z = 0.1 if fall_at_ms is not None and k >= fall_at_ms else 0.45
        write("/nd_sim/base_pose", T["geometry_msgs/msg/PoseStamped"](header=header(k), pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=z),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))), "geometry_msgs/msg/PoseStamped", k)
        write("/joint_states", T["sensor_msgs/msg/JointState"](header=header(k), name=["hinge"], position=np.zeros(1),
                                                               velocity=np.zeros(1), effort=np.zeros(1)),
              "sensor_msgs/msg/JointState", k)
        right = 1.0 if k < 30 else 0.0
        write("/nd_sim/contacts", T["sensor_msgs/msg/JointState"](header=header(k), name=["l_foot", "r_foot"],
                                                                  position=np.array([1.0, right]), velocity=np.zeros(2),
                                                                  effort=np.array([100.0, 100.0 * right])),
              "sensor_msgs/msg/JointState", k)
        y = 0.0 if k < 30 else (0.15 if k < 40 else 0.22)
        write("/nd_sim/zmp", T["geometry_msgs/msg/PointStamped"](header=header(k), point=T["geometry_msgs/msg/Point"](
            x=0.0, y=y, z=0.0)), "geometry_msgs/msg/PointStamped", k)
        for link, window, force in (("body", (10, 15), (0.0, 100.0, 0.0)), ("arm", (12, 14), (-50.0, 0.0, 0.0))):
            if window[0] <= k <= window[1]:
                value = force if k < window[1] else (0.0, 0.0, 0.0)
                msg = T["geometry_msgs/msg/WrenchStamped"](header=header(k, link), wrench=T["geometry_msgs/msg/Wrench"](
                    force=T["geometry_msgs/msg/Vector3"](x=value[0], y=value[1], z=value[2]),
                    torque=T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)))
                for _ in range(2 if k == 12 else 1):  # a lock-step resend repeats a message: read once
                    write("/nd_sim/pushes", msg, "geometry_msgs/msg/WrenchStamped", k)
    writer.close()


@pytest.fixture
def feet_urdf(tmp_path):
    path = tmp_path / "feet.urdf"
    path.write_text(FEET_URDF.format(feet=FOOT.format(name="l_foot", y=0.15) + FOOT.format(name="r_foot", y=-0.15)))
    return path


def test_zmp_margin_per_phase(tmp_path, feet_urdf):
    write_stand(tmp_path / "stand")
    data = analysis.load_run(tmp_path / "stand")
    margins = metrics.zmp_margins(data, feet_urdf, ("l_foot", "r_foot"), stride=1)
    assert margins is not None and len(margins.t) == 50
    # double support: the hull of both soles, x in [-0.1, 0.1], y in [-0.2, 0.2]; the ZMP at its centre
    assert margins.margin_m[:30] == pytest.approx(0.1)
    # the left sole alone, y in [0.1, 0.2]: 0.05 inside under its centre, then 0.02 outside
    assert margins.margin_m[30:40] == pytest.approx(0.05) and margins.margin_m[40:] == pytest.approx(-0.02)
    summary = metrics.zmp_summary(margins)["margin"]
    assert summary["double_support"]["min_m"] == pytest.approx(0.1) and summary["double_support"]["samples"] == 30
    assert summary["single_support"]["min_m"] == pytest.approx(-0.02)
    assert summary["single_support"]["outside_samples"] == 10
    assert summary["all"]["rms_m"] == pytest.approx(np.sqrt((30 * 0.01 + 10 * 0.0025 + 10 * 0.0004) / 50))


def test_pushes_impulse_and_survival(tmp_path, feet_urdf):
    write_stand(tmp_path / "stand")
    data = analysis.load_run(tmp_path / "stand")
    assert data.duplicates["/nd_sim/pushes"] == 2  # the resent messages of both links at 12 ms
    events = metrics.push_events(data.pushes, 0.001)
    assert [e["link"] for e in events] == ["body", "arm"]
    assert [(e["start_s"], e["end_s"]) for e in events] == [pytest.approx((0.010, 0.015)), pytest.approx((0.012, 0.014))]
    margins = metrics.zmp_margins(data, feet_urdf, ("l_foot", "r_foot"), stride=1)
    body, arm = metrics.push_metrics(data, window_s=0.02, margins=margins)
    assert body["impulse_n_s"] == pytest.approx(0.5) and body["impulse_vector_n_s"] == pytest.approx([0.0, 0.5, 0.0])
    assert body["duration_s"] == pytest.approx(0.005) and body["survived"] is True
    assert body["zmp_min_margin_m"] == pytest.approx(0.05)  # [10, 35] ms: the single support from 30 ms
    assert arm["impulse_n_s"] == pytest.approx(0.1) and arm["link"] == "arm"
    assert body["contact_phase"] == {"l_foot": {"in_contact": True, "for_s": None},
                                     "r_foot": {"in_contact": True, "for_s": None}}
    # a window past the end of the recording, without a fall: not known
    assert metrics.push_metrics(data, window_s=1.0)[0]["survived"] is None
    write_stand(tmp_path / "fall", fall_at_ms=40)
    fallen = metrics.push_metrics(analysis.load_run(tmp_path / "fall"), window_s=0.03)[0]
    assert fallen["survived"] is False and fallen["fall"]["first_s"] == pytest.approx(0.040)
    # a fall later in the run, with no other push before it, counts against the push (not only within the window)
    late = metrics.push_metrics(analysis.load_run(tmp_path / "fall"), window_s=0.02)[0]
    assert late["survived"] is False and late["fall"]["first_s"] == pytest.approx(0.040)


def test_the_run_metrics_and_plots_show_pushes_and_zmp(tmp_path, feet_urdf):
    write_stand(tmp_path / "stand")
    result = metrics.compute(tmp_path / "stand", foot_model=(feet_urdf, ("l_foot", "r_foot")))
    assert [p["link"] for p in result["pushes"]] == ["body", "arm"] and "pushes_not_started" not in result
    assert result["zmp"]["margin"]["all"]["samples"] == 5  # every 10th state
    # a push started by a contact event that never came: the bridge's statistics name it, the metrics say so
    late = metrics.compute(tmp_path / "stand", stats={"nd_sim_bridge": {"pushes_not_started": ["late"]}})
    assert late["pushes_not_started"] == ["late"]
    figures = plots.plot_run(tmp_path / "stand", tmp_path / "plots")
    assert tmp_path / "plots" / "balance.png" in figures


def test_support_slip_is_the_support_foots_drift_between_its_switches():
    """Per support interval (switch to switch), the drift from where the foot was 50 ms in; the left foot's
    drag after the switch away from it (it is then the swing foot) is not its support slip; the walk's start
    and a fall clip the intervals."""
    times = np.arange(0.0, 3.0, 0.01)
    left = np.zeros((len(times), 3))
    right = np.zeros((len(times), 3))
    left[:, 0] = np.where(times < 1.2, 0.002 * times, 0.0024 + 0.05 * (times - 1.2))  # dragged after 1.2 s
    right[:, 1] = np.where(times > 2.0, 0.01 * (times - 2.0), 0.0)
    support = [(0.0, "l_foot"), (1.2, "r_foot"), (2.5, "l_foot")]
    slips = metrics.support_slips(times, {"l_foot": left, "r_foot": right}, support, from_s=0.5, until_s=2.8)
    assert [(s["foot"], s["from_s"], s["to_s"]) for s in slips] == [("l_foot", 0.5, 1.2), ("r_foot", 1.2, 2.5),
                                                                     ("l_foot", 2.5, 2.8)]
    assert slips[0]["slip_m"] == pytest.approx(0.002 * (1.2 - 0.55), abs=1e-9)
    assert slips[1]["slip_m"] == pytest.approx(0.005, abs=1e-9)
    assert slips[2]["slip_m"] == pytest.approx(0.05 * (2.8 - 2.55), abs=0.0006)  # to a sample (0.5 mm)
    assert metrics.support_slips(times, {"l_foot": left}, [(0.0, "leg_left_6_link")], 0.0, 3.0) == []


def test_the_contact_phase_a_push_hits():
    """r_foot lifts at 0.3 s and lands at 0.6 s: 0.15 s into its swing at 0.45 s, 0.1 s after landing at 0.7 s;
    the "other" link (a fall) is not a phase."""
    t = np.arange(0, 1.0, 0.01)
    right = ((t < 0.3 - 1e-9) | (t >= 0.6 - 1e-9)).astype(float)
    position = np.c_[np.ones_like(t), right, np.zeros_like(t)]
    contacts = analysis.JointSeries(t, ["l_foot", "r_foot", "other"], position, np.zeros_like(position),
                                    np.zeros_like(position))
    swing = metrics.contact_phase(contacts, 0.45)
    assert swing["l_foot"] == {"in_contact": True, "for_s": None} and "other" not in swing
    assert swing["r_foot"]["in_contact"] is False and swing["r_foot"]["for_s"] == pytest.approx(0.15)
    assert metrics.contact_phase(contacts, 0.7)["r_foot"]["for_s"] == pytest.approx(0.1)
    assert metrics.contact_phase(contacts, 0.0) == {}
    # a 10 ms flicker off at 0.65 s (shorter than the 20 ms hold) is not a lift-off: still 0.2 s after landing
    position[65, 1] = 0.0
    assert metrics.contact_phase(contacts, 0.8)["r_foot"] == {"in_contact": True, "for_s": pytest.approx(0.2)}
    # ... and a push within a flicker sees the state around it
    assert metrics.contact_phase(contacts, 0.655)["r_foot"] == {"in_contact": True, "for_s": pytest.approx(0.055)}
    assert metrics.contact_phase(contacts, 0.8, hold_s=0.005)["r_foot"]["for_s"] == pytest.approx(0.14)
