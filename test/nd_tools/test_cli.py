"""The nd command's ROS tools against live topics on the session's domain, and its errors."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest
import yaml

from nd_common.testing import RosHarness, scaled
from nd_tools import msgdefs
from nd_tools.bag_reader import BagReader
from nd_tools.msg_yaml import message_csv, message_yaml

ND = [sys.executable, "-m", "nd_tools.cli"]
LIVE = "/cli_test/joint_states"  # not a topic of the session's synthetic recording


def nd(*args: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([*ND, *args], capture_output=True, text=True, timeout=scaled(timeout_s))


@pytest.fixture(scope="module")
def joint_state_publisher():
    """A JointState publisher at 50 Hz in this process (its own rclpy context)."""
    from sensor_msgs.msg import JointState

    from nd_common.qos import DATA_QOS

    harness = RosHarness()
    publisher = harness.node.create_publisher(JointState, LIVE, DATA_QOS)
    stop = threading.Event()

    def publish() -> None:
        k = 0
        while not stop.is_set():
            msg = JointState(name=["j1", "j2"], position=[0.1 * k, 2.5], velocity=[0.0, 0.0], effort=[])
            msg.header.stamp.sec = k
            publisher.publish(msg)
            k += 1
            time.sleep(0.02)

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    yield harness
    stop.set()
    thread.join(2)
    harness.close()


pytestmark = pytest.mark.ros


def test_echo_once_prints_one_yaml_document(joint_state_publisher):
    result = nd("echo", LIVE, "--once", "--timeout", "20")
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("---") == 1 and result.stdout.rstrip().endswith("---")
    document = yaml.safe_load(result.stdout.split("---")[0])
    assert list(document) == ["header", "name", "position", "velocity", "effort"]
    assert document["name"] == ["j1", "j2"] and document["position"][1] == 2.5


def test_echo_field_and_no_arr(joint_state_publisher):
    field = nd("echo", LIVE, "--once", "--field", "header.stamp", "--timeout", "20")
    assert field.returncode == 0, field.stderr
    assert set(yaml.safe_load(field.stdout.split("---")[0])) == {"sec", "nanosec"}
    short = nd("echo", LIVE, "--once", "--no-arr", "--timeout", "20")
    assert "position: '<sequence type: double, length: 2>'" in short.stdout


def test_topics_lists_names_and_types(joint_state_publisher):
    result = nd("topics", "-t")
    assert result.returncode == 0, result.stderr
    assert f"{LIVE} [sensor_msgs/msg/JointState]" in result.stdout.splitlines(), result.stdout


def test_graph_type_hash_matches_ours(joint_state_publisher):
    harness = joint_state_publisher
    assert harness.spin_until(lambda: harness.node.get_publishers_info_by_topic(LIVE), 10)
    info = harness.node.get_publishers_info_by_topic(LIVE)[0]
    assert str(info.topic_type_hash) == msgdefs.type_description_hash("sensor_msgs/msg/JointState")


@pytest.mark.slow
def test_record_command_records_a_live_topic(joint_state_publisher, tmp_path):
    result = nd("record", LIVE, "-o", str(tmp_path / "rec"), "-d", "1.5", "--compression", "zstd")
    assert result.returncode == 0, result.stderr
    info = BagReader(tmp_path / "rec").info
    assert info.finished_cleanly and info.compression == "zstd"
    assert info.topics[LIVE].message_count > 10 and list(info.topics) == [LIVE]
    assert info.custom_data.get("nd.recorder") == "nd_tools.recorder_node"


def test_echo_of_a_missing_topic_fails_clearly():
    result = nd("echo", "/no_such_topic", "--timeout", "1")
    assert result.returncode == 1
    assert result.stderr.strip().count("\n") == 0
    assert "/no_such_topic" in result.stderr and "no publisher" in result.stderr


def test_play_reproduces_the_recorded_bytes(recorded_run):
    """Replay part of the session's recording and capture it raw: same bytes, same order."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    topics = ["/joint_states", "/nd_ik/condition_number", "/nd/markers", "/nd_trajectory/support_foot"]
    reader = BagReader(recorded_run.bag)
    expected = {t: [m.data for m in reader.messages([t], log_time_order=True)] for t in topics}
    harness = RosHarness()
    got: dict[str, list[bytes]] = {t: [] for t in topics}
    try:
        for topic in topics:
            durability = DurabilityPolicy.TRANSIENT_LOCAL if topic.endswith("support_foot") else DurabilityPolicy.VOLATILE
            qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE, durability=durability)
            harness.node.create_subscription(msgdefs.message_class(reader.info.topics[topic].type), topic,
                                             got[topic].append, qos, raw=True)
        player = subprocess.Popen([*ND, "play", str(recorded_run.bag), "--topics", *topics, "--rate", "2",
                                   "--wait-for-subscribers", "20"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True)
        done = harness.spin_until(lambda: all(len(got[t]) >= len(expected[t]) for t in topics), 60)
        _, stderr = player.communicate(timeout=scaled(60))
        harness.spin_for(0.2)
    finally:
        harness.close()
    assert player.returncode == 0, stderr
    assert done, {t: (len(got[t]), len(expected[t])) for t in topics}
    for topic in topics:
        assert got[topic] == expected[topic], topic


def test_info_and_plot_errors_are_one_line(tmp_path):
    missing = nd("info", str(tmp_path / "nothing"))
    assert missing.returncode == 1 and "no such bag" in missing.stderr and missing.stderr.count("\n") == 1
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + b"\x00" * 40)
    corrupt = nd("info", str(junk))
    assert corrupt.returncode == 1 and corrupt.stderr.startswith("nd info: ")
    assert nd("plot", str(tmp_path / "nothing"), "-o", str(tmp_path / "plots")).returncode == 1


def test_info_prints_like_ros2_bag_info(recorded_run):
    result = nd("info", str(recorded_run.bag))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("Files:") and lines[0].endswith("_0.mcap")
    assert "Storage id:        mcap" in lines and "ROS Distro:        jazzy" in lines
    assert f"Messages:          {sum(recorded_run.published.values())}" in lines
    assert "Status:            finished cleanly" in lines
    assert any("Topic: /clock | Type: rosgraph_msgs/msg/Clock | Count: 1500 | Serialization Format: cdr" in line
               for line in lines)


def test_yaml_and_csv_rendering_of_messages():
    from sensor_msgs.msg import JointState

    msg = JointState(name=["a"], position=[1.5], velocity=[], effort=[])
    assert message_yaml(msg, "position") == "- 1.5\n"
    assert message_csv(msg) == "0,0,,a,1.5,,"
    assert "frame_id: ''" in message_yaml(msg)


def test_nd_train_writes_weights_and_a_report(tmp_path):
    import subprocess
    import sys

    import numpy as np

    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "train", "dnn_circle", "-o", str(tmp_path)],
                            capture_output=True, text=True, timeout=scaled(300))
    assert result.returncode == 0, result.stderr
    weights = list(tmp_path.glob("dnn-*.npz"))
    assert len(weights) == 1 and weights[0].with_suffix(".json").is_file()
    np.load(weights[0], allow_pickle=False).close()  # plain arrays, no pickle
    assert "ee: position RMS" in result.stdout
    rms_mm = float(result.stdout.split("ee: position RMS")[1].split("mm")[0])
    assert rms_mm < 3.0  # issue 4: circle <= 3 mm


def test_nd_train_refuses_a_scenario_without_a_dnn(tmp_path):
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "train", "three_link_linear", "-o", str(tmp_path)],
                            capture_output=True, text=True, timeout=scaled(120))
    assert result.returncode == 2 and "not a DNN" in result.stderr
