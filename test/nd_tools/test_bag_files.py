"""Bag writer and reader without ROS processes: rosbag2 layout, both third-party readers, crash
tolerance (a file left unfinished reads up to its last closed chunk) and the errors on bad input."""

import os
import shutil

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from nd_tools.bag_format import BagError, QosProfile
from nd_tools.bag_reader import BagReader
from nd_tools.bag_writer import BagWriter

STORE = get_typestore(Stores.ROS2_JAZZY)
OFFSET = 1_700_000_000_000_000_000


def float64(value: float) -> bytes:
    return bytes(STORE.serialize_cdr(STORE.types["std_msgs/msg/Float64"](data=value), "std_msgs/msg/Float64"))


def joint_state(k: int) -> bytes:
    types = STORE.types
    msg = types["sensor_msgs/msg/JointState"](
        header=types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](sec=k // 1000, nanosec=(k % 1000) * 10**6),
                                            frame_id=""),
        name=["a", "b"], position=np.array([0.1 * k, -0.1 * k]), velocity=np.zeros(2), effort=np.array([], dtype=float))
    return bytes(STORE.serialize_cdr(msg, "sensor_msgs/msg/JointState"))


def write_bag(path, ticks=50, compression="none", chunk_size=2000, close=True):
    writer = BagWriter(path, compression=compression, chunk_size_bytes=chunk_size, custom_data={"nd.x": "1"})
    a = writer.add_topic("/value", "std_msgs/msg/Float64", [QosProfile("keep_last", 10)])
    b = writer.add_topic("/joint_states", "sensor_msgs/msg/JointState", [QosProfile()])
    written = []
    for k in range(ticks):
        for channel, topic, data in ((b, "/joint_states", joint_state(k)), (a, "/value", float64(k))):
            log = OFFSET + k * 10**6
            writer.write(channel, data, log, k * 10**6 if topic == "/joint_states" else None)
            written.append((topic, log, data))
    if close:
        writer.close()
    return writer, written


def test_round_trip_through_our_reader(tmp_path):
    _, written = write_bag(tmp_path / "bag")
    reader = BagReader(tmp_path / "bag")
    info = reader.info
    assert info.finished_cleanly and info.has_metadata_yaml and not info.problems
    assert info.profile == "ros2" and info.message_count == len(written) and info.chunk_count > 1
    assert {t: i.message_count for t, i in info.topics.items()} == {"/value": 50, "/joint_states": 50}
    assert info.topics["/value"].schema_encoding == "ros2msg"
    assert info.topics["/value"].offered_qos_profiles == [QosProfile("keep_last", 10)]
    assert info.topics["/joint_states"].type_hash.startswith("RIHS01_")
    assert info.start_ns == OFFSET and info.duration_ns == 49 * 10**6
    assert info.custom_data == {"nd.x": "1"} and info.ros_distro == "jazzy"
    got = [(m.topic, m.log_time_ns, m.data) for m in reader.messages()]
    assert got == written
    stamps = [m.publish_time_ns for m in reader.messages(["/joint_states"])]
    assert stamps == [k * 10**6 for k in range(50)]
    assert [m.publish_time_ns for m in reader.messages(["/value"])][:2] == [OFFSET, OFFSET + 10**6]
    decoded = next(reader.messages(["/joint_states"], log_time_order=True)).decode()
    assert list(decoded.name) == ["a", "b"]


def test_metadata_yaml_and_mcap_record_agree(tmp_path):
    write_bag(tmp_path / "bag")
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["relative_file_paths"] == ["bag_0.mcap"]
    assert meta["message_count"] == 100
    assert [t["message_count"] for t in meta["topics_with_message_count"]] == [50, 50]
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as f:
        mcap = make_reader(f)
        assert mcap.get_header().profile == "ros2"
        records = [m for m in mcap.iter_metadata() if m.name == "rosbag2"]
        summary = mcap.get_summary()
    assert len(records) == 1 and records[0].metadata["ROS_DISTRO"] == "jazzy"
    assert yaml.safe_load(records[0].metadata["serialized_metadata"]) == meta
    assert summary.statistics.message_count == 100 and summary.chunk_indexes
    assert {s.name for s in summary.schemas.values()} == {"std_msgs/msg/Float64", "sensor_msgs/msg/JointState"}
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
    assert all(set(c.metadata) == {"offered_qos_profiles", "topic_type_hash"} for c in summary.channels.values())


@pytest.mark.parametrize("compression", ["none", "zstd"])
def test_rosbags_and_mcap_ros2_decode_every_message(tmp_path, compression):
    _, written = write_bag(tmp_path / "bag", compression=compression)
    for path in (tmp_path / "bag", tmp_path / "bag" / "bag_0.mcap"):
        with AnyReader([path]) as reader:  # builds its types from our schemas (no default typestore)
            decoded = [reader.deserialize(raw, conn.msgtype) for conn, _t, raw in reader.messages()]
        assert len(decoded) == len(written)
        assert decoded[-1].data == 49.0 and decoded[-2].position.tolist() == pytest.approx([4.9, -4.9])
    with open(tmp_path / "bag" / "bag_0.mcap", "rb") as f:
        messages = list(make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages())
    assert len(messages) == len(written)
    assert messages[1].decoded_message.data == 0.0
    assert BagReader(tmp_path / "bag").info.compression == ("zstd" if compression == "zstd" else "none")


