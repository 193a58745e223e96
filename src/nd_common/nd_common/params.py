"""Parameter schemas: one declaration per node, validated the same way by the node (rclpy)
and by the orchestrator's preflight (plain dicts from the scenario YAML).

A schema lists :class:`Param` entries. A name may contain one ``*`` segment
(``networks.*.hidden``) for groups whose names come from the configuration. Validation
rejects unknown keys (typos), wrong types and out-of-range values with a
:class:`~nd_common.errors.ConfigError` that names the key.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from nd_common.errors import ConfigError

KINDS = ("bool", "int", "float", "str", "bool[]", "int[]", "float[]", "str[]")
# Parameters rclpy declares on every node.
ROS_BUILTIN_PARAMS = frozenset({"use_sim_time", "start_type_description_service"})


def _infer_kind(default: Any) -> str:
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    if isinstance(default, float):
        return "float"
    if isinstance(default, str):
        return "str"
    if isinstance(default, (list, tuple)) and default:
        return _infer_kind(default[0]) + "[]"
    raise TypeError(f"cannot infer a parameter kind from {default!r}; pass kind=")


@dataclass(frozen=True)
class Param:
    """One parameter: name, default, meaning, and its constraints."""

    name: str
    default: Any
    description: str
    kind: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[Any, ...] | None = None
    length: int | None = None
    check: Callable[[Any], str | None] | None = None
    required: bool = False

    def __post_init__(self) -> None:
        if not self.kind:
            object.__setattr__(self, "kind", _infer_kind(self.default))
        if self.kind not in KINDS:
            raise ValueError(f"{self.name}: unknown kind {self.kind!r}")

    @property
    def is_pattern(self) -> bool:
        return "*" in self.name

    def coerce(self, key: str, value: Any) -> Any:
        """Return ``value`` converted to this parameter's kind, or raise ConfigError."""
        base = self.kind.removesuffix("[]")
        if self.kind.endswith("[]"):
            if not isinstance(value, (list, tuple)):
                raise ConfigError(key, f"expected a list of {base}, got {type(value).__name__} {value!r}")
            items = [self._coerce_scalar(key, base, item) for item in value]
            if self.length is not None and len(items) != self.length:
                raise ConfigError(key, f"expected {self.length} values, got {len(items)}")
            for item in items:
                self._check_range(key, item)
            result: Any = items
        else:
            result = self._coerce_scalar(key, base, value)
            self._check_range(key, result)
        if self.choices is not None and result not in self.choices:
            raise ConfigError(key, f"{result!r} is not one of {list(self.choices)}")
        if self.check is not None:
            problem = self.check(result)
            if problem:
                raise ConfigError(key, problem)
        return result

    @staticmethod
    def _coerce_scalar(key: str, base: str, value: Any) -> Any:
        if base == "bool":
            if isinstance(value, bool):
                return value
        elif base == "int":
            if isinstance(value, int) and not isinstance(value, bool):
                return value
        elif base == "float":
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                if not math.isfinite(float(value)):
                    raise ConfigError(key, f"must be finite, got {value!r}")
                return float(value)
        elif base == "str" and isinstance(value, str):
            return value
        raise ConfigError(key, f"expected {base}, got {type(value).__name__} {value!r}")

    def _check_range(self, key: str, value: Any) -> None:
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            return
        if self.minimum is not None and value < self.minimum:
            raise ConfigError(key, f"{value!r} is below the minimum {self.minimum!r}")
        if self.maximum is not None and value > self.maximum:
            raise ConfigError(key, f"{value!r} is above the maximum {self.maximum!r}")


@dataclass(frozen=True)
class ParamSnapshot(Mapping[str, Any]):
    """Validated, immutable parameter values; what a node's hot loop reads."""

    # the field shadows Mapping.values (kept: the record and its callers read .values as the data)
    values: Mapping[str, Any] = field(default_factory=dict)  # type: ignore[assignment]

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.values)

    def __len__(self) -> int:
        return len(self.values)

    def group(self, prefix: str) -> dict[str, dict[str, Any]]:
        """``prefix.NAME.field`` entries as ``{NAME: {field: value}}``, in insertion order."""
        groups: dict[str, dict[str, Any]] = {}
        head = prefix + "."
        for key, value in self.values.items():
            if key.startswith(head):
                rest = key[len(head):]
                if "." in rest:
                    name, sub = rest.split(".", 1)
                    groups.setdefault(name, {})[sub] = value
        return groups


