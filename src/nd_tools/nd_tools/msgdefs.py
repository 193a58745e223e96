"""Message definitions and type hashes of ROS 2 message types, built exactly as rosbag2 builds them.

The schema data of every MCAP channel is the "complete message definition" of rosbag2_cpp's
``LocalMessageDefinitionSource::get_full_text``:

- the root type's ``.msg`` file, verbatim (comments, constants and blank lines included);
- then, depth first, each dependency that was not written yet, in the sorted order of the
  dependency names of the file that refers to it (a ``std::set``), each preceded by ``"\\n"``,
  a line of 80 ``=`` and a line ``MSG: pkg/Type`` (the name as the field declares it, without
  ``/msg/``; a bare ``Type`` of the same package becomes ``pkg/Type``).

Dependencies are found with rosbag2's field-type pattern ``(?:^|\\n)\\s*([a-zA-Z0-9_/]+)(?:\\[[^\\]]*\\])?\\s+``
over the whole text, skipping primitive types; comment lines never match because ``#`` is not in
the type character class.

The ``.msg`` files and the ``.json`` type descriptions (which carry the RIHS01 type hashes) ship
in the message wheels at ``<sys.prefix>/share/<pkg>/msg/``; a ROS 2 install's ``AMENT_PREFIX_PATH``
is searched too.
"""

from __future__ import annotations

import functools
import importlib
import json
import os
import re
import sys
from pathlib import Path

from nd_tools.bag_format import BagError

DELIMITER = "=" * 80 + "\n"
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+", re.ASCII)
_TYPE_NAME = re.compile(r"^([a-zA-Z][a-zA-Z0-9_]*)/(?:([a-zA-Z][a-zA-Z0-9_]*)/)?([a-zA-Z][a-zA-Z0-9_]*)$")
PRIMITIVE_TYPES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
                             "int32", "uint32", "int64", "uint64", "string"})
#: Types whose CDR payload starts with int32 sec + uint32 nanosec right after the 4-byte
#: encapsulation header, when they are the first field of a message.
STAMP_TYPES = frozenset({"std_msgs/Header", "builtin_interfaces/Time"})
_MAX_DEPTH = 50


def split_type_name(type_name: str) -> tuple[str, str, str]:
    """``pkg/msg/Type`` or ``pkg/Type`` -> (pkg, interface kind, Type)."""
    match = _TYPE_NAME.match(type_name)
    if not match:
        raise BagError("not a ROS message type name (expected pkg/msg/Type)", type=type_name)
    package, kind, name = match.groups()
    return package, kind or "msg", name


def full_type_name(type_name: str) -> str:
    """``pkg/Type`` -> ``pkg/msg/Type`` (the name rosbag2 uses for topics and schemas)."""
    package, kind, name = split_type_name(type_name)
    return f"{package}/{kind}/{name}"


def share_directories(package: str) -> list[Path]:
    """Where the share folder of ``package`` may be: this Python's prefix, then AMENT_PREFIX_PATH."""
    prefixes = [sys.prefix, *[p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]]
    seen: list[Path] = []
    for prefix in prefixes:
        candidate = Path(prefix) / "share" / package
        if candidate not in seen:
            seen.append(candidate)
    return seen


def interface_file(type_name: str, extension: str) -> Path:
    package, kind, name = split_type_name(type_name)
    for share in share_directories(package):
        path = share / kind / f"{name}{extension}"
        if path.is_file():
            return path
    raise BagError(f"no {extension} file for the message type", type=type_name,
                   searched=[str(s / kind) for s in share_directories(package)])


@functools.cache
def msg_text(type_name: str) -> str:
    """The ``.msg`` file of a type, verbatim."""
    return interface_file(type_name, ".msg").read_text(encoding="utf-8")


def msg_dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a ``.msg`` text, as rosbag2's ``parse_msg_dependencies`` finds
    them, in ``std::set`` (sorted) order."""
    found: set[str] = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match.group(1)
        if name in PRIMITIVE_TYPES:
            continue
        found.add(name if "/" in name else f"{package}/{name}")
    return sorted(found)


@functools.cache
def message_definition(type_name: str) -> str:
    """The complete ``ros2msg`` message definition of ``type_name``, as rosbag2 writes it."""
    seen: set[str] = set()

    def append_recursive(name: str, depth: int) -> str:
        if depth <= 0:
            raise BagError("message definition nests too deeply", type=type_name)
        package = split_type_name(name)[0]
        text = msg_text(name)
        result = text
        for dependency in msg_dependencies(text, package):
            if dependency not in seen:
                seen.add(dependency)
                result += "\n" + DELIMITER + f"MSG: {dependency}\n" + append_recursive(dependency, depth - 1)
        return result

    return append_recursive(type_name, _MAX_DEPTH)


@functools.cache
def type_description_hash(type_name: str) -> str:
    """The RIHS01 type hash of a type (``topic_type_hash``), from its ``.json`` type description;
    ``""`` when the description is not installed (rosbag2 writes ``""`` when it does not know)."""
    try:
        path = interface_file(type_name, ".json")
    except BagError:
        return ""
    try:
        description = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return ""
    wanted = full_type_name(type_name)
    for entry in description.get("type_hashes", []):
        if entry.get("type_name") == wanted:
            return str(entry.get("hash_string", ""))
    return ""


def _first_field_type(text: str, package: str) -> str | None:
    for raw_line in text.splitlines():
        line = raw_line.split("#", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or "=" in parts[1] or (len(parts) > 2 and parts[2].startswith("=")):
            continue  # a constant, not a field
        field_type = re.sub(r"\[.*\]$", "", parts[0])
        if field_type in PRIMITIVE_TYPES or field_type.startswith(("string<", "wstring")):
            return field_type
        if field_type == "Header" and package != "std_msgs":
            return "std_msgs/Header"  # ROS 1 style shorthand some packages still use
        return field_type if "/" in field_type else f"{package}/{field_type}"
    return None


@functools.cache
def has_leading_stamp(type_name: str) -> bool:
    """True when the type's first field is a std_msgs/Header or a builtin_interfaces/Time, so its
    CDR bytes carry the stamp (int32 sec, uint32 nanosec) right after the encapsulation header."""
    try:
        text = msg_text(type_name)
    except BagError:
        return False
    return _first_field_type(text, split_type_name(type_name)[0]) in STAMP_TYPES


@functools.cache
def message_class(type_name: str) -> type:
    """The Python message class of ``type_name`` (its rosidl package must be importable)."""
    package, kind, name = split_type_name(type_name)
    try:
        module = importlib.import_module(f"{package}.{kind}")
        cls: type = getattr(module, name)
        return cls
    except (ImportError, AttributeError) as error:
        raise BagError("unknown message type (its Python package is not installed)", type=type_name) from error
