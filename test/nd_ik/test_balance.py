"""The DCM balance feedback (nd_ik.balance): the correction's sign, size, bound, filter and frame change."""

import math

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_common.records import TaskSample
from nd_ik.balance import (
    DcmFeedback,
    DcmFeedbackConfig,
    DifferencedVelocity,
    TiltStatistics,
    divergent_component,
    point_in_level_frame,
    tilt_angle_rad,
    tilt_of,
    yaw_rotation,
)
from nd_ik.config import IkConfig, preflight

COM_HEIGHT_M = 0.8
OMEGA = math.sqrt(9.81 / COM_HEIGHT_M)


def com(position, velocity=(0.0, 0.0, 0.0)):
    return TaskSample("com", np.array(position, float), linear_velocity=np.array(velocity, float))


def feedback(gain=2.0, max_offset_m=0.05, time_constant_s=0.0, velocity_time_constant_s=0.0):
    return DcmFeedback(DcmFeedbackConfig(gain, COM_HEIGHT_M, max_offset_m, time_constant_s, velocity_time_constant_s))


def test_the_dcm_is_the_com_plus_its_velocity_over_omega():
    xi = divergent_component(np.array([0.1, -0.02, 0.7]), np.array([0.3, 0.1, 0.0]), OMEGA)
    np.testing.assert_allclose(xi, [0.1 + 0.3 / OMEGA, -0.02 + 0.1 / OMEGA, 0.7])
    assert DcmFeedbackConfig(1.0, COM_HEIGHT_M, 0.1).omega_per_s == pytest.approx(OMEGA)


def test_on_plan_the_target_is_the_reference():
    reference = com([0.05, 0.1, 0.72], [0.2, -0.1, 0.0])
    target = feedback().correct(reference, com([0.05, 0.1, 0.72], [0.2, -0.1, 0.0]), 5e-3)
    np.testing.assert_allclose(target.position, reference.position)
    np.testing.assert_allclose(target.linear_velocity, reference.linear_velocity)


def test_a_dcm_ahead_of_its_plan_moves_the_target_back_by_gain_times_the_error():
    reference = com([0.0, 0.0, 0.72], [0.1, 0.0, 0.0])
    measured = com([0.004, -0.002, 0.70], [0.13, 0.0, 0.05])  # ahead in x, right in y; z is not corrected
    target = feedback(gain=2.0).correct(reference, measured, 5e-3)
    error = np.array([0.004 + 0.03 / OMEGA, -0.002, 0.0])
    np.testing.assert_allclose(target.position, reference.position - 2.0 * error)


def test_the_offset_is_bounded_and_the_bound_counted():
    balance = feedback(gain=10.0, max_offset_m=0.02)
    target = balance.correct(com([0.0, 0.0, 0.72]), com([0.03, 0.04, 0.72]), 5e-3)
    offset = target.position[:2]
    assert np.linalg.norm(offset) == pytest.approx(0.02)
    np.testing.assert_allclose(offset / np.linalg.norm(offset), [-0.6, -0.8])
    assert balance.statistics()["saturated_samples"] == 1


def test_the_low_pass_moves_the_offset_with_a_consistent_rate():
    balance = feedback(gain=1.0, time_constant_s=0.02)
    reference, measured = com([0.0, 0.0, 0.72]), com([0.01, 0.0, 0.72])
    dt_s, previous = 5e-3, reference.position.copy()
    for k in range(40):
        target = balance.correct(reference, measured, dt_s)
        np.testing.assert_allclose(target.linear_velocity * dt_s, target.position - previous, atol=1e-15)
        previous = target.position.copy()
        if k == 0:  # one step of the exact first-order hold
            assert target.position[0] == pytest.approx(-0.01 * (1.0 - math.exp(-dt_s / 0.02)))
    assert target.position[0] == pytest.approx(-0.01, rel=1e-3)  # settled after 10 time constants


def test_ideal_tracking_of_the_target_makes_the_com_error_decay():
    """e' = -omega (1 + k) / k e (module docstring), integrated with the COM on its target."""
    gain, dt_s = 2.0, 1e-4
    balance, reference = feedback(gain=gain, max_offset_m=1.0), com([0.0, 0.0, 0.72])
    error = 0.01
    rate = -OMEGA * (1.0 + gain) / gain * error
    for _ in range(int(0.1 / dt_s)):
        target = balance.correct(reference, com([error, 0.0, 0.72], [rate, 0.0, 0.0]), dt_s)
        assert target.position[0] == pytest.approx(error, rel=1e-9)  # the target is where the COM is
        error += rate * dt_s
        rate = -OMEGA * (1.0 + gain) / gain * error
    assert error == pytest.approx(0.01 * math.exp(-OMEGA * (1.0 + gain) / gain * 0.1), rel=1e-2)


def test_the_measured_velocity_is_low_passed_before_it_enters_the_dcm():
    balance, dt_s, tau_s = feedback(gain=1.0, max_offset_m=1.0, velocity_time_constant_s=0.05), 5e-3, 0.05
    reference = com([0.0, 0.0, 0.72])
    balance.correct(reference, com([0.0, 0.0, 0.72]), dt_s)  # the filter starts at rest
    target = balance.correct(reference, com([0.0, 0.0, 0.72], [0.4, 0.0, 0.0]), dt_s)  # a velocity step
    filtered = 0.4 * (1.0 - math.exp(-dt_s / tau_s))
    assert balance.com_velocity_m_s[0] == pytest.approx(filtered)
    assert target.position[0] == pytest.approx(-filtered / OMEGA)