class Schema:
    """The full parameter set of one node."""

    def __init__(self, node_name: str, params: Iterable[Param]) -> None:
        self.node_name = node_name
        self.params: dict[str, Param] = {}
        for param in params:
            if param.name in self.params:
                raise ValueError(f"duplicate parameter {param.name}")
            self.params[param.name] = param

    def qualified(self, key: str) -> str:
        """``key`` as errors name it: ``<node>.<key>`` (just ``key`` for a schema without a node name)."""
        return f"{self.node_name}.{key}" if self.node_name else key

    def lookup(self, key: str) -> Param | None:
        if key in self.params:
            return self.params[key]
        for param in self.params.values():
            if param.is_pattern and fnmatch.fnmatchcase(key, param.name) and key.count(".") == param.name.count("."):
                return param
        return None

    def known(self, key: str) -> Param:
        """The parameter of ``key``; a key the schema does not know (a typo) is a ConfigError naming it."""
        param = self.lookup(key)
        if param is None:
            raise ConfigError(self.qualified(key), f"unknown parameter; known: {', '.join(sorted(self.params))}")
        return param

    def validate(self, values: Mapping[str, Any]) -> ParamSnapshot:
        """Check ``values`` (flat ``a.b.c`` keys) against the schema; fill in defaults."""
        result: dict[str, Any] = {}
        for key, value in values.items():
            if key in ROS_BUILTIN_PARAMS:
                continue
            result[key] = self.known(key).coerce(self.qualified(key), value)
        for name, param in self.params.items():
            if param.is_pattern or name in result:
                continue
            if param.required:
                raise ConfigError(self.qualified(name), "is required")
            result[name] = param.coerce(self.qualified(name), param.default)
        return ParamSnapshot(dict(result))

    def declare(self, node: Any) -> ParamSnapshot:
        """Declare every parameter on an rclpy node (read-only, with its description) and return the
        validated snapshot.

        Values come from the node's overrides (``--params-file``, ``-p``, ``parameter_overrides=``);
        keys in the overrides that the schema does not know raise ConfigError. Each parameter is
        declared with its value in the schema's type (``ignore_override``): ``-p node.gain:=100`` is an
        INTEGER override of a DOUBLE parameter, YAML ``[]`` an untyped (NOT_SET) one.
        """
        from rcl_interfaces.msg import ParameterDescriptor

        raw: dict[str, Any] = {}
        for key, value in node_overrides(node).items():
            if key in ROS_BUILTIN_PARAMS:
                continue
            is_list = self.known(key).kind.endswith("[]")  # a key the schema does not know (a typo) raises here
            raw[key] = [] if value is None and is_list else _from_ros(value)
        names = [n for n in self.params if not self.params[n].is_pattern] + [
            k for k in raw if self.params.get(k) is None
        ]
        for name in names:
            param = self.lookup(name)
            assert param is not None
            descriptor = ParameterDescriptor(description=param.description, read_only=True)
            value = raw.get(name, param.default)
            declared = node.declare_parameter(name, _ros_value(param, value), descriptor, ignore_override=True)
            raw[name] = declared.value
        return self.validate({k: _from_ros(v) for k, v in raw.items()})

    def defaults_yaml(self) -> dict[str, Any]:
        return {n: p.default for n, p in self.params.items() if not p.is_pattern}


def _ros_value(param: Param, value: Any) -> Any:
    """rclpy infers the parameter type from the value; keep floats floats."""
    if param.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if param.kind == "float[]" and isinstance(value, (list, tuple)):
        return [float(v) for v in value]
    if isinstance(value, tuple):
        return list(value)
    return value


def node_overrides(node: Any) -> dict[str, Any]:
    """The parameter values given to an rclpy node (its ``--params-file`` / ``-p`` arguments and its
    ``parameter_overrides``), by name, before any is declared.

    :meth:`Schema.declare` needs them undeclared: the names of named groups (``task.<name>.*``) and
    mistyped keys are known only from them, and each is declared in the schema's type. rclpy (Jazzy)
    has no public accessor, so this is the one place that reads its private ``Node._parameter_overrides``:
    ``get_parameters_by_prefix`` sees declared parameters only; ``automatically_declare_parameters_from_
    overrides`` declares each override with its own inferred type and fails on a YAML ``[]`` (NOT_SET:
    "Cannot declare a statically typed parameter"); the context's arguments are not exposed.
    """
    overrides = getattr(node, "_parameter_overrides", None)
    if overrides is None:  # a changed rclpy: fail here rather than ignore every given value
        raise RuntimeError("rclpy Node has no _parameter_overrides: cannot read the node's given parameters")
    return {name: parameter.value for name, parameter in overrides.items()}


def _from_ros(value: Any) -> Any:
    if hasattr(value, "tolist"):  # numpy and array.array
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested YAML mapping to flat dotted keys, as ROS 2 parameter files are read."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping):
            flat.update(flatten(value, name))
        else:
            flat[name] = value
    return flat


class _QuotingDumper(yaml.SafeDumper):
    """Quotes every string: rcl's YAML parser reads bare y/n/on/off as booleans (YAML 1.1)."""


_QuotingDumper.add_representer(str, lambda dumper, value: dumper.represent_scalar("tag:yaml.org,2002:str", value,
                                                                                  style='"'))


def write_params_file(document: Mapping[str, Any], path: Path) -> None:
    """A ROS 2 parameter file (``node: {ros__parameters: ...}``) that rcl reads as written."""
    path.write_text(yaml.dump(dict(document), Dumper=_QuotingDumper, sort_keys=False))
