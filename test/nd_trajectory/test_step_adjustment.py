"""Capture-point step adjustment (nd_trajectory.step_adjustment) and the early touchdown of the support
state machine (ROS-free)."""

import math

import numpy as np
import pytest

from nd_common.dcm import divergent_component, pendulum_omega
from nd_trajectory.dnn import DnnOutput
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.gait import Gait, GaitConfig, SupportStateMachine
from nd_trajectory.step_adjustment import StepAdjuster, StepAdjustmentConfig, landing_offset, shrink
from nd_trajectory.walk import Walk

ADJUST = StepAdjustmentConfig(com_height_m=0.86, deadband_m=0.0, time_constant_s=0.0, freeze_before_touchdown_s=0.0,
                              max_outward_m=1.0, max_inward_m=1.0, max_forward_m=1.0, max_backward_m=1.0)
GAIT = GaitConfig(step_length_m=0.2, swing_height_m=0.05, step_period_s=1.5, double_support_fraction=1 / 3,
                  steps=4, com_height_m=0.86)


def _pendulum(xi0: np.ndarray, p: np.ndarray, omega: float, t: float) -> np.ndarray:
    """The LIPM's DCM on a fixed ZMP p after t (xi' = omega (xi - p))."""
    return p + (xi0 - p) * math.exp(omega * t)


def test_the_offset_lands_the_foot_where_the_error_will_be_at_touchdown():
    """On the pendulum, the DCM error at the planned touchdown is the error now times exp(omega T): the
    landing offset is exactly that difference (unbounded, no deadband)."""
    omega = pendulum_omega(0.86)
    p = np.array([0.0, 0.11])
    planned, pushed = np.array([0.02, 0.05]), np.array([0.03, 0.02])
    remaining = 0.4
    expected = _pendulum(pushed, p, omega, remaining) - _pendulum(planned, p, omega, remaining)
    assert np.allclose(landing_offset(pushed - planned, remaining, "right", ADJUST), expected)


def test_the_offset_has_a_deadband_and_bounds_along_the_feet():
    config = StepAdjustmentConfig(com_height_m=0.86, deadband_m=0.02, max_outward_m=0.15, max_inward_m=0.02,
                                  max_forward_m=0.10, max_backward_m=0.05)
    assert np.array_equal(landing_offset(np.array([0.012, -0.015]), 0.5, "right", config), [0.0, 0.0])
    assert np.allclose(shrink(np.array([0.03, 0.04]), 0.02), [0.018, 0.024])
    # a right swing foot steps out to -y, in to +y only a little; a left one the other way round
    assert landing_offset(np.array([0.0, -0.2]), 0.5, "right", config)[1] == pytest.approx(-0.15)
    assert landing_offset(np.array([0.0, 0.2]), 0.5, "right", config)[1] == pytest.approx(0.02)
    assert landing_offset(np.array([0.0, 0.2]), 0.5, "left", config)[1] == pytest.approx(0.15)
    assert landing_offset(np.array([0.2, 0.0]), 0.5, "left", config)[0] == pytest.approx(0.10)
    assert landing_offset(np.array([-0.2, 0.0]), 0.5, "left", config)[0] == pytest.approx(-0.05)
    with pytest.raises(TrajectoryError, match="gain"):
        StepAdjustmentConfig(com_height_m=0.86, gain=float("nan"))


def test_the_adjuster_holds_in_double_support_freezes_before_touchdown_and_carries_across_the_switch():
    config = StepAdjustmentConfig(com_height_m=0.86, deadband_m=0.0, time_constant_s=0.0, freeze_before_touchdown_s=0.1)
    adjuster = StepAdjuster(config)
    adjuster.update(np.array([0.0, -0.01]), None, "right", 0.001)  # double support: nothing
    assert not np.any(adjuster.offset_m)
    adjuster.update(np.array([0.0, -0.01]), 0.3, "right", 0.001)
    offset = adjuster.offset_m.copy()
    assert offset[1] == pytest.approx(-0.01 * math.exp(config.omega_per_s * 0.3))
    adjuster.update(np.array([0.0, -0.05]), 0.05, "right", 0.001)  # frozen
    assert np.array_equal(adjuster.offset_m, offset)
    adjuster.switched(2.0)
    assert np.array_equal(adjuster.carried_m, -offset) and not np.any(adjuster.offset_m)
    assert adjuster.landings == [{"t_s": 2.0, "x_m": 0.0, "y_m": pytest.approx(offset[1])}]
    held, _ = adjuster.swing_offset(0.0, 0.0)
    shed, rate = adjuster.swing_offset(0.5, 2.0)
    assert np.allclose(held, -offset) and np.allclose(shed, -0.5 * offset) and np.allclose(rate, 2.0 * offset)
    assert adjuster.statistics()["adjusted_steps"] == 1


