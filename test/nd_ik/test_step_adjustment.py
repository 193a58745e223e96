"""Step adjustment (nd_ik.step_adjustment): the landing command's deadband, gain and bounds, the offset's
hold on the ground and its filter, and the hand-over at the support switch."""

import math

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_common.records import TaskSample
from nd_ik.config import IkConfig
from nd_ik.step_adjustment import StepAdjustment, StepAdjustmentConfig, landing_command

DT_S = 0.005


def config(**changes) -> StepAdjustmentConfig:
    values = {"gain": 2.0, "deadband_m": 0.03, "max_forward_m": 0.10, "max_backward_m": 0.05,
              "max_outward_m": 0.12, "max_inward_m": 0.02, "lifted_height_m": 0.01, "time_constant_s": 0.0,
              "com_return_time_constant_s": 0.5, "max_speed_m_s": 100.0, "return_speed_m_s": 100.0}
    return StepAdjustmentConfig(**{**values, **changes})


def swing(x=0.2, y=-0.27, z=0.0, velocity=(0.0, 0.0, 0.0)) -> TaskSample:
    return TaskSample("swing_foot", np.array([x, y, z]), linear_velocity=np.array(velocity, float))


def test_an_error_within_the_deadband_moves_nothing_and_beyond_it_the_excess_times_the_gain():
    assert not landing_command(np.array([0.02, -0.02, 0.0]), -1.0, config()).any()  # |e| = 0.028 < 0.03
    error = np.array([0.03, -0.04, 0.0])  # |e| = 0.05: excess 0.02 along e
    np.testing.assert_allclose(landing_command(error, -1.0, config()), 2.0 * 0.02 * np.array([0.6, -0.8, 0.0]))


@pytest.mark.parametrize(("error", "side", "expected"), [
    ((0.5, 0.0), -1.0, (0.10, 0.0)),     # forward bound
    ((-0.5, 0.0), -1.0, (-0.05, 0.0)),   # backward bound
    ((0.0, -0.5), -1.0, (0.0, -0.12)),   # a right swing foot steps out to the right up to the outward bound
    ((0.0, 0.5), -1.0, (0.0, 0.02)),     # ... and in towards the left support foot up to the inward one
    ((0.0, 0.5), 1.0, (0.0, 0.12)),      # a left swing foot: outward is +y
    ((0.0, -0.5), 1.0, (0.0, -0.02)),
])
def test_the_landing_is_bounded_along_the_swing_foots_axes(error, side, expected):
    command = landing_command(np.array([*error, 0.0]), side, config(deadband_m=0.0))
    np.testing.assert_allclose(command[:2], expected)
    assert command[2] == 0.0


def test_the_offset_moves_only_while_the_foot_is_lifted_and_is_added_with_its_rate():
    adjustment = StepAdjustment(config(time_constant_s=0.05))
    error = np.array([0.0, -0.08, 0.0])  # command: 2 (0.08 - 0.03) = 0.10 to the right
    on_ground = adjustment.adjust(swing(z=0.0), error, DT_S)  # the step's first sample: the ground height
    assert not adjustment.offset_m.any() and on_ground.position[1] == -0.27
    assert adjustment.adjust(swing(z=0.005), error, DT_S).position[1] == -0.27  # below the lifted height
    lifted = adjustment.adjust(swing(z=0.03, velocity=(0.1, 0.0, 0.2)), error, DT_S)
    alpha = 1.0 - math.exp(-DT_S / 0.05)  # the first-order hold of u_f' = (u - u_f) / tau
    assert lifted.position[1] == pytest.approx(-0.27 - alpha * 0.10)
    np.testing.assert_allclose(lifted.linear_velocity, [0.1, -alpha * 0.10 / DT_S, 0.2])
    for _ in range(200):
        lifted = adjustment.adjust(swing(z=0.03), error, DT_S)
    assert lifted.position[1] == pytest.approx(-0.37)
    held = adjustment.adjust(swing(z=0.002), np.zeros(3), DT_S)  # landed: the command is 0, the offset holds
    assert held.position[1] == pytest.approx(-0.37) and held.linear_velocity[1] == 0.0


def test_the_landing_follows_the_steps_largest_command_at_a_bounded_speed():
    adjustment = StepAdjustment(config(max_speed_m_s=0.5))
    adjustment.adjust(swing(z=0.0), None, DT_S)
    for _ in range(4):
        moved = adjustment.adjust(swing(z=0.05), np.array([0.0, -0.08, 0.0]), DT_S)  # command 0.10 to the right
    assert moved.position[1] == pytest.approx(-0.27 - 4 * 0.5 * DT_S)
    assert moved.linear_velocity[1] == pytest.approx(-0.5)
    for _ in range(40):  # the measured error shrinks back (the swing leg's own motion): the landing stays latched
        moved = adjustment.adjust(swing(z=0.05), np.array([0.0, -0.035, 0.0]), DT_S)
    assert moved.position[1] == pytest.approx(-0.37)
    adjustment.switch_support(np.eye(3), 14.1)  # a new step starts from no command


def test_the_old_support_foot_returns_to_its_plan_at_the_return_speed():
    adjustment = StepAdjustment(config(max_speed_m_s=100.0, return_speed_m_s=0.25))
    adjustment.adjust(swing(z=0.0), None, DT_S)
    adjustment.adjust(swing(z=0.05), np.array([0.0, -0.08, 0.0]), DT_S)  # landing 0.10 m farther right
    adjustment.switch_support(np.eye(3), 14.1)
    adjustment.adjust(swing(x=-0.2, y=0.27, z=0.0), np.zeros(3), DT_S)
    lifted = adjustment.adjust(swing(x=-0.2, y=0.27, z=0.04), np.zeros(3), DT_S)
    assert lifted.position[1] == pytest.approx(0.27 + 0.10 - 0.25 * DT_S)
    assert lifted.linear_velocity[1] == pytest.approx(-0.25)