def test_unfinished_file_reads_up_to_the_last_closed_chunk(tmp_path):
    writer = BagWriter(tmp_path / "bag", chunk_size_bytes=10**9)
    channel = writer.add_topic("/value", "std_msgs/msg/Float64")
    for k in range(10):
        writer.write(channel, float64(k), OFFSET + k)
    writer.flush()  # chunk 1 on disk
    for k in range(10, 25):
        writer.write(channel, float64(k), OFFSET + k)
    writer.flush()  # chunk 2 on disk
    for k in range(25, 30):
        writer.write(channel, float64(k), OFFSET + k)  # still in memory when the process "dies"
    writer._sink.close()  # what a SIGKILL leaves: no summary, no footer, no metadata.yaml
    assert not (tmp_path / "bag" / "metadata.yaml").exists()
    reader = BagReader(tmp_path / "bag")
    assert not reader.info.finished_cleanly
    assert reader.info.message_count == 25 and reader.info.topics["/value"].message_count == 25
    assert [STORE.deserialize_cdr(m.data, m.type).data for m in reader.messages()] == list(range(25))


def test_a_file_cut_inside_a_chunk_loses_only_that_chunk(tmp_path):
    write_bag(tmp_path / "bag", ticks=60)
    source = tmp_path / "bag" / "bag_0.mcap"
    full = BagReader(tmp_path / "bag").info
    data = source.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    info = BagReader(cut).info
    assert not info.finished_cleanly and info.problems
    assert 0 < info.message_count < full.message_count
    assert info.message_count == sum(1 for _ in BagReader(cut).messages())


def test_log_time_order_merges_chunks(tmp_path):
    writer = BagWriter(tmp_path / "bag", chunk_size_bytes=200)
    channel = writer.add_topic("/value", "std_msgs/msg/Float64")
    times = [5, 1, 9, 3, 7, 2, 8, 4, 6, 10, 0]
    for t in times:
        writer.write(channel, float64(t), OFFSET + t)
    writer.close()
    reader = BagReader(tmp_path / "bag")
    assert reader.info.chunk_count > 2
    assert [m.log_time_ns - OFFSET for m in reader.messages(log_time_order=True)] == sorted(times)
    assert [m.log_time_ns - OFFSET for m in reader.messages()] == times


def test_corrupt_chunk_is_reported(tmp_path):
    write_bag(tmp_path / "bag", ticks=20, chunk_size=10**6)
    path = tmp_path / "bag" / "bag_0.mcap"
    data = bytearray(path.read_bytes())
    data[300] ^= 0xFF  # inside the only chunk's data
    path.write_bytes(bytes(data))
    with pytest.raises(BagError, match="corrupt"):
        list(BagReader(tmp_path / "bag").messages())


@pytest.mark.parametrize("content", [b"", b"not an mcap at all" * 10, os.urandom(64)])
def test_files_that_are_not_mcap(tmp_path, content):
    path = tmp_path / "x.mcap"
    path.write_bytes(content)
    with pytest.raises(BagError, match="not an MCAP file"):
        BagReader(path)


def test_missing_paths_and_inconsistent_folders(tmp_path):
    with pytest.raises(BagError, match="no such bag"):
        BagReader(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match=r"no metadata\.yaml and no \.mcap"):
        BagReader(tmp_path / "empty")
    write_bag(tmp_path / "bag", ticks=2)
    os.remove(tmp_path / "bag" / "bag_0.mcap")
    with pytest.raises(BagError, match="names files that are not in the bag"):
        BagReader(tmp_path / "bag")


def test_writer_refuses_bad_input(tmp_path):
    writer, _ = write_bag(tmp_path / "bag", ticks=1, close=False)
    with pytest.raises(BagError, match="log time must be positive"):
        writer.write(1, float64(0.0), 0)
    with pytest.raises(BagError, match="another type"):
        writer.add_topic("/value", "std_msgs/msg/String")
    with pytest.raises(BagError, match=r"no \.msg file"):
        writer.add_topic("/x", "nonexistent_msgs/msg/Nothing")
    writer.close()
    with pytest.raises(BagError, match="closed"):
        writer.flush()
    with pytest.raises(BagError, match="exists and is not empty"):
        BagWriter(tmp_path / "bag")
    with pytest.raises(BagError, match="unknown compression"):
        BagWriter(tmp_path / "other", compression="lzma")


def test_bare_file_copied_elsewhere_still_reads(tmp_path):
    write_bag(tmp_path / "bag", ticks=5)
    shutil.copy(tmp_path / "bag" / "bag_0.mcap", tmp_path / "alone.mcap")
    info = BagReader(tmp_path / "alone.mcap").info
    assert info.finished_cleanly and info.message_count == 10 and not info.has_metadata_yaml
    assert info.ros_distro == "jazzy" and info.custom_data == {"nd.x": "1"}  # from serialized_metadata
