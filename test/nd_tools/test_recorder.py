"""The recorder process on the session's ROS domain: counts, layout, both readers, signals."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from nd_common.testing import scaled, start_node, stop_process
from nd_tools import msgdefs
from nd_tools.bag_reader import BagReader
from nd_tools.traffic import TICK_TOPICS

pytestmark = pytest.mark.ros


def test_burst_at_2khz_is_recorded_completely(recorded_run, recorded_topics):
    assert recorded_run.recorder_exit == 0
    assert recorded_run.published["/clock"] == recorded_run.ticks
    stats = recorded_run.stats
    assert stats["recorded"] == recorded_run.published  # every message of every topic
    assert stats["lost_total"] == 0 and stats["finished_cleanly"] and stats["clock"] == "sim"
    info = BagReader(recorded_run.bag).info
    assert info.finished_cleanly and info.has_metadata_yaml
    assert {t: i.message_count for t, i in info.topics.items()} == recorded_run.published
    assert sorted(info.topics) == sorted(recorded_topics)


def test_recording_is_in_rosbag2_layout(recorded_run):
    info = BagReader(recorded_run.bag).info
    for topic in info.topics.values():
        assert topic.schema_encoding == "ros2msg" and topic.serialization_format == "cdr"
        assert topic.definition == msgdefs.message_definition(topic.type)
        assert topic.type_hash == msgdefs.type_description_hash(topic.type)
        assert topic.offered_qos_profiles and topic.offered_qos_profiles[0].reliability == "reliable"
    assert info.topics["/nd_trajectory/support_foot"].offered_qos_profiles[0].durability == "transient_local"
    # data is published transient-local, so a reader that matched late still gets it
    assert info.topics["/joint_states"].offered_qos_profiles[0].durability == "transient_local"


def test_log_and_publish_times_follow_sim_time(recorded_run):
    reader = BagReader(recorded_run.bag)
    offset = int(reader.info.custom_data["nd.log_time_offset_ns"])
    period_ns = round(recorded_run.spec.period_s * 1e9)
    states = list(reader.messages(["/joint_states"]))
    assert [m.publish_time_ns for m in states] == [k * period_ns for k in range(recorded_run.ticks)]
    assert all(m.log_time_ns == offset + m.publish_time_ns for m in states)
    assert min(m.log_time_ns for m in reader.messages()) >= offset > 0
    # unstamped messages get the /clock published just before them: the generator publishes tick k's
    # diagnostics after /clock k, so each one lands exactly on its tick
    ticks = [k * period_ns for k in range(recorded_run.ticks)]
    assert sorted(m.log_time_ns - offset for m in reader.messages(["/nd_ik/condition_number"])) == ticks
    assert sorted(m.log_time_ns - offset for m in reader.messages(["/nd/markers"])) == ticks[::20]


def test_both_third_party_readers_decode_every_message(recorded_run):
    total = sum(recorded_run.published.values())
    mcap_file = next(recorded_run.bag.glob("*.mcap"))
    for path in (recorded_run.bag, mcap_file):
        with AnyReader([path]) as reader:
            count = sum(1 for conn, _t, raw in reader.messages() if reader.deserialize(raw, conn.msgtype) is not None)
        assert count == total
    with open(mcap_file, "rb") as handle:
        decoded = list(make_reader(handle, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    assert len(decoded) == total
    markers = [d.decoded_message for d in decoded if d.channel.topic == "/nd/markers"]
    assert markers[0].markers[0].ns == "ee"


def test_lockstep_backpressure_with_contract_qos_and_sigterm(tmp_path, make_recorder_params, run_traffic_process):
    """Writers with the contract's keep-last 10, paced by the recorder's progress (a window of 4
    ticks, as the bridge does); the recorder waits for the traffic node's topics (expected_nodes)
    and is stopped with SIGTERM."""
    bag, stats = tmp_path / "bag", tmp_path / "stats.json"
    # /rosout recorded too: its stamps are wall-clock times, which must not become log times
    params = make_recorder_params(bag, stats, expected_nodes=["nd_traffic"], expected_topics=[], topics=[],
                                  exclude_regex="^/parameter_events$")
    recorder = start_node("nd_tools.recorder_node", params, tmp_path, "recorder")
    try:
        published = run_traffic_process("--ticks", "600", "--lockstep", "4", "--wait-ready", "30")
    finally:
        recorder.send_signal(signal.SIGTERM)
        code = recorder.wait(timeout=scaled(20))
    assert code == 0
    result = json.loads(stats.read_text())
    recorded = {t: n for t, n in result["recorded"].items() if t != "/rosout"}
    # every discovered topic is recorded: a publisher that an earlier test of the session left in the
    # graph shows up as a topic, but none of its messages may (it sent none during this run)
    assert {t: n for t, n in recorded.items() if t not in published} == dict.fromkeys(set(recorded) - set(published), 0)
    assert {t: n for t, n in recorded.items() if t in published} == published
    assert result["lost_total"] == 0
    info = BagReader(bag).info
    assert (bag / "metadata.yaml").is_file() and info.finished_cleanly
    assert info.topics["/rosout"].message_count >= 1  # at least the recorder's own "ready" line
    offset = int(info.custom_data["nd.log_time_offset_ns"])
    assert offset <= info.start_ns and info.end_ns - offset <= 600 * 10**6  # 600 ticks of 1 ms


def test_sigkill_leaves_a_file_readable_up_to_its_last_chunk(tmp_path, make_recorder_params, run_traffic_process):
    bag, stats = tmp_path / "bag", tmp_path / "stats.json"
    params = make_recorder_params(bag, stats, chunk_size_bytes=4096, max_chunk_interval_s=0.05)
    recorder = start_node("nd_tools.recorder_node", params, tmp_path, "recorder")
    try:
        published = run_traffic_process("--ticks", "400", "--rate", "1000", "--wait-ready", "30", "--linger", "1")
        time.sleep(0.3)  # let the recorder close a chunk after the last message
    finally:
        recorder.kill()
        recorder.wait(timeout=scaled(10))
    assert not (bag / "metadata.yaml").exists() and not stats.exists()
    info = BagReader(bag).info
    assert not info.finished_cleanly
    assert info.chunk_count > 3
    for topic in TICK_TOPICS:
        assert 0 < info.topics[topic].message_count <= published[topic]
    assert sum(1 for _ in BagReader(bag).messages()) == info.message_count
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "info", str(bag)], capture_output=True, text=True,
                            timeout=scaled(60))
    assert result.returncode == 0
    assert "NOT finished cleanly" in result.stdout
    assert "Topic: /joint_states | Type: sensor_msgs/msg/JointState" in result.stdout


def test_bad_parameters_exit_with_a_config_error(tmp_path):
    params = {"/**": {"ros__parameters": {"output_dir": str(tmp_path / "bag"), "regex": "(unclosed"}}}
    process = start_node("nd_tools.recorder_node", params, tmp_path, "recorder")
    code = stop_process(process, timeout_s=30) if process.wait(timeout=scaled(30)) is None else process.returncode
    assert code == 2
    assert "not a regular expression" in (tmp_path / "recorder.log").read_text()