def test_a_foot_measured_on_the_ground_is_not_moved_though_its_target_is_still_up():
    adjustment = StepAdjustment(config())
    error = np.array([0.0, -0.08, 0.0])
    adjustment.adjust(swing(z=0.0), None, DT_S)
    assert adjustment.adjust(swing(z=0.03), error, DT_S, measured_height_m=0.004).position[1] == -0.27  # early touchdown
    assert adjustment.adjust(swing(z=0.03), error, DT_S, measured_height_m=0.02).position[1] == pytest.approx(-0.37)


def test_without_a_measured_error_the_offset_holds():
    adjustment = StepAdjustment(config())
    adjustment.adjust(swing(z=0.0), None, DT_S)
    adjustment.adjust(swing(z=0.05), np.array([0.0, -0.08, 0.0]), DT_S)
    assert adjustment.offset_m[1] == pytest.approx(-0.10)
    assert adjustment.adjust(swing(z=0.05), None, DT_S).position[1] == pytest.approx(-0.37)


def test_at_the_switch_the_old_support_foot_keeps_its_place_until_it_lifts_then_returns_to_its_plan():
    adjustment = StepAdjustment(config())
    adjustment.adjust(swing(z=0.0), None, DT_S)
    adjustment.adjust(swing(z=0.05), np.array([0.0, -0.08, 0.0]), DT_S)  # landing 0.10 m farther right
    yaw = math.radians(10.0)
    rotation_new_from_old = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0],
                                      [0.0, 0.0, 1.0]])
    adjustment.switch_support(rotation_new_from_old, 14.1)
    np.testing.assert_allclose(adjustment.offset_m, -(rotation_new_from_old @ [0.0, -0.10, 0.0]))
    assert adjustment.adjusted_steps[-1]["landing_offset_m"] == pytest.approx([0.0, -0.10])
    # the new swing foot (the old support, left of the new one) on the ground: held at -R delta
    planned = swing(x=-0.2, y=0.27, z=0.0)
    np.testing.assert_allclose(adjustment.adjust(planned, np.zeros(3), DT_S).position,
                               planned.position + adjustment.offset_m)
    lifted = adjustment.adjust(swing(x=-0.2, y=0.27, z=0.04), np.zeros(3), DT_S)  # tau 0: at the command, 0
    np.testing.assert_allclose(lifted.position, [-0.2, 0.27, 0.04])
    assert adjustment.statistics()["largest_landing_offset_m"] == pytest.approx(0.10)


def test_after_an_adjusted_step_the_com_target_starts_where_the_old_frame_had_it_and_returns_to_the_plan():
    adjustment = StepAdjustment(config(com_return_time_constant_s=0.5))
    planned_com = TaskSample("com", np.array([0.0, 0.13, 0.86]))
    assert adjustment.shift_com(planned_com, DT_S) is planned_com  # nothing to carry before a switch
    adjustment.adjust(swing(z=0.0), None, DT_S)
    adjustment.adjust(swing(z=0.05), np.array([0.0, -0.08, 0.0]), DT_S)
    # the old frame's COM target, seen from the new foot: the plan in the new frame minus the landing offset
    adjustment.switch_support(np.eye(3), 14.1)
    first = adjustment.shift_com(planned_com, DT_S)
    decay = math.exp(-DT_S / 0.5)
    np.testing.assert_allclose(first.position, planned_com.position + decay * np.array([0.0, 0.10, 0.0]))
    np.testing.assert_allclose(first.linear_velocity, [0.0, (decay - 1.0) * 0.10 / DT_S, 0.0])
    for _ in range(2000):  # 10 s = 20 tau
        last = adjustment.shift_com(planned_com, DT_S)
    np.testing.assert_allclose(last.position, planned_com.position, atol=1e-9)
    adjustment.adjust(swing(x=-0.2, y=0.27, z=0.0), np.zeros(3), DT_S)
    adjustment.adjust(swing(x=-0.2, y=0.27, z=0.04), np.zeros(3), DT_S)  # the next step returned to its plan
    adjustment.switch_support(np.eye(3), 24.1)  # so it carries nothing new
    assert adjustment.shift_com(planned_com, DT_S) is planned_com


@pytest.mark.parametrize("key", ["gain", "deadband_m", "max_inward_m", "time_constant_s"])
def test_a_bad_setting_is_named(key):
    with pytest.raises(ConfigError) as caught:
        config(**{key: -1.0 if key != "gain" else math.nan})
    assert caught.value.key == f"step_adjustment.{key}"


def test_the_node_parameters_build_it_and_refuse_it_without_the_balance_feedback():
    params = IkConfig.from_params({"task_set": "humanoid", "balance.enabled": True, "step_adjustment.enabled": True,
                                   "step_adjustment.gain": 1.5})
    assert params.step_adjustment.adjustment_config() == config(gain=1.5, deadband_m=0.02, max_inward_m=0.05,
                                                                       time_constant_s=0.01, max_speed_m_s=0.5,
                                                                       return_speed_m_s=0.25)
    without_balance = IkConfig.from_params({"task_set": "humanoid", "step_adjustment.enabled": True})
    with pytest.raises(ConfigError) as caught:
        without_balance.step_adjustment.check(without_balance.balance)
    assert caught.value.key == "nd_ik.step_adjustment.enabled"
