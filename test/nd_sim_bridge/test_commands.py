import math

import numpy as np
import pytest

from nd_sim_bridge.commands import CommandValidator, Rejection

JOINTS = ("joint1", "joint2", "joint3")


def test_joint_state_commands_are_reordered_by_name():
    validator = CommandValidator(JOINTS)
    efforts = validator.from_joint_state(["joint3", "joint1", "joint2"], [3.0, 1.0, 2.0])
    assert np.allclose(efforts, [1.0, 2.0, 3.0])
    assert validator.accepted == 1 and validator.rejected_total == 0


@pytest.mark.parametrize("names, efforts, reason", [
    (JOINTS, [1.0, math.nan, 0.0], "non_finite"),
    (JOINTS, [1.0, math.inf, 0.0], "non_finite"),
    (JOINTS, [1.0, 2.0], "wrong_length"),
    (("joint1", "joint2", "elbow"), [1.0, 2.0, 3.0], "unknown_joint"),
    (("joint1", "joint2"), [1.0, 2.0], "missing_joint"),
    (("joint1", "joint1", "joint2"), [1.0, 2.0, 3.0], "duplicate_joint"),
])
def test_bad_joint_state_commands_are_rejected_and_counted(names, efforts, reason):
    validator = CommandValidator(JOINTS)
    result = validator.from_joint_state(names, efforts)
    assert isinstance(result, Rejection) and result.reason == reason
    assert validator.rejected[reason] == 1 and validator.accepted == 0


def test_array_commands():
    validator = CommandValidator(JOINTS)
    assert np.allclose(validator.from_array([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0])
    assert validator.from_array([1.0, 2.0]).reason == "wrong_length"
    assert validator.from_array([1.0, float("nan"), 3.0]).reason == "non_finite"
    assert validator.rejected_total == 2


def test_huge_efforts_are_rejected_as_out_of_range():
    validator = CommandValidator(JOINTS, max_abs_effort=1e4)
    assert validator.from_array([1.0, 1e300, 3.0]).reason == "out_of_range"
    assert validator.from_joint_state(JOINTS, [-2e4, 0.0, 0.0]).reason == "out_of_range"
    assert validator.summary() == "out_of_range 2"


def test_commands_stamped_for_another_tick_are_ignored_and_counted():
    validator = CommandValidator(JOINTS)
    assert validator.check_stamp(5, 5) is None  # lock-step: only the current tick
    assert validator.check_stamp(4, 5) == "stale_stamp"
    assert validator.check_stamp(6, 5) == "future_stamp"
    assert validator.check_stamp(3, 5, stale_after_ns=2) is None  # realtime: recent enough
    assert validator.ignored == {"stale_stamp": 1, "future_stamp": 1} and validator.rejected_total == 0
