import pytest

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


def declared_from_file(tmp_path, node_name: str, file_text: str, params: list[Param]):
    """The snapshot an NdNode declares for ``params`` when its parameter file holds ``file_text``."""
    import rclpy

    from nd_common.node import NdNode

    params_file = tmp_path / "params.yaml"
    params_file.write_text(file_text)
    context = rclpy.Context()
    rclpy.init(args=["test", "--ros-args", "--params-file", str(params_file)], context=context)
    try:
        node = NdNode(node_name, params, context=context)
        node.destroy_node()
        return node.params
    finally:
        rclpy.try_shutdown(context=context)


def test_an_empty_yaml_list_declares_as_an_empty_list(tmp_path):
    """rclpy reads `[]` from a parameter file as an untyped (NOT_SET) override, which it cannot declare."""
    params = declared_from_file(tmp_path, "empty_lists", "/**:\n  ros__parameters:\n    names: []\n    gains: []\n",
                                [Param("names", ["a"], "names", kind="str[]"), Param("gains", [1.0], "gains", kind="float[]")])
    assert params["names"] == [] and params["gains"] == []


def test_an_integer_for_a_float_parameter_declares_as_a_float(tmp_path):
    """`-p node.timeout_s:=120` writes an integer into the parameter file; rclpy would refuse it for a DOUBLE."""
    params = declared_from_file(tmp_path, "int_floats", "/**:\n  ros__parameters:\n    timeout_s: 120\n    gains: [1, 2]\n",
                                [Param("timeout_s", 10.0, "timeout"), Param("gains", [1.0], "gains")])
    assert params["timeout_s"] == 120.0 and isinstance(params["timeout_s"], float)
    assert params["gains"] == [1.0, 2.0]
