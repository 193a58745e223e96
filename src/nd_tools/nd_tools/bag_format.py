"""The rosbag2 (Jazzy) MCAP bag layout, ROS-free: constants, the error type, QoS profiles and the
``metadata.yaml`` / ``serialized_metadata`` documents.

Everything here follows rosbag2's own sources so that ``ros2 bag info``, Foxglove, ``rosbags`` and
``mcap-ros2-support`` read our bags:

- rosbag2_storage_mcap ``mcap_storage.cpp``: header profile ``ros2``, one schema per type named
  ``pkg/msg/Type`` (encoding ``ros2msg``), channels with message encoding ``cdr`` and the metadata
  keys ``offered_qos_profiles`` and ``topic_type_hash``, a metadata record ``rosbag2`` holding
  ``serialized_metadata`` (the bag metadata as YAML).
- rosbag2_storage ``qos.cpp``: a QoS profile is a YAML map (history, depth, reliability,
  durability, deadline, lifespan, liveliness, liveliness_lease_duration,
  avoid_ros_namespace_conventions); from metadata version 9 the policies are written by name
  (``keep_last``, ``reliable``...) and durations as ``{sec, nsec}``.
- rosbag2_storage ``yaml.hpp``: the ``BagMetadata`` map, in its key order, wrapped in
  ``rosbag2_bagfile_information`` in ``metadata.yaml``.

The YAML is emitted the way yaml-cpp emits it (block style, 2-space indent, sequences indented
under their key, empty string ``""``, empty map ``~``, no final newline), so the text is the same
as rosbag2's for the same content.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from nd_common.errors import NdError

#: MCAP header profile and well-known encodings of rosbag2 bags.
PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
#: Name of the MCAP metadata record rosbag2 writes, and its keys.
METADATA_RECORD_NAME = "rosbag2"
SERIALIZED_METADATA_KEY = "serialized_metadata"
ROS_DISTRO_KEY = "ROS_DISTRO"
#: Channel metadata keys.
QOS_METADATA_KEY = "offered_qos_profiles"
TYPE_HASH_METADATA_KEY = "topic_type_hash"
#: rosbag2 metadata version of Jazzy and the storage plugin id.
METADATA_VERSION = 9
STORAGE_IDENTIFIER = "mcap"
METADATA_FILENAME = "metadata.yaml"
ROS_DISTRO = "jazzy"
#: mcap's default chunk size (McapWriterOptions::chunkSize), which rosbag2 keeps.
DEFAULT_CHUNK_SIZE_BYTES = 768 * 1024
#: RMW_DURATION_INFINITE in nanoseconds ({sec: 9223372036, nsec: 854775807}).
INFINITE_NS = 2**63 - 1

HISTORY_NAMES = ("system_default", "keep_last", "keep_all", "unknown")
RELIABILITY_NAMES = ("system_default", "reliable", "best_effort", "best_available", "unknown")
DURABILITY_NAMES = ("system_default", "transient_local", "volatile", "best_available", "unknown")
LIVELINESS_NAMES = ("system_default", "automatic", "manual_by_topic", "best_available", "unknown")
# The integer values of the rmw enums, used by bags of metadata version <= 8.
_HISTORY_INTS = {0: "system_default", 1: "keep_last", 2: "keep_all", 3: "unknown"}
_RELIABILITY_INTS = {0: "system_default", 1: "reliable", 2: "best_effort", 3: "unknown", 4: "best_available"}
_DURABILITY_INTS = {0: "system_default", 1: "transient_local", 2: "volatile", 3: "unknown", 4: "best_available"}
_LIVELINESS_INTS = {0: "system_default", 1: "automatic", 3: "manual_by_topic", 4: "unknown", 5: "best_available"}


_STAMP = {1: struct.Struct("<iI"), 0: struct.Struct(">iI")}


def stamp_ns_from_cdr(data: bytes) -> int:
    """The int32 sec + uint32 nanosec right after the 4-byte CDR encapsulation header, in ns: the
    header stamp of types whose first field is a std_msgs/Header (or a builtin_interfaces/Time, as
    in rosgraph_msgs/Clock). Byte 1 of the encapsulation header says the byte order."""
    sec, nanosec = _STAMP[data[1] & 1].unpack_from(data, 4)
    return int(sec) * 1_000_000_000 + int(nanosec)


class BagError(NdError):
    """Every problem with a recording: missing path, not an MCAP, truncated or corrupt file,
    unknown message type, unwritable output."""


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile as rosbag2 stores it (policy names, durations in ns)."""

    history: str = "unknown"
    depth: int = 0
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for name, allowed in (("history", HISTORY_NAMES), ("reliability", RELIABILITY_NAMES),
                              ("durability", DURABILITY_NAMES), ("liveliness", LIVELINESS_NAMES)):
            if getattr(self, name) not in allowed:
                raise BagError(f"unknown QoS {name} policy", value=getattr(self, name), allowed=allowed)

    def to_yaml_tree(self) -> dict[str, Any]:
        return {
            "history": self.history,
            "depth": int(self.depth),
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": _rmw_time(self.deadline_ns),
            "lifespan": _rmw_time(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": _rmw_time(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": bool(self.avoid_ros_namespace_conventions),
        }

    @classmethod
    def from_yaml_tree(cls, tree: Mapping[str, Any]) -> QosProfile:
        """Parse one profile of any metadata version (integer enums up to 8, names from 9)."""
        try:
            return cls(
                history=_policy(tree.get("history", "unknown"), _HISTORY_INTS),
                depth=int(tree.get("depth", 0)),
                reliability=_policy(tree.get("reliability", "unknown"), _RELIABILITY_INTS),
                durability=_policy(tree.get("durability", "unknown"), _DURABILITY_INTS),
                deadline_ns=_ns_from_rmw_time(tree.get("deadline")),
                lifespan_ns=_ns_from_rmw_time(tree.get("lifespan")),
                liveliness=_policy(tree.get("liveliness", "unknown"), _LIVELINESS_INTS),
                liveliness_lease_duration_ns=_ns_from_rmw_time(tree.get("liveliness_lease_duration")),
                avoid_ros_namespace_conventions=bool(tree.get("avoid_ros_namespace_conventions", False)),
            )
        except (TypeError, ValueError, AttributeError) as error:
            raise BagError(f"malformed QoS profile: {error}", profile=dict(tree)) from error


def _rmw_time(t_ns: int) -> dict[str, int]:
    sec, nsec = divmod(int(t_ns), 1_000_000_000)
    return {"sec": sec, "nsec": nsec}


def _ns_from_rmw_time(value: Any) -> int:
    if value is None:
        return INFINITE_NS
    ns = int(value["sec"]) * 1_000_000_000 + int(value["nsec"])
    # Foxy-era "infinite" encodings, normalised as rosbag2's qos.cpp does.
    if ns >= INFINITE_NS or (int(value["sec"]), int(value["nsec"])) in {(0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF)}:
        return INFINITE_NS
    return ns


def _policy(value: Any, by_int: Mapping[int, str]) -> str:
    if isinstance(value, bool):
        raise ValueError(f"QoS policy {value!r}")
    if isinstance(value, int):
        return by_int.get(value, "unknown")
    return str(value)


def qos_profiles_yaml(profiles: Sequence[QosProfile]) -> str:
    """``offered_qos_profiles`` channel metadata: ``YAML::Dump`` of the profile sequence."""
    return emit_yaml([p.to_yaml_tree() for p in profiles])


def parse_qos_profiles(value: Any) -> list[QosProfile]:
    """Profiles from a channel's metadata string or a metadata.yaml entry (list or string)."""
    import yaml

    if value is None or value == "":
        return []
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as error:
            raise BagError(f"offered_qos_profiles is not YAML: {error}") from error
    if value is None:
        return []
    if not isinstance(value, list):
        raise BagError("offered_qos_profiles is not a list", value=value)
    return [QosProfile.from_yaml_tree(item) for item in value]


# ---------------------------------------------------------------------------------------------
# Bag metadata (rosbag2_storage BagMetadata)


@dataclass
class TopicRecordInfo:
    """One topic of a bag, as ``topics_with_message_count`` lists it."""

    name: str
    type: str
    message_count: int = 0
    offered_qos_profiles: list[QosProfile] = field(default_factory=list)
    type_description_hash: str = ""
    serialization_format: str = MESSAGE_ENCODING


@dataclass
class BagMetadata:
    """The fields of rosbag2's BagMetadata that a one-file MCAP bag fills in."""

    relative_file_path: str
    starting_time_ns: int
    duration_ns: int
    message_count: int
    topics: list[TopicRecordInfo]
    custom_data: dict[str, str] = field(default_factory=dict)
    ros_distro: str = ROS_DISTRO
    version: int = METADATA_VERSION

    def to_yaml_tree(self) -> dict[str, Any]:
        """The BagMetadata map in yaml.hpp's key order (metadata version 9)."""
        return {
            "version": self.version,
            "storage_identifier": STORAGE_IDENTIFIER,
            "duration": {"nanoseconds": int(self.duration_ns)},
            "starting_time": {"nanoseconds_since_epoch": int(self.starting_time_ns)},
            "message_count": int(self.message_count),
            "topics_with_message_count": [
                {
                    "topic_metadata": {
                        "name": t.name,
                        "type": t.type,
                        "serialization_format": t.serialization_format,
                        "offered_qos_profiles": [q.to_yaml_tree() for q in t.offered_qos_profiles],
                        "type_description_hash": t.type_description_hash,
                    },
                    "message_count": int(t.message_count),
                }
                for t in self.topics
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.relative_file_path],
            "files": [
                {
                    "path": self.relative_file_path,
                    "starting_time": {"nanoseconds_since_epoch": int(self.starting_time_ns)},
                    "duration": {"nanoseconds": int(self.duration_ns)},
                    "message_count": int(self.message_count),
                }
            ],
            "custom_data": dict(self.custom_data),
            "ros_distro": self.ros_distro,
        }

    def serialized(self) -> str:
        """``serialized_metadata`` of the MCAP ``rosbag2`` metadata record (``YAML::Dump``)."""
        return emit_yaml(self.to_yaml_tree())

    def metadata_yaml(self) -> str:
        """The text of ``metadata.yaml`` beside the MCAP file."""
        return emit_yaml({"rosbag2_bagfile_information": self.to_yaml_tree()})


def parse_metadata_yaml(text: str) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` map of a metadata.yaml (any version), or BagError."""
    import yaml

    try:
        tree = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise BagError(f"metadata.yaml is not YAML: {error}") from error
    if not isinstance(tree, dict) or not isinstance(tree.get("rosbag2_bagfile_information"), dict):
        raise BagError("metadata.yaml has no rosbag2_bagfile_information map")
    info: dict[str, Any] = tree["rosbag2_bagfile_information"]
    return info


# ---------------------------------------------------------------------------------------------
# A yaml-cpp style block emitter


_PLAIN_SAFE = re.compile(r"^[A-Za-z_/][A-Za-z0-9_/.\-]*$")
_YAML_RESERVED = {"y", "n", "yes", "no", "on", "off", "true", "false", "null", "~"}


def _scalar(value: Any) -> str:
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    text = str(value)
    if _PLAIN_SAFE.match(text) and text.lower() not in _YAML_RESERVED:
        return text
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\t", "\\t")
    return f'"{escaped}"'


def _is_empty_collection(value: Any) -> bool:
    return isinstance(value, (dict, list)) and not value


def _empty(value: Any) -> str:
    # yaml-cpp: an empty sequence is "[]", an empty map node converted from a C++ map is null.
    return "[]" if isinstance(value, list) else "~"


def _inline(value: Any) -> str:
    return _empty(value) if _is_empty_collection(value) else _scalar(value)


def _emit_node(head: str, value: Any, indent: int, lines: list[str]) -> None:
    """``head`` (a ``key:`` or a ``-`` at ``indent``), then a non-empty dict or list as a block at
    indent + 2 below it, anything else inline after it."""
    if isinstance(value, dict) and value:
        lines.append(head)
        _emit_map(value, indent + 2, lines)
    elif isinstance(value, list) and value:
        lines.append(head)
        _emit_seq(value, indent + 2, lines)
    else:
        lines.append(f"{head} {_inline(value)}")


def _emit_map(tree: Mapping[str, Any], indent: int, lines: list[str], first_prefix: str | None = None) -> None:
    pad = " " * indent
    for i, (key, value) in enumerate(tree.items()):
        lead = first_prefix if (i == 0 and first_prefix is not None) else pad
        _emit_node(f"{lead}{_scalar(key)}:", value, indent, lines)


def _emit_seq(items: Sequence[Any], indent: int, lines: list[str]) -> None:
    pad = " " * indent
    for item in items:
        if isinstance(item, dict) and item:  # the map's first key on the dash's line
            _emit_map(item, indent + 2, lines, first_prefix=pad + "- ")
        else:
            _emit_node(f"{pad}-", item, indent, lines)


def emit_yaml(tree: Any) -> str:
    """Block-style YAML of nested dicts/lists/scalars, laid out as yaml-cpp's emitter does."""
    lines: list[str] = []
    if isinstance(tree, dict) and tree:
        _emit_map(tree, 0, lines)
    elif isinstance(tree, list) and tree:
        _emit_seq(tree, 0, lines)
    else:
        return _inline(tree)
    return "\n".join(lines)
