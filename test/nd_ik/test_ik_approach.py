"""The safe start (quintic approach to the first IK solution) and the joint-reference limiter, ROS-free."""

import numpy as np
import pytest
from ik_helpers import arm, position_task

from nd_common.records import TaskSample
from nd_ik.approach import (
    JointLimiter,
    approach_duration,
    joint_velocity_limits,
    per_joint,
    plan_approach,
    solve_start,
)
from nd_ik.errors import IkError

DT = 1e-3


def finite_differences(samples: np.ndarray) -> np.ndarray:
    return np.diff(samples, axis=0) / DT


@pytest.mark.parametrize("dq", [[0.3, -1.2, 2.0], [1e-3, 0.0, 0.0], [5.0, 5.0, -5.0]])
def test_the_approach_is_the_quickest_quintic_within_both_limits(dq):
    q0 = np.array([0.1, -0.5, 2.1])
    velocity, acceleration = np.array([3.0, 2.0, 4.0]), np.array([5.0, 8.0, 2.0])
    approach = plan_approach(q0, q0 + np.array(dq), 0.2, velocity, acceleration)
    t = np.arange(0.0, approach.end_s + 0.1, DT)
    q, qdot, qddot = (np.array(a) for a in zip(*(approach.sample(s) for s in t), strict=True))
    assert np.allclose(q[0], q0) and np.allclose(q[-1], q0 + np.array(dq), atol=1e-12)
    assert np.all(np.abs(qdot) <= velocity * (1 + 1e-9)) and np.all(np.abs(qddot) <= acceleration * (1 + 1e-9))
    # the binding limit is reached (up to the duration's rounding to 1 ms): not slower than it needs to be
    ratio = max(np.max(np.abs(qdot) / velocity), np.max(np.abs(qddot) / acceleration))
    assert ratio > 0.97
    # consistent rates: q' and q'' are the derivatives of q (within the sampling error of a 0.1 ms grid)
    h = 1e-4
    fine = np.arange(0.0, approach.end_s, h)
    qf, qdotf, qddotf = (np.array(a) for a in zip(*(approach.sample(s) for s in fine), strict=True))
    assert np.allclose(np.diff(qf, axis=0) / h, 0.5 * (qdotf[1:] + qdotf[:-1]), rtol=0, atol=1e-3 * np.max(velocity))
    assert np.allclose(np.diff(qdotf, axis=0) / h, 0.5 * (qddotf[1:] + qddotf[:-1]), rtol=0,
                       atol=1e-2 * np.max(acceleration))
    # at rest at both ends
    assert np.allclose(qdot[0], 0.0) and np.allclose(qdot[-1], 0.0) and np.allclose(qddot[-1], 0.0)


def test_no_distance_needs_no_time():
    assert approach_duration(np.zeros(3), np.ones(3), np.ones(3)) == 0.0


def test_the_start_ik_reaches_the_first_reference_point():
    robot, stack = arm(), position_task()
    q0 = np.array([-0.117, -0.526, 2.103])
    target = {"ee": TaskSample("ee", np.array([1.4, 0.5, 0.0]))}
    solution = solve_start(robot, stack, q0, target)
    assert solution.converged and solution.task_error < 1e-9
    assert np.all(solution.q >= robot.lower) and np.all(solution.q <= robot.upper)


def test_an_unreachable_start_gives_the_closest_point_not_converged():
    robot, stack = arm(), position_task()
    solution = solve_start(robot, stack, np.array([0.3, 0.4, 0.5]), {"ee": TaskSample("ee", np.array([3.0, 0.0, 0.0]))})
    assert not solution.converged
    assert solution.task_error == pytest.approx(3.0 - 2.4, abs=1e-3)  # reach = 1.0 + 0.8 + 0.6


def test_per_joint_values_must_match_the_robot():
    assert per_joint([2.0], 3, "k").tolist() == [2.0, 2.0, 2.0]
    assert per_joint([1.0, 2.0, 3.0], 3, "k").tolist() == [1.0, 2.0, 3.0]
    for bad in ([1.0, 2.0], [0.0], [float("nan")], [1.0, -1.0, 1.0]):
        with pytest.raises(IkError, match="k needs one positive value or one per joint"):
            per_joint(bad, 3, "k")


def test_urdf_velocity_limits():
    assert joint_velocity_limits(arm()).tolist() == [30.0, 30.0, 30.0]


def test_a_reference_within_the_limits_passes_unchanged():
    limiter = JointLimiter(np.full(3, 2.0), np.full(3, 10.0))
    t = np.arange(0.0, 2.0, DT)
    for s in t:
        q = np.sin(s) * np.ones(3)
        qdot, qddot = np.cos(s) * np.ones(3), -np.sin(s) * np.ones(3)
        out = limiter.limit(q, qdot, qddot, DT)
        assert out[0] is q and out[1] is qdot and out[2] is qddot and not out[3]
    assert limiter.limited_samples == 0 and limiter.over_limit_samples == 0


def test_a_step_in_the_reference_is_followed_within_the_limits_and_rejoined():
    velocity, acceleration = np.array([2.0, 3.0]), np.array([10.0, 40.0])
    limiter = JointLimiter(velocity, acceleration)
    zero = np.zeros(2)
    limiter.limit(zero, zero, zero, DT)
    target = np.array([1.0, -0.5])
    outputs = [limiter.limit(target, zero, zero, DT) for _ in range(3000)]
    q = np.array([o[0] for o in outputs])
    qdot = np.array([o[1] for o in outputs])
    assert np.all(np.abs(qdot) <= velocity + 1e-12)
    assert np.all(np.abs(np.diff(np.vstack([zero, qdot]), axis=0)) <= acceleration * DT * (1 + 1e-9) + 1e-12)
    assert np.all(np.abs(finite_differences(q)) <= velocity * (1 + 1e-9))
    assert not limiter.tracking and outputs[-1][0] is target  # caught up: the reference passes again
    assert 0 < limiter.limited_samples < 3000
    overshoot = np.max(q * np.sign(target) - np.abs(target))
    assert overshoot < 0.05


def test_a_velocity_jump_is_ramped_at_the_acceleration_limit():
    limiter = JointLimiter(np.array([30.0]), np.array([100.0]))
    q, qdot = 0.0, 0.0
    limiter.limit(np.array([q]), np.array([qdot]), np.zeros(1), DT)
    published = []
    for k in range(1, 400):  # the reference jumps from rest to 1 rad/s
        out = limiter.limit(np.array([k * DT]), np.array([1.0]), np.zeros(1), DT)
        published.append(out[1][0])
    rates = np.array(published)
    assert np.all(np.abs(np.diff(np.r_[0.0, rates])) <= 100.0 * DT * (1 + 1e-9))
    assert abs(rates[-1] - 1.0) < 1e-3 and not limiter.tracking


def test_count_only_mode_publishes_the_reference_and_counts_the_violations():
    limiter = JointLimiter(np.array([1.0]), np.array([10.0]), enforce=False)
    q = np.array([0.0])
    limiter.limit(q, np.zeros(1), np.zeros(1), DT)
    jump, fast = np.array([1.0]), np.array([5.0])
    out = limiter.limit(jump, fast, np.zeros(1), DT)
    assert out[0] is jump and out[1] is fast and not out[3]
    assert limiter.over_limit_samples == 1 and limiter.limited_samples == 0
    assert limiter.statistics()["peak_reference_velocity_over_limit"] == 5.0
