"""Message definitions exactly as rosbag2_cpp's LocalMessageDefinitionSource builds them.

The expected texts are assembled here by hand from rosbag2's rules (root .msg verbatim; then each
dependency once, depth first, in sorted order of the names its parent declares, each preceded by
"\\n", 80 '=' and "MSG: pkg/Type"), using only the installed .msg files' raw text.
"""

import struct
import sys
from pathlib import Path

import pytest

from nd_tools import msgdefs
from nd_tools.bag_format import BagError, stamp_ns_from_cdr

SHARE = Path(sys.prefix) / "share"
RULE = "=" * 80 + "\n"


def raw(package: str, name: str) -> str:
    return (SHARE / package / "msg" / f"{name}.msg").read_text()


def dep(name: str) -> str:
    package, type_name = name.split("/")
    return "\n" + RULE + f"MSG: {name}\n" + raw(package, type_name)


def test_a_type_without_dependencies_is_its_msg_file_verbatim():
    text = msgdefs.message_definition("std_msgs/msg/Float64")
    assert text == raw("std_msgs", "Float64")
    assert text.startswith("# This was originally provided")  # comments are kept


def test_pose_stamped_depth_first_in_sorted_order():
    expected = (raw("geometry_msgs", "PoseStamped") + dep("geometry_msgs/Pose") + dep("geometry_msgs/Point")
                + dep("geometry_msgs/Quaternion") + dep("std_msgs/Header") + dep("builtin_interfaces/Time"))
    assert msgdefs.message_definition("geometry_msgs/msg/PoseStamped") == expected


def test_joint_state_and_clock():
    assert msgdefs.message_definition("sensor_msgs/msg/JointState") == (
        raw("sensor_msgs", "JointState") + dep("std_msgs/Header") + dep("builtin_interfaces/Time"))
    assert msgdefs.message_definition("rosgraph_msgs/msg/Clock") == (
        raw("rosgraph_msgs", "Clock") + dep("builtin_interfaces/Time"))


def test_multidof_trajectory_writes_each_dependency_once():
    expected = (raw("trajectory_msgs", "MultiDOFJointTrajectory") + dep("std_msgs/Header")
                + dep("builtin_interfaces/Time") + dep("trajectory_msgs/MultiDOFJointTrajectoryPoint")
                + dep("builtin_interfaces/Duration") + dep("geometry_msgs/Transform") + dep("geometry_msgs/Quaternion")
                + dep("geometry_msgs/Vector3") + dep("geometry_msgs/Twist"))
    assert msgdefs.message_definition("trajectory_msgs/msg/MultiDOFJointTrajectory") == expected


def test_short_type_names_are_accepted():
    assert msgdefs.message_definition("std_msgs/Header") == msgdefs.message_definition("std_msgs/msg/Header")
    assert msgdefs.full_type_name("std_msgs/Header") == "std_msgs/msg/Header"


def test_dependency_pattern_matches_rosbag2():
    text = ("# a comment that mentions foo_msgs/Bar baz\n"
            "uint8 CONSTANT=1\n"
            "Local local\n"
            "other_msgs/Thing[] things\n"
            "geometry_msgs/Point[3] fixed\n"
            "int32[<=5] bounded\n"
            "  std_msgs/Header   header\n"
            "string<=10 short_text\n")
    assert msgdefs.msg_dependencies(text, "pkg") == ["geometry_msgs/Point", "other_msgs/Thing", "pkg/Local",
                                                     "std_msgs/Header"]


def test_type_hash_comes_from_the_type_description():
    # the RIHS01 hash the ROS graph reports for std_msgs/msg/Float64 publishers (rclpy TopicEndpointInfo)
    assert (msgdefs.type_description_hash("std_msgs/msg/Float64")
            == "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a")
    assert msgdefs.type_description_hash("std_msgs/msg/Header").startswith("RIHS01_")


@pytest.mark.parametrize(("type_name", "stamped"), [
    ("sensor_msgs/msg/JointState", True), ("rosgraph_msgs/msg/Clock", True),
    ("trajectory_msgs/msg/MultiDOFJointTrajectory", True), ("geometry_msgs/msg/PoseStamped", True),
    ("std_msgs/msg/Float64", False), ("visualization_msgs/msg/MarkerArray", False), ("std_msgs/msg/String", False),
])
def test_leading_stamp_detection(type_name, stamped):
    assert msgdefs.has_leading_stamp(type_name) is stamped


def test_stamp_is_read_from_cdr_bytes_in_either_byte_order():
    little = b"\x00\x01\x00\x00" + struct.pack("<iI", 12, 345) + b"rest"
    big = b"\x00\x00\x00\x00" + struct.pack(">iI", 12, 345)
    assert stamp_ns_from_cdr(little) == stamp_ns_from_cdr(big) == 12_000_000_345


def test_unknown_types_raise_bag_errors():
    with pytest.raises(BagError, match=r"no \.msg file"):
        msgdefs.message_definition("nonexistent_msgs/msg/Nothing")
    with pytest.raises(BagError, match="not a ROS message type name"):
        msgdefs.split_type_name("no-slashes")
    with pytest.raises(BagError, match="unknown message type"):
        msgdefs.message_class("nonexistent_msgs/msg/Nothing")
    assert msgdefs.type_description_hash("nonexistent_msgs/msg/Nothing") == ""
