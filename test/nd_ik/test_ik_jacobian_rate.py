"""dJ/dt: directional difference and Pinocchio against the thesis's tensor (eq. 8.4-8.5) and appendix A."""

import numpy as np
import pytest
from ik_helpers import analytic_jacobian_rate, arm, position_task, square_task

from nd_ik.errors import IkError
from nd_ik.jacobian_rate import jacobian_rate, jacobian_tensor
from nd_ik.tasks import ComTask, TaskStack


@pytest.mark.parametrize("make_stack", [square_task, position_task])
def test_rates_agree_with_the_thesis_tensor_and_appendix_a(make_stack):
    robot, stack = arm(), make_stack()
    rng = np.random.default_rng(4)
    for q, qdot in zip(rng.uniform(-np.pi, np.pi, (5, 3)), rng.normal(size=(5, 3)), strict=True):
        tensor = jacobian_rate(robot, stack, q, qdot, "tensor")
        exact = analytic_jacobian_rate(q, qdot)[: stack.dim]
        assert np.allclose(tensor, exact, atol=1e-5)
        assert np.allclose(jacobian_rate(robot, stack, q, qdot, "directional"), tensor, atol=1e-5)
        assert np.allclose(jacobian_rate(robot, stack, q, qdot, "analytic"), exact, atol=1e-10)


def test_tensor_slices_are_partial_derivatives():
    robot, stack = arm(), square_task()
    q = np.array([0.2, -0.7, 1.1])
    tensor = jacobian_tensor(robot, stack, q)
    for i in range(3):
        assert np.allclose(tensor[:, :, i], analytic_jacobian_rate(q, np.eye(3)[i]), atol=1e-5)


def test_zero_velocity_and_unsupported_tasks():
    robot, stack = arm(), square_task()
    assert np.array_equal(jacobian_rate(robot, stack, np.ones(3), np.zeros(3)), np.zeros((3, 3)))
    with pytest.raises(IkError, match="frame tasks"):
        jacobian_rate(robot, TaskStack([ComTask("com", "base_link")]), np.ones(3), np.ones(3), "analytic")
    with pytest.raises(IkError, match="unknown"):
        jacobian_rate(robot, stack, np.ones(3), np.ones(3), "symbolic")
