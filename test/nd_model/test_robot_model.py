"""The Pinocchio model of the three-link arm against the thesis's appendix A and finite differences."""


import numpy as np
import pytest

from nd_common.records import TaskSample
from nd_common.rotations import quaternion_from_rpy
from nd_ik.jacobian_rate import jacobian_rate_directional
from nd_ik.tasks import FrameTask, TaskStack
from nd_model.robot_model import ModelError, RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF
LENGTHS = (1.0, 0.8, 0.6)


@pytest.fixture(scope="module")
def arm():
    return RobotModel(URDF)


def analytic_pose(q):
    a1, a2, a3 = LENGTHS
    q1, q12, q123 = q[0], q[0] + q[1], q.sum()
    return np.array([a1 * np.cos(q1) + a2 * np.cos(q12) + a3 * np.cos(q123),
                     a1 * np.sin(q1) + a2 * np.sin(q12) + a3 * np.sin(q123), q123])


def analytic_jacobian(q):
    """Appendix A, J_ij."""
    a1, a2, a3 = LENGTHS
    s1, s12, s123 = np.sin(q[0]), np.sin(q[0] + q[1]), np.sin(q.sum())
    c1, c12, c123 = np.cos(q[0]), np.cos(q[0] + q[1]), np.cos(q.sum())
    return np.array([[-a1 * s1 - a2 * s12 - a3 * s123, -a2 * s12 - a3 * s123, -a3 * s123],
                     [a1 * c1 + a2 * c12 + a3 * c123, a2 * c12 + a3 * c123, a3 * c123],
                     [1.0, 1.0, 1.0]])


def task():
    return TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y", "rz"))])


def test_forward_kinematics_matches_appendix_a(arm):
    rng = np.random.default_rng(0)
    for q in rng.uniform(-np.pi, np.pi, size=(20, 3)):
        sample = task().measure(arm.configuration(q))["ee"]
        expected = analytic_pose(q)
        assert np.allclose(sample.position[:2], expected[:2], atol=1e-12)
        assert np.allclose(sample.quaternion_xyzw, quaternion_from_rpy(0, 0, expected[2]), atol=1e-12) or \
            np.allclose(sample.quaternion_xyzw, -quaternion_from_rpy(0, 0, expected[2]), atol=1e-12)


def test_jacobian_matches_appendix_a_and_forward_difference(arm):
    stack = task()
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, size=(20, 3)):
        jac = stack.jacobian(arm.configuration(q))
        assert np.allclose(jac, analytic_jacobian(q), atol=1e-12)
        # eq. 8.3: forward difference of the task coordinates
        delta = 1e-7
        fd = np.column_stack([(analytic_pose(q + delta * e) - analytic_pose(q)) / delta for e in np.eye(3)])
        assert np.allclose(jac, fd, atol=1e-5)


def test_determinant_vanishes_at_q2_n_pi(arm):
    for q2 in (0.0, np.pi, -np.pi):
        jac = task().jacobian(arm.configuration(np.array([0.4, q2, -0.3])))
        assert abs(np.linalg.det(jac)) < 1e-12
    jac = task().jacobian(arm.configuration(np.array([0.4, 1.0, -0.3])))
    # |J| = a1 a2 sin(q2) (appendix A, eq. A.1)
    assert np.isclose(np.linalg.det(jac), LENGTHS[0] * LENGTHS[1] * np.sin(1.0))


def test_rotation_error_is_the_wrapped_angle(arm):
    stack = task()
    q = np.array([0.0, 0.0, 3.1])
    target = TaskSample("ee", [*analytic_pose(q)[:2].tolist(), 0.0], quaternion_from_rpy(0, 0, -3.1))
    error = stack.error(arm.configuration(q), {"ee": target})
    assert np.isclose(error[2], 2 * np.pi - 6.2)  # -3.1 - 3.1 wrapped, not -6.2


def test_dynamics_are_consistent(arm):
    rng = np.random.default_rng(2)
    q, v, a = rng.normal(size=(3, 3))
    mass = arm.mass_matrix(q)
    assert np.allclose(mass, mass.T) and np.all(np.linalg.eigvalsh(mass) > 0)
    assert np.allclose(arm.inverse_dynamics(q, v, a), mass @ a + arm.bias_forces(q, v), atol=1e-9)
    assert np.allclose(arm.bias_forces(q, np.zeros(3)), arm.gravity_torques(q))
    # stretched horizontally, joint 1 carries every link's weight: sum m_i g x_i
    expected = 9.81 * (3.0 * 0.5 + 2.4 * 1.4 + 1.8 * 2.1)
    assert np.isclose(arm.gravity_torques(np.zeros(3))[0], expected, rtol=1e-3)


def test_jacobian_derivative_along_velocity(arm):
    stack = task()
    q, qdot = np.array([0.3, 0.8, -0.4]), np.array([0.5, -1.0, 2.0])
    jdot = jacobian_rate_directional(arm, stack, q, qdot)
    h = 1e-6
    central = (stack.jacobian(arm.configuration(q + h * qdot)) - stack.jacobian(arm.configuration(q - h * qdot))) / (2 * h)
    assert np.allclose(jdot, central, atol=1e-5)


def test_bad_inputs_raise_model_errors(arm, tmp_path):
    with pytest.raises(ModelError):
        RobotModel(tmp_path / "missing.urdf")
    with pytest.raises(ModelError):
        arm.configuration(np.zeros(2))
    with pytest.raises(ModelError):
        arm.frame_id("no_such_frame")
