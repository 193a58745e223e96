"""rosbag2 Jazzy YAML: QoS profiles (rosbag2_storage qos.cpp) and metadata (yaml.hpp), yaml-cpp layout."""

import yaml

from nd_tools.bag_format import (
    INFINITE_NS,
    BagMetadata,
    QosProfile,
    TopicRecordInfo,
    emit_yaml,
    parse_metadata_yaml,
    parse_qos_profiles,
    qos_profiles_yaml,
)

RELIABLE_KEEP_LAST_10 = """- history: keep_last
  depth: 10
  reliability: reliable
  durability: volatile
  deadline:
    sec: 9223372036
    nsec: 854775807
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: automatic
  liveliness_lease_duration:
    sec: 9223372036
    nsec: 854775807
  avoid_ros_namespace_conventions: false"""


def test_qos_profile_yaml_is_rosbag2_version_9_text():
    assert qos_profiles_yaml([QosProfile("keep_last", 10, "reliable", "volatile")]) == RELIABLE_KEEP_LAST_10
    assert qos_profiles_yaml([]) == "[]"


def test_qos_profiles_parse_back_including_old_integer_enums():
    latched = QosProfile("unknown", 0, "reliable", "transient_local", deadline_ns=0, lifespan_ns=10**9)
    assert parse_qos_profiles(qos_profiles_yaml([latched])) == [latched]
    version_8 = ("- history: 3\n  depth: 0\n  reliability: 2\n  durability: 1\n"
                 "  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
                 "  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n"
                 "  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n"
                 "  avoid_ros_namespace_conventions: false")
    (profile,) = parse_qos_profiles(version_8)
    assert (profile.history, profile.reliability, profile.durability, profile.liveliness) == (
        "unknown", "best_effort", "transient_local", "automatic")
    assert profile.deadline_ns == INFINITE_NS  # Fast DDS Foxy-era "infinite", normalised like qos.cpp
    assert profile.lifespan_ns == 0


def _metadata() -> BagMetadata:
    topics = [TopicRecordInfo("/clock", "rosgraph_msgs/msg/Clock", 5, [QosProfile("keep_last", 10)], "RIHS01_ab"),
              TopicRecordInfo("/empty", "std_msgs/msg/Float64", 0, [], "")]
    return BagMetadata("bag_0.mcap", starting_time_ns=1_700_000_000_000_000_000, duration_ns=4_000_000,
                       message_count=5, topics=topics)


def test_metadata_yaml_has_rosbag2_keys_in_yaml_hpp_order():
    text = _metadata().metadata_yaml()
    tree = parse_metadata_yaml(text)
    assert list(tree) == ["version", "storage_identifier", "duration", "starting_time", "message_count",
                          "topics_with_message_count", "compression_format", "compression_mode",
                          "relative_file_paths", "files", "custom_data", "ros_distro"]
    assert tree["version"] == 9 and tree["storage_identifier"] == "mcap" and tree["ros_distro"] == "jazzy"
    assert tree["duration"] == {"nanoseconds": 4_000_000}
    assert tree["starting_time"] == {"nanoseconds_since_epoch": 1_700_000_000_000_000_000}
    assert tree["compression_format"] == "" and tree["compression_mode"] == ""
    assert tree["custom_data"] is None  # yaml-cpp writes an empty map as ~
    clock = tree["topics_with_message_count"][0]
    assert list(clock["topic_metadata"]) == ["name", "type", "serialization_format", "offered_qos_profiles",
                                             "type_description_hash"]
    # version 9 stores the profiles as a YAML list (version 8 stored a string)
    assert clock["topic_metadata"]["offered_qos_profiles"][0]["history"] == "keep_last"
    assert tree["topics_with_message_count"][1]["topic_metadata"]["offered_qos_profiles"] == []
    assert tree["files"] == [{"path": "bag_0.mcap", "starting_time": {"nanoseconds_since_epoch": 1_700_000_000_000_000_000},
                              "duration": {"nanoseconds": 4_000_000}, "message_count": 5}]


def test_metadata_yaml_layout_is_yaml_cpp_block_style():
    lines = _metadata().metadata_yaml().splitlines()
    assert lines[0] == "rosbag2_bagfile_information:"
    assert "  topics_with_message_count:" in lines
    assert "    - topic_metadata:" in lines  # sequences indented under their key, as yaml-cpp does
    assert "        name: /clock" in lines
    assert "          - history: keep_last" in lines
    assert '  compression_format: ""' in lines
    assert lines[-1] == "  ros_distro: jazzy"


def test_serialized_metadata_is_the_same_map_without_the_wrapper():
    metadata = _metadata()
    assert yaml.safe_load(metadata.serialized()) == parse_metadata_yaml(metadata.metadata_yaml())


def test_emitter_quotes_what_yaml_would_misread():
    tree = {"a": "", "b": "true", "c": "123", "d": "/plain/topic", "e": "has: colon", "f": [], "g": {}, "h": 1.5}
    text = emit_yaml(tree)
    assert yaml.safe_load(text) == {"a": "", "b": "true", "c": "123", "d": "/plain/topic", "e": "has: colon",
                                    "f": [], "g": None, "h": 1.5}
    assert "d: /plain/topic" in text