def test_the_low_pass_moves_the_offset_by_its_exact_first_order_step():
    config = StepAdjustmentConfig(com_height_m=0.86, deadband_m=0.0, time_constant_s=0.05)
    adjuster = StepAdjuster(config)
    target = landing_offset(np.array([0.0, -0.01]), 0.5, "right", config)
    adjuster.update(np.array([0.0, -0.01]), 0.5, "right", 0.01)
    alpha = 1.0 - math.exp(-0.01 / 0.05)
    assert np.allclose(adjuster.offset_m, alpha * target)
    assert np.allclose(adjuster.offset_rate_m_s, alpha * target / 0.01)


def test_a_held_contact_near_the_touchdown_switches_early():
    gait = Gait(GAIT)
    machine = SupportStateMachine(gait, early_touchdown_s=0.2, early_touchdown_hold_s=0.02)
    td = machine.touchdown_theta(0)
    rate = GAIT.omega_rad_s
    both = {"left": True, "right": True}
    assert machine.decide(0.0, td - 0.3 * rate, both) == (True, False)  # outside the window: the plan decides
    assert machine.decide(0.1, td - 0.15 * rate, both) == (True, False)  # held 0 s
    assert machine.decide(0.11, td - 0.14 * rate, {"left": True, "right": False}) == (True, False)  # lifted again
    assert machine.decide(0.12, td - 0.13 * rate, both) == (True, False)
    assert machine.decide(0.14, td - 0.11 * rate, both) == (True, True)  # held 0.02 s
    assert machine.support == "right" and machine.state.early_switches == 1
    assert machine.state.switches[0]["early"] is True
    # off by default: an early contact waits for the plan
    plain = SupportStateMachine(gait)
    assert plain.decide(0.0, td - 0.01, both) == (True, False)
    assert plain.decide(1.0, td - 0.005, both) == (True, False)
    with pytest.raises(TrajectoryError, match="early touchdown"):
        SupportStateMachine(gait, early_touchdown_s=-1.0)


def _output(theta: float, gait: Gait) -> DnnOutput:
    tasks = {name: tuple(np.asarray(v, dtype=float) * (gait.config.omega_rad_s ** i)
                         for i, v in enumerate(gait.moving(name, theta))) for name in ("left_foot", "right_foot", "com")}
    return DnnOutput(0.0, tasks, np.zeros(3), 0.0, 0.0, theta % (2 * math.pi))


def test_the_walk_moves_the_landing_and_the_next_swing_foot_sheds_it():
    """The right foot swings: a DCM error to -y moves its target out; after the touchdown the left foot's
    target (in the right foot's frame) starts at -offset, where it stands, and reaches its planned relative
    foothold before it lowers."""
    config = StepAdjustmentConfig(com_height_m=0.86, deadband_m=0.0, time_constant_s=0.0, freeze_before_touchdown_s=0.0)
    gait = Gait(GAIT)
    walk = Walk(GAIT, {"left": "l_foot", "right": "r_foot"}, step_adjustment=config)
    walk.start(_output(0.0, gait))
    mid_swing = 0.5 * (gait.half_ds + gait.touchdown_phase)
    walk.theta = mid_swing
    assert walk.swing_remaining_s() == pytest.approx((gait.touchdown_phase - mid_swing) / GAIT.omega_rad_s)
    plain = walk.samples(_output(mid_swing, gait))["swing_foot"].position
    walk.adjust_step(np.array([0.0, -0.01]), 0.001)
    moved = walk.samples(_output(mid_swing, gait))["swing_foot"].position
    offset = walk.stepping.offset_m.copy()
    assert offset[1] < -0.01 and np.allclose(moved - plain, [*offset, 0.0])
    walk.theta = gait.touchdown_phase
    assert walk.decide(1.0, {"left": True, "right": True}) == (True, True)
    walk.adjust_step(np.array([0.0, 0.0]), 0.001)  # double support: the carried offset holds
    planned = np.asarray(gait.world("left_foot", walk.theta)[0]) - walk.support_origin()
    after = walk.samples(_output(walk.theta, gait))["swing_foot"].position
    assert np.allclose(after[:2], planned[:2] - offset)
    lower = math.pi + gait.lower_start
    walk.theta = lower
    planned = np.asarray(gait.world("left_foot", lower)[0]) - walk.support_origin()
    assert np.allclose(walk.samples(_output(lower, gait))["swing_foot"].position, planned)


def test_the_dcm_is_position_plus_rate_over_omega():
    omega = pendulum_omega(0.81)
    assert omega == pytest.approx(math.sqrt(9.81 / 0.81))
    assert np.allclose(divergent_component(np.array([0.1, 0.0]), np.array([0.0, 0.1 * omega]), omega), [0.1, 0.1])
