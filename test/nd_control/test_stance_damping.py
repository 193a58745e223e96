"""Stance damping: extra damping on a foot's joints only while that foot touches, ramped in and out."""

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_control.config import ControlParams, make_controller
from nd_control.controller import ControlError
from nd_control.stance_damping import StanceDamping
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

NAMES = ("joint1", "joint2", "joint3")


def test_damps_only_the_joints_of_feet_on_the_ground_with_a_ramp():
    damping = StanceDamping(NAMES, {"l_foot": ["joint1"], "r_foot": ["joint3"]}, [100.0, 40.0], ramp_s=0.1)
    qdot, qdot_d = np.array([1.0, 1.0, -2.0]), np.array([0.5, 0.0, 0.0])
    assert np.array_equal(damping.torques(qdot, qdot_d), np.zeros(3))  # nothing touches yet
    damping.update_contacts(0.0, {"l_foot": True, "r_foot": False})
    damping.update_contacts(0.05, {"l_foot": True, "r_foot": False})
    assert np.allclose(damping.torques(qdot, qdot_d), [0.5 * 100.0 * -0.5, 0.0, 0.0])  # half way up the ramp
    damping.update_contacts(0.2, {"l_foot": True, "r_foot": True})
    assert np.allclose(damping.torques(qdot, qdot_d), [-50.0, 0.0, 80.0])  # left full, right full after 0.15 s
    damping.update_contacts(0.25, {"l_foot": False, "r_foot": True})
    assert np.allclose(damping.torques(qdot, qdot_d), [-25.0, 0.0, 80.0])  # left ramps out


def test_bad_joints_and_gains_are_clear_errors():
    with pytest.raises(ControlError, match="controlled joint"):
        StanceDamping(NAMES, {"l_foot": ["ankle"]}, [1.0])
    with pytest.raises(ControlError, match="each joint once"):
        StanceDamping(NAMES, {"l_foot": ["joint1"], "r_foot": ["joint1"]}, [1.0])
    with pytest.raises(ControlError, match="kd"):
        StanceDamping(NAMES, {"l_foot": ["joint1", "joint2"]}, [1.0, 2.0, 3.0])


@pytest.fixture(scope="module")
def model():
    return RobotModel(THREE_LINK_URDF)


def test_the_factory_attaches_it_to_any_law_and_it_adds_to_the_efforts(model):
    values = {"stance_damping.left_joints": ["joint2"], "stance_damping.kd": [10.0], "stance_damping.ramp_s": 0.0}
    for kind in ("pd", "nac"):
        plain = make_controller(ControlParams.from_params({"controller.type": kind}), model, NAMES)
        damped = make_controller(ControlParams.from_params({"controller.type": kind, **values}), model, NAMES)
        assert plain.stance_damping is None and damped.uses_contacts
        damped.update_contacts(0.0, {"l_foot": True})
        q, qdot = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.5, 0.0])
        args = (0.0, q, qdot, q, np.zeros(3), np.zeros(3))
        assert np.allclose(damped.compute(*args) - plain.compute(*args), [0.0, -5.0, 0.0])


def test_a_bad_joint_names_the_key(model):
    with pytest.raises(ConfigError, match="stance_damping"):
        make_controller(ControlParams.from_params({"stance_damping.right_joints": ["nope"]}), model, NAMES)


def test_single_support_only_leaves_both_feet_undamped_in_double_support():
    damping = StanceDamping(NAMES, {"l_foot": ["joint1"], "r_foot": ["joint3"]}, [10.0], ramp_s=0.0,
                            single_support_only=True)
    damping.update_contacts(0.0, {"l_foot": True, "r_foot": True})
    assert damping.weights == {"l_foot": 0.0, "r_foot": 0.0}
    damping.update_contacts(0.1, {"l_foot": True, "r_foot": False})
    assert damping.weights == {"l_foot": 1.0, "r_foot": 0.0}


def test_with_a_full_load_the_weight_follows_the_measured_normal_force_not_the_flag():
    damping = StanceDamping(NAMES, {"l_foot": ["joint1"], "r_foot": ["joint3"]}, [10.0], ramp_s=0.0,
                            full_load_n=800.0)
    # the rear foot still flagged down but nearly unloaded; the front one carrying the body
    damping.update_contacts(0.0, {"l_foot": True, "r_foot": True}, {"l_foot": 40.0, "r_foot": 1200.0})
    assert damping.weights == {"l_foot": 0.05, "r_foot": 1.0}
    # a flickering flag under load changes nothing; a missing or non-finite force counts as no load
    damping.update_contacts(0.001, {"l_foot": False, "r_foot": False}, {"l_foot": 400.0, "r_foot": float("nan")})
    assert damping.weights == {"l_foot": 0.5, "r_foot": 0.0}
    damping.update_contacts(0.002, {"l_foot": True})
    assert damping.weights == {"l_foot": 0.0, "r_foot": 0.0}


def test_with_a_full_load_the_ramp_still_limits_the_rate():
    damping = StanceDamping(NAMES, {"l_foot": ["joint1"]}, [10.0], ramp_s=0.1, full_load_n=100.0)
    damping.update_contacts(0.0, {"l_foot": True}, {"l_foot": 100.0})
    damping.update_contacts(0.02, {"l_foot": True}, {"l_foot": 100.0})
    assert damping.weights["l_foot"] == pytest.approx(0.2)


def test_a_negative_full_load_is_refused_naming_the_key(model):
    with pytest.raises(ConfigError, match="full_load_n"):
        ControlParams.from_params({"stance_damping.full_load_n": -1.0})
