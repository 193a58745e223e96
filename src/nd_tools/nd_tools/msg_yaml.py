"""ROS messages as ``ros2 topic echo`` prints them: YAML documents (rosidl_runtime_py's
``message_to_yaml``: fields in declaration order, block style), CSV rows (``message_to_csv``),
``--no-arr`` abbreviations (``'<sequence type: double, length: 3>'``, ``'<array type: int64[3]>'``)
and ``--field a.b`` selection. Works on any rosidl-generated Python message object."""

from __future__ import annotations

import array
import sys
from typing import Any

import numpy as np
import yaml

from nd_tools.bag_format import BagError


def is_message(value: Any) -> bool:
    return hasattr(type(value), "get_fields_and_field_types") and hasattr(type(value), "SLOT_TYPES")


def _type_name(value_type: Any) -> str:
    from rosidl_parser.definition import BasicType, NamespacedType

    if isinstance(value_type, BasicType):
        return str(value_type.typename)
    if isinstance(value_type, NamespacedType):
        return "/".join(value_type.namespaced_name())
    return "unknown"


def _abbreviate(value: Any, field_type: Any) -> str:
    from rosidl_parser.definition import Array, BoundedSequence, UnboundedSequence

    name = _type_name(field_type.value_type)
    if isinstance(field_type, Array):
        return f"<array type: {name}[{field_type.size}]>"
    if isinstance(field_type, BoundedSequence):
        return f"<sequence type: {name}[{field_type.maximum_size}], length: {len(value)}>"
    if isinstance(field_type, UnboundedSequence):
        return f"<sequence type: {name}, length: {len(value)}>"
    return "unknown"


def _plain(value: Any, field_type: Any = None, no_arr: bool = False) -> Any:
    if is_message(value):
        return to_ordered(value, no_arr=no_arr)
    if isinstance(value, (bytes, bytearray)):
        value = list(value)
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        if no_arr and field_type is not None and hasattr(field_type, "value_type"):
            return _abbreviate(value, field_type)
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def to_ordered(msg: Any, no_arr: bool = False) -> dict[str, Any]:
    """The message as nested dicts/lists of Python scalars, in field order."""
    fields = list(type(msg).get_fields_and_field_types())
    return {name: _plain(getattr(msg, name), field_type, no_arr)
            for name, field_type in zip(fields, type(msg).SLOT_TYPES, strict=True)}


class _Dumper(yaml.SafeDumper):
    pass


def _represent_dict(dumper: yaml.SafeDumper, data: dict[Any, Any]) -> yaml.Node:
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items())


_Dumper.add_representer(dict, _represent_dict)


def to_yaml(value: Any) -> str:
    """YAML text as ros2 topic echo prints it (without the ``---`` separator)."""
    return yaml.dump(value, Dumper=_Dumper, allow_unicode=True, width=sys.maxsize, default_flow_style=False)


def select_field(msg: Any, path: str) -> Any:
    """``--field a.b``: the value at a dotted path of fields; BagError naming the bad part."""
    value = msg
    for part in path.split("."):
        if not is_message(value) or part not in type(value).get_fields_and_field_types():
            known = list(type(value).get_fields_and_field_types()) if is_message(value) else []
            raise BagError(f"no field '{part}' in '{path}'", type=type(value).__name__, fields=known)
        value = getattr(value, part)
    return value


def message_yaml(msg: Any, field: str | None = None, no_arr: bool = False) -> str:
    value = select_field(msg, field) if field else msg
    if is_message(value):
        return to_yaml(to_ordered(value, no_arr=no_arr))
    return to_yaml(_plain(value))


def _csv_value(value: Any, field_type: Any = None, no_arr: bool = False) -> str:
    if is_message(value):
        return _csv_message(value, no_arr)
    if isinstance(value, (list, tuple, array.array, np.ndarray)):
        if no_arr and field_type is not None and hasattr(field_type, "value_type"):
            return _abbreviate(value, field_type)
        return ",".join(_csv_value(v) for v in value)
    if isinstance(value, np.generic):
        value = value.item()
    return str(value)


def _csv_message(msg: Any, no_arr: bool) -> str:
    fields = list(type(msg).get_fields_and_field_types())
    return ",".join(_csv_value(getattr(msg, name), field_type, no_arr)
                    for name, field_type in zip(fields, type(msg).SLOT_TYPES, strict=True))


def message_csv(msg: Any, field: str | None = None, no_arr: bool = False) -> str:
    """One CSV row as rosidl_runtime_py's ``message_to_csv`` writes it: every field in order, arrays
    expanded (an empty one leaves an empty column)."""
    value = select_field(msg, field) if field else msg
    return _csv_value(value, None, no_arr)
