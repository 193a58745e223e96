"""Configuration records: the schema and its defaults derive from the record, values are validated once."""

from collections.abc import Mapping
from dataclasses import FrozenInstanceError, dataclass

import numpy as np
import pytest

from nd_common import params as params_module
from nd_common.config_records import ConfigRecord, JointValues, joint_values, named_groups, nested, setting
from nd_common.errors import ConfigError


def _positive(value: float) -> str | None:
    return None if value > 0 else f"must be > 0, got {value!r}"


@dataclass(frozen=True)
class Limb(ConfigRecord):
    joints: tuple[str, ...] = setting([], "joints of the limb", kind="str[]", required=True)
    hidden: int | None = setting(None, "neurons; default: the arm's", kind="int", minimum=1)


@dataclass(frozen=True)
class Gains(ConfigRecord):
    rate: float = setting(2.0, "a rate", check=_positive)
    lam: JointValues = joint_values([5.0], "per joint", name="lambda", item_check=_positive)


@dataclass(frozen=True)
class Arm(ConfigRecord):
    NODE = "arm"

    mode: str = setting("fast", "how", choices=("fast", "slow"))
    offsets: tuple[float, ...] = setting([0.0, 1.0], "offsets", length=2)
    gains: Gains = nested(Gains)
    flat: Gains = nested(Gains, name="")
    limbs: Mapping[str, Limb] = named_groups(Limb)


def test_the_schema_and_its_defaults_derive_from_the_record():
    by_name = {p.name: p for p in Arm.params()}
    assert list(by_name) == ["mode", "offsets", "gains.rate", "gains.lambda", "gains.lambda.*", "rate", "lambda",
                             "lambda.*", "limbs.*.joints", "limbs.*.hidden"]
    assert by_name["mode"].default == "fast" and by_name["mode"].choices == ("fast", "slow")
    assert by_name["offsets"].default == [0.0, 1.0] and by_name["offsets"].kind == "float[]"
    assert by_name["gains.lambda"].default == [5.0] and by_name["gains.lambda.*"].check is _positive
    assert all(p.description for p in by_name.values())
    record = Arm.from_params({})
    defaults = Arm.schema().validate({})
    assert record.mode == defaults["mode"] and record.offsets == tuple(defaults["offsets"])
    assert record.gains.rate == defaults["gains.rate"] == Gains().rate == 2.0
    assert record.limbs == {}


def test_from_params_returns_the_typed_frozen_record():
    record = Arm.from_params({"mode": "slow", "offsets": [1, 2], "gains.rate": 3, "rate": 4.0,
                              "limbs.left.joints": ["a", "b"], "limbs.right.joints": ["c"], "limbs.right.hidden": 4})
    assert record.mode == "slow" and record.offsets == (1.0, 2.0) and isinstance(record.gains.rate, float)
    assert record.gains.rate == 3.0 and record.flat.rate == 4.0
    assert list(record.limbs) == ["left", "right"]  # configuration order
    assert record.limbs["left"] == Limb(("a", "b"), None) and record.limbs["right"].hidden == 4
    with pytest.raises(FrozenInstanceError):
        record.mode = "fast"  # type: ignore[misc]


@pytest.mark.parametrize("values, key", [
    ({"mdoe": "slow"}, "arm.mdoe"),
    ({"mode": "medium"}, "arm.mode"),
    ({"offsets": [1.0]}, "arm.offsets"),
    ({"gains.rate": 0.0}, "arm.gains.rate"),
    ({"gains.lambda.elbow": -1.0}, "arm.gains.lambda.elbow"),
    ({"limbs.left.hidden": 0, "limbs.left.joints": ["a"]}, "arm.limbs.left.hidden"),
    ({"limbs.left.hidden": 3}, "limbs.left.joints"),
    ({"limbs.left.size": 3}, "arm.limbs.left.size"),
])
def test_a_bad_key_is_named(values, key):
    with pytest.raises(ConfigError) as error:
        Arm.from_params(values)
    assert error.value.key == key


def test_values_are_validated_once(monkeypatch):
    calls = []
    coerce = params_module.Param.coerce

    def counting(self, key, value):
        calls.append(key)
        return coerce(self, key, value)

    monkeypatch.setattr(params_module.Param, "coerce", counting)
    Arm.from_params({"gains.rate": 3.0, "limbs.left.joints": ["a"]})
    assert sorted(calls) == sorted(set(calls))  # every key once
    assert "arm.gains.rate" in calls and "arm.limbs.left.joints" in calls


def test_per_joint_values_as_a_list_or_a_map():
    joints = ("j1", "j2", "j3")
    assert np.array_equal(Arm.from_params({}).gains.lam.for_joints(joints), [5.0, 5.0, 5.0])
    assert np.array_equal(Arm.from_params({"gains.lambda": [1, 2, 3]}).gains.lam.for_joints(joints), [1, 2, 3])
    by_name = Arm.from_params({"gains.lambda.j3": 3.0, "gains.lambda.j1": 1.0, "gains.lambda.j2": 2.0})
    assert np.array_equal(by_name.gains.lam.for_joints(joints), [1.0, 2.0, 3.0])
    with pytest.raises(ConfigError, match=r"gains\.lambda\.j3.*missing"):
        Arm.from_params({"gains.lambda.j1": 1.0, "gains.lambda.j2": 2.0}).gains.lam.for_joints(joints)
    with pytest.raises(ConfigError, match=r"gains\.lambda\.j4.*not a controlled joint"):
        Arm.from_params({f"gains.lambda.{j}": 1.0 for j in (*joints, "j4")}).gains.lam.for_joints(joints)
    with pytest.raises(ConfigError, match=r"gains\.lambda.*expected 1 or 3"):
        Arm.from_params({"gains.lambda": [1.0, 2.0]}).gains.lam.for_joints(joints)
    with pytest.raises(ConfigError, match=r"both as a list and as a map"):
        Arm.from_params({"gains.lambda": [2.0], **{f"gains.lambda.{j}": 1.0 for j in joints}}).gains.lam.for_joints(
            joints)


def test_a_field_without_parameter_metadata_is_refused():
    @dataclass(frozen=True)
    class Bad(ConfigRecord):
        plain: int = 3

    with pytest.raises(TypeError, match="plain"):
        Bad.params()