def test_not_engaged_the_target_is_the_reference_while_the_filter_runs():
    balance = feedback(gain=1.0, velocity_time_constant_s=0.05)
    reference, measured = com([0.0, 0.0, 0.72]), com([0.01, 0.0, 0.72], [0.2, 0.0, 0.0])
    assert balance.correct(reference, measured, 5e-3, engaged=False) is reference
    np.testing.assert_allclose(balance.com_velocity_m_s, [0.2, 0.0, 0.0])
    assert balance.statistics()["samples"] == 0
    assert balance.correct(reference, measured, 5e-3).position[0] < 0.0


def test_a_support_switch_rotates_the_offset_into_the_new_foot():
    balance = feedback(gain=1.0)
    balance.correct(com([0.0, 0.0, 0.72]), com([0.01, 0.0, 0.72]), 5e-3)
    yaw = math.radians(10.0)
    rotation = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0.0, 0.0, 1.0]])
    balance.rebase(rotation)
    np.testing.assert_allclose(balance.offset_m, [-0.01 * math.cos(yaw), -0.01 * math.sin(yaw), 0.0])


@pytest.mark.parametrize(("key", "value"), [("gain", -1.0), ("com_height_m", 0.0), ("max_offset_m", math.nan),
                                            ("time_constant_s", -0.1),
                                            ("velocity_time_constant_s", math.inf)])
def test_a_bad_setting_is_named(key, value):
    values = {"gain": 1.0, "com_height_m": COM_HEIGHT_M, "max_offset_m": 0.02, "time_constant_s": 0.0,
              "velocity_time_constant_s": 0.0, key: value}
    with pytest.raises(ConfigError) as caught:
        DcmFeedbackConfig(**values)
    assert caught.value.key == f"balance.{key}"


def test_the_node_parameters_build_the_feedback_and_reject_a_robot_without_a_com_task():
    config = IkConfig.from_params({"balance.enabled": True, "balance.gain": 1.5, "balance.max_offset_m": 0.01})
    assert config.balance.feedback_config() == DcmFeedbackConfig(1.5, 0.8, 0.01, 0.02, 0.0)
    assert config.balance.measurement == "base_pose"
    with pytest.raises(ConfigError) as caught:
        IkConfig.from_params({"balance.measurement": "imu"})
    assert caught.value.key == "nd_ik.balance.measurement"
    with pytest.raises(ConfigError) as caught:
        IkConfig.from_params({"balance.gain": -1.0})
    assert caught.value.key == "nd_ik.balance.gain"
    with pytest.raises(ConfigError) as caught:
        preflight(config)  # the default task set is a plain task list, no COM
    assert caught.value.key == "nd_ik.balance.enabled"


def rotation_xyz(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw),
                              math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_the_level_frame_keeps_the_foot_heading_and_drops_its_tilt():
    tilted = rotation_xyz(0.1, -0.2, 0.7)  # a foot rolled and pitched on a sole edge, heading 0.7 rad
    np.testing.assert_allclose(yaw_rotation(tilted), rotation_xyz(0.0, 0.0, 0.7), atol=1e-12)
    origin = np.array([1.0, 2.0, 0.05])
    com_world = origin + rotation_xyz(0.0, 0.0, 0.7) @ np.array([0.03, -0.01, 0.8])
    np.testing.assert_allclose(point_in_level_frame(com_world, tilted, origin), [0.03, -0.01, 0.8], atol=1e-12)


def test_the_differenced_velocity_needs_two_samples_and_restarts_after_a_reset():
    rate = DifferencedVelocity()
    assert rate.update(np.array([0.0, 0.0, 0.8]), 5e-3) is None
    np.testing.assert_allclose(rate.update(np.array([1e-3, -5e-4, 0.8]), 5e-3), [0.2, -0.1, 0.0])
    rate.reset()
    assert rate.update(np.array([0.5, 0.0, 0.8]), 5e-3) is None


def test_the_tilt_is_the_foot_rotation_without_its_heading():
    heading, tilt_rotation = rotation_xyz(0.0, 0.0, 0.7), rotation_xyz(0.05, -0.03, 0.0)
    foot = heading @ tilt_rotation  # a foot rolled and pitched on a sole edge
    np.testing.assert_allclose(tilt_of(foot), tilt_rotation, atol=1e-12)
    assert tilt_angle_rad(tilt_of(heading)) == pytest.approx(0.0, abs=1e-7)
    roll_only = rotation_xyz(0.05, 0.0, 0.0)
    assert tilt_angle_rad(tilt_of(heading @ roll_only)) == pytest.approx(0.05, abs=1e-9)


def test_the_tilt_statistics_are_in_degrees():
    stats = TiltStatistics()
    assert stats.statistics() == {"support_tilt_rms_deg": 0.0, "support_tilt_max_deg": 0.0}
    for angle in (math.radians(3.0), math.radians(4.0)):
        stats.add(angle)
    assert stats.statistics()["support_tilt_max_deg"] == pytest.approx(4.0)
    assert stats.statistics()["support_tilt_rms_deg"] == pytest.approx(math.sqrt(12.5))
