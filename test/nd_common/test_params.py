from collections.abc import Mapping
from dataclasses import dataclass

import pytest

from nd_common.config_records import ConfigRecord, named_groups, setting
from nd_common.errors import ConfigError
from nd_common.params import Param, Schema, flatten


def schema():
    return Schema("ctrl", [
        Param("kp", 100.0, "proportional gain", minimum=0.0),
        Param("controller", "pd", "which controller", choices=("pd", "ct", "nac")),
        Param("joints", ["a", "b"], "joint order"),
        Param("gains.kv", [1.0, 2.0], "per joint", length=2),
        Param("networks.*.hidden", 10, "hidden units", minimum=1),
    ])


def test_defaults_and_coercion():
    snap = schema().validate({"kp": 5, "networks.leg.hidden": 8})
    assert snap["kp"] == 5.0 and isinstance(snap["kp"], float)
    assert snap["controller"] == "pd"
    assert snap.group("networks") == {"leg": {"hidden": 8}}


@pytest.mark.parametrize("values, key", [
    ({"kpp": 1.0}, "ctrl.kpp"),
    ({"kp": -1.0}, "ctrl.kp"),
    ({"kp": "x"}, "ctrl.kp"),
    ({"controller": "lqr"}, "ctrl.controller"),
    ({"gains.kv": [1.0]}, "ctrl.gains.kv"),
    ({"networks.leg.hidden": 0}, "ctrl.networks.leg.hidden"),
    ({"networks.leg.size": 3}, "ctrl.networks.leg.size"),
    ({"kp": float("nan")}, "ctrl.kp"),
])
def test_bad_values_name_the_key(values, key):
    with pytest.raises(ConfigError) as info:
        schema().validate(values)
    assert info.value.key == key
    assert key in str(info.value)


def test_flatten_nested_yaml():
    assert flatten({"a": {"b": 1, "c": {"d": [1, 2]}}, "e": "x"}) == {"a.b": 1, "a.c.d": [1, 2], "e": "x"}


@dataclass(frozen=True)
class Lists(ConfigRecord):
    names: tuple[str, ...] = setting(["a"], "names", kind="str[]")
    gains: tuple[float, ...] = setting([1.0], "gains", kind="float[]")


@dataclass(frozen=True)
class Floats(ConfigRecord):
    timeout_s: float = setting(10.0, "timeout")
    gains: tuple[float, ...] = setting([1.0], "gains")


@dataclass(frozen=True)
class Member(ConfigRecord):
    size: int = setting(1, "size")


@dataclass(frozen=True)
class Groups(ConfigRecord):
    group: Mapping[str, Member] = named_groups(Member)


def declared_from_file(tmp_path, node_name: str, file_text: str, config: type[ConfigRecord]):
    """The record an NdNode reads for ``config`` when its parameter file holds ``file_text``, and whether
    every parameter was declared read-only."""
    import rclpy

    from nd_common.node import NdNode

    params_file = tmp_path / "params.yaml"
    params_file.write_text(file_text)
    context = rclpy.Context()
    rclpy.init(args=["test", "--ros-args", "--params-file", str(params_file)], context=context)
    try:
        node = NdNode(node_name, config, context=context)
        read_only = all(node.describe_parameter(p.name).read_only for p in config.params() if not p.is_pattern)
        node.destroy_node()
        return node.config, read_only
    finally:
        rclpy.try_shutdown(context=context)


def test_an_empty_yaml_list_declares_as_an_empty_list(tmp_path):
    """rclpy reads `[]` from a parameter file as an untyped (NOT_SET) override, which it cannot declare."""
    config, read_only = declared_from_file(tmp_path, "empty_lists",
                                           "/**:\n  ros__parameters:\n    names: []\n    gains: []\n", Lists)
    assert config == Lists(names=(), gains=()) and read_only


def test_an_integer_for_a_float_parameter_declares_as_a_float(tmp_path):
    """`-p node.timeout_s:=120` writes an integer into the parameter file; rclpy would refuse it for a DOUBLE."""
    config, read_only = declared_from_file(tmp_path, "int_floats",
                                           "/**:\n  ros__parameters:\n    timeout_s: 120\n    gains: [1, 2]\n", Floats)
    assert config.timeout_s == 120.0 and isinstance(config.timeout_s, float)
    assert config.gains == (1.0, 2.0) and read_only


def test_named_groups_and_typos_come_from_the_parameter_file(tmp_path):
    """The names of a named group (``group.<name>.*``) and a mistyped key are known only from the node's
    overrides (nd_common.params.node_overrides), never declared before they are read."""
    config, _ = declared_from_file(tmp_path, "groups", "/**:\n  ros__parameters:\n    group:\n      left:\n"
                                   "        size: 2\n", Groups)
    assert dict(config.group) == {"left": Member(size=2)}
    with pytest.raises(ConfigError) as info:
        declared_from_file(tmp_path, "typo", "/**:\n  ros__parameters:\n    group_size: 2\n", Groups)
    assert info.value.key == "typo.group_size"
