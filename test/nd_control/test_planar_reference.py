"""The circle reference through the closed-form IK, and the random smooth reference."""

import numpy as np
import pytest

from nd_control.arm_model import three_link_arm
from nd_control.planar_reference import (
    CircleReference,
    RandomSmoothReference,
    inverse_kinematics,
    task_bias_acceleration,
    task_jacobian,
)


def forward(q):
    arm = three_link_arm()
    return np.concatenate((arm.tip_position(q), [q.sum()]))


def test_ik_inverts_forward_kinematics_for_both_elbows():
    rng = np.random.default_rng(0)
    for q in rng.uniform([-1, 0.3, -2], [1, 2.8, 2], (20, 3)):
        pose = forward(q)
        assert np.allclose(forward(inverse_kinematics(*pose, elbow=1)), pose, atol=1e-12)
        assert np.allclose(forward(inverse_kinematics(*pose, elbow=-1)), pose, atol=1e-12)
        assert np.allclose(inverse_kinematics(*pose, elbow=1), q, atol=1e-10)
    with pytest.raises(ValueError, match="out of reach"):
        inverse_kinematics(3.0, 0.0, 0.0)


def test_jacobian_and_bias_acceleration_against_finite_differences():
    rng = np.random.default_rng(1)
    h = 1e-6
    for q, qdot in zip(rng.uniform(-2, 2, (10, 3)), rng.uniform(-2, 2, (10, 3)), strict=True):
        numeric = np.column_stack([(forward(q + h * e) - forward(q - h * e)) / (2 * h) for e in np.eye(3)])
        assert np.allclose(task_jacobian(q), numeric, atol=1e-8)
        jac_dot = (task_jacobian(q + h * qdot) - task_jacobian(q - h * qdot)) / (2 * h)
        assert np.allclose(task_bias_acceleration(q, qdot), jac_dot @ qdot, atol=1e-7)


def test_circle_is_tracked_by_the_joint_reference_with_consistent_derivatives():
    reference = CircleReference()
    t = np.arange(0.0, 1.0, 1e-3)
    samples = [reference(s) for s in t]
    q = np.array([s.q for s in samples])
    qdot = np.array([s.qdot for s in samples])
    qddot = np.array([s.qddot for s in samples])
    tip = np.array([forward(s) for s in q])
    assert np.allclose(np.linalg.norm(tip[:, :2] - reference.center_m, axis=1), 0.25, atol=1e-12)
    assert np.allclose(tip[:, 2], 0.0, atol=1e-12)
    assert np.abs(np.gradient(q, t, axis=0) - qdot)[2:-2].max() < 1e-4
    assert np.abs(np.gradient(qdot, t, axis=0) - qddot)[2:-2].max() < 1e-3
    assert np.allclose(reference(1.0).q, reference(0.0).q)  # 2 pi rad/s: period 1 s
    assert np.all(np.abs(np.sin(q[:, 1])) > 0.5)  # far from the q2 = n pi singularity


def test_random_reference_is_smooth_and_bounded():
    reference = RandomSmoothReference.draw(np.random.default_rng(2), 3, amplitude_rad=0.4)
    t = np.arange(0.0, 5.0, 1e-3)
    q = np.array([reference(s).q for s in t])
    qdot = np.array([reference(s).qdot for s in t])
    assert np.all(np.abs(q) <= 0.4 + 1e-12)
    assert np.abs(np.gradient(q, t, axis=0) - qdot)[2:-2].max() < 1e-4
