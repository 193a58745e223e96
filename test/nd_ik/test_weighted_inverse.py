"""Weighted inverses (humanoid joint weights) and the CLIK null-space posture term."""


import numpy as np

from nd_common.records import TaskSample
from nd_ik.clik import ClikSolver, make_inverse
from nd_ik.inverses import WeightedInverse
from nd_ik.tasks import FrameTask, TaskStack
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

ARM = THREE_LINK_URDF
RNG = np.random.default_rng(3)
WEIGHTS = np.array([1.0, 4.0, 100.0, 0.5, 2.0])


def test_weighted_dls_is_the_closed_form():
    a = RNG.normal(size=(3, 5))
    damping = 0.1
    x = WeightedInverse(make_inverse("dls", damping=damping), WEIGHTS).inverse(a)
    w_inv = np.diag(1.0 / WEIGHTS)
    expected = w_inv @ a.T @ np.linalg.inv(a @ w_inv @ a.T + damping**2 * np.eye(3))
    assert np.allclose(x, expected)


def test_weighted_inverse_rate_is_its_time_derivative():
    a0, a1 = RNG.normal(size=(2, 3, 5))
    provider = WeightedInverse(make_inverse("dls", damping=0.1), WEIGHTS)
    h = 1e-6
    rate = provider.inverse_rate(provider.inverse(a0), a0, a1)
    fd = (provider.inverse(a0 + h * a1) - provider.inverse(a0 - h * a1)) / (2 * h)
    assert np.allclose(rate, fd, atol=1e-6)


def test_weighted_mzn_tracks_the_weighted_dls_inverse():
    mzn = WeightedInverse(make_inverse("mzn", gamma=20.0, damping=0.1), WEIGHTS)
    target = WeightedInverse(make_inverse("dls", damping=0.1), WEIGHTS)
    a0, a1 = RNG.normal(size=(2, 3, 5))
    x = target.inverse(a0) + 0.01  # start off the solution
    dt = 2e-4
    for k in range(15000):  # A(t) = a0 + sin(t) a1 (explicit Euler: the lag is O(dt))
        t = k * dt
        a, a_dot = a0 + np.sin(t) * a1, np.cos(t) * a1
        x = x + dt * mzn.inverse_rate(x, a, a_dot)
    a = a0 + np.sin(3.0) * a1
    assert np.linalg.norm(x - target.inverse(a)) < 1e-3 * np.linalg.norm(target.inverse(a))
    assert mzn.residual(x, a) < 1e-2


def test_posture_term_acts_in_the_null_space_only():
    robot = RobotModel(ARM)
    stack = TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y"))])
    q0 = np.array([0.3, 0.9, -0.6])
    target = {"ee": stack.measure(robot.configuration(q0))["ee"]}
    target = {"ee": TaskSample("ee", target["ee"].position)}

    def run(gain):
        solver = ClikSolver(robot, stack, make_inverse("dls", damping=0.01), 20.0, posture_gain_per_s=gain)
        solver.reset(q0, target)
        solver.posture = np.array([0.0, 1.5, -1.5])  # pull towards another posture with the same reach
        for _ in range(3000):
            result = solver.step(target, target, 1e-3)
        return result

    still, pulled = run(0.0), run(2.0)
    assert np.allclose(still.q, q0, atol=1e-9)  # no posture term: the redundant joint stays
    assert pulled.diagnostics.task_error < 1e-4  # the task is kept...
    assert np.linalg.norm(pulled.q - q0) > 0.1  # ...while the arm moved along its null space
    jacobian = stack.jacobian(robot.configuration(pulled.q))
    null = np.cross(jacobian[0], jacobian[1])
    pull = np.array([0.0, 1.5, -1.5]) - pulled.q
    # it stops where the remaining pull is orthogonal to the null space (the closest reachable posture)
    assert abs(null @ pull) / (np.linalg.norm(null) * np.linalg.norm(pull)) < 1e-3
