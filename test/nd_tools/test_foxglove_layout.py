"""config/foxglove_layout.json: a valid Foxglove layout whose panels use the contract's topics and
message paths that exist in those topics' types."""

import json
import re
from pathlib import Path

from rosidl_parser.definition import AbstractNestedType, NamespacedType

from nd_tools import msgdefs

LAYOUT = Path(__file__).resolve().parents[2] / "config" / "foxglove_layout.json"
TOPIC_TYPES = {  # docs/ARCHITECTURE.md, Topics
    "/joint_states": "sensor_msgs/msg/JointState", "/nd_trajectory/reference": "trajectory_msgs/msg/MultiDOFJointTrajectory",
    "/nd_ik/task_state": "trajectory_msgs/msg/MultiDOFJointTrajectory",
    "/nd_ik/joint_reference": "trajectory_msgs/msg/JointTrajectory", "/nd_ik/condition_number": "std_msgs/msg/Float64",
    "/nd_ik/mzn_residual": "std_msgs/msg/Float64", "/nd_ik/task_error": "std_msgs/msg/Float64",
    "/nd_control/filtered_error": "std_msgs/msg/Float64", "/nd_control/weight_norm": "std_msgs/msg/Float64",
    "/nd/markers": "visualization_msgs/msg/MarkerArray", "/nd_trajectory/support_foot": "std_msgs/msg/String",
    "/nd_trajectory/footsteps": "visualization_msgs/msg/MarkerArray", "/nd_sim/base_pose": "geometry_msgs/msg/PoseStamped",
    "/nd_sim/contacts": "sensor_msgs/msg/JointState", "/nd_sim/zmp": "geometry_msgs/msg/PointStamped",
    "/nd_sim/pushes": "geometry_msgs/msg/WrenchStamped",
}


def _panel_ids(node):
    if isinstance(node, str):
        yield node
    else:
        yield from _panel_ids(node["first"])
        yield from _panel_ids(node["second"])


def _resolve(path: str) -> str:
    """Walk a Foxglove message path (``/topic.field[0].sub``) through the message definitions;
    returns the leaf's type name (a primitive), or fails naming the bad part."""
    topic = next(t for t in sorted(TOPIC_TYPES, key=len, reverse=True) if path.startswith(t + "."))
    cls = msgdefs.message_class(TOPIC_TYPES[topic])
    leaf = ""
    for part in path[len(topic) + 1:].split("."):
        assert cls is not None, f"{path}: {part} below a primitive"
        name, index = re.fullmatch(r"([a-z_0-9]+)(?:\[(\d+)\])?", part).groups()
        fields = list(cls.get_fields_and_field_types())
        assert name in fields, f"{path}: no field {name} in {cls.__name__}"
        slot = cls.SLOT_TYPES[fields.index(name)]
        if index is not None:
            assert isinstance(slot, AbstractNestedType), f"{path}: {name} is not an array"
            slot = slot.value_type
        if isinstance(slot, NamespacedType):
            cls = msgdefs.message_class("/".join(slot.namespaced_name()))
        else:
            cls, leaf = None, getattr(slot, "typename", type(slot).__name__)
    assert cls is None, f"{path} ends at a message, not a value"
    return leaf


def test_layout_is_valid_and_complete():
    doc = json.loads(LAYOUT.read_text())
    assert set(doc) >= {"configById", "layout"}
    ids = list(_panel_ids(doc["layout"]))
    assert sorted(ids) == sorted(doc["configById"])
    assert {"3D", "Plot"} <= {panel_id.split("!")[0] for panel_id in ids}
    assert doc["configById"]["3D!nd_scene"]["topics"]["/nd/markers"]["visible"] is True


def test_walking_panels_show_the_planned_footsteps_in_the_world():
    """The footsteps (and the base's ground-truth pose) are in the world frame, the task markers in the
    support foot's: the bag has no /tf between them, so the walk gets a 3-D panel displayed in
    ``world``; the support foot and the feet's contacts sit beside it."""
    doc = json.loads(LAYOUT.read_text())
    world = doc["configById"]["3D!nd_world"]
    assert world["followTf"] == "world"
    assert world["topics"]["/nd_trajectory/footsteps"]["visible"] is True
    assert world["topics"]["/nd_sim/base_pose"]["type"] in ("arrow", "axis")
    for panel_id, config in doc["configById"].items():
        if panel_id.startswith("3D!"):
            assert set(config["topics"]) <= set(TOPIC_TYPES), panel_id
    assert doc["configById"]["RawMessages!support"]["topicPath"] == "/nd_trajectory/support_foot"


def test_every_plotted_path_exists_and_is_a_number():
    doc = json.loads(LAYOUT.read_text())
    paths = []
    for panel_id, config in doc["configById"].items():
        if panel_id.startswith("Plot!"):
            paths += [p["value"] for p in config["paths"]]
            if config.get("xAxisVal") == "custom":
                paths.append(config["xAxisPath"]["value"])
    assert len(paths) >= 12
    for path in paths:
        assert _resolve(path) in {"double", "float"}, path
    plotted_topics = {next(t for t in TOPIC_TYPES if p.startswith(t + ".")) for p in paths}
    assert {"/nd_trajectory/reference", "/nd_ik/task_state", "/nd_ik/joint_reference", "/joint_states",
            "/nd_ik/condition_number", "/nd_control/filtered_error"} <= plotted_topics


def test_the_measured_zmp_and_the_pushes_are_plotted():
    doc = json.loads(LAYOUT.read_text())
    plotted = {p["value"] for panel_id, config in doc["configById"].items() if panel_id.startswith("Plot!")
               for p in config["paths"]}
    assert {"/nd_sim/zmp.point.x", "/nd_sim/zmp.point.y"} <= plotted
    assert {f"/nd_sim/pushes.wrench.force.{axis}" for axis in "xyz"} <= plotted
