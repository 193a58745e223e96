"""CLIK (eq. 2.9-2.10) with every inverse provider, joint limits, and the M-ZNN divergence guard."""

import numpy as np
import pytest
from ik_helpers import arm, circle_sample, position_task, square_task

from nd_common.records import TaskSample
from nd_ik.clik import ClikSolver, make_inverse
from nd_ik.errors import IkError

Q0 = np.array([-0.107, -0.55, 2.107])  # end effector near (1.7, 0), the circle's start


def run(solver, reference, steps, dt):
    solver.reset(Q0, {"ee": reference(0.0)})
    out = []
    for k in range(1, steps + 1):
        out.append(solver.step({"ee": reference((k - 1) * dt)}, {"ee": reference(k * dt)}, dt))
    return out


@pytest.mark.parametrize(("kind", "params", "bound_m"), [
    ("pinv", {}, 2e-5), ("variable_dls", {"max_damping": 0.05, "epsilon": 0.05}, 2e-5),
    ("dls", {"damping": 0.05}, 2e-3), ("mzn", {"gamma": 10.0, "damping": 0.05}, 2e-3)])
def test_tracks_a_circle_with_the_redundant_task(kind, params, bound_m):
    solver = ClikSolver(arm(), position_task(), make_inverse(kind, **params), 20.0)
    out = run(solver, circle_sample, 400, 2e-3)
    errors = [r.diagnostics.task_error for r in out[100:]]
    assert max(errors) < bound_m
    assert all(np.isfinite(r.q).all() and np.isfinite(r.qddot).all() for r in out)


def test_square_task_with_the_exact_inverse_converges_exponentially():
    """With xdot_d = 0 the error obeys edot = -K e (eq. 2.10)."""
    gain, dt = 8.0, 1e-3
    robot, stack = arm(), square_task()
    solver = ClikSolver(robot, stack, make_inverse("inverse"), gain)
    start = stack.measure(robot.configuration(Q0))["ee"]
    target = TaskSample("ee", start.position + np.array([0.05, -0.04, 0.0]), start.quaternion_xyzw)
    first = solver.reset(Q0, {"ee": target}).diagnostics.task_error
    for _ in range(100):
        result = solver.step({"ee": target}, {"ee": target}, dt)
    assert result.diagnostics.task_error == pytest.approx(first * np.exp(-gain * 0.1), rel=1e-3)


def test_qddot_is_the_derivative_of_qdot():
    dt = 1e-3
    for inverse in (make_inverse("pinv"), make_inverse("mzn", gamma=10.0, damping=0.05)):
        out = run(ClikSolver(arm(), position_task(), inverse, 20.0), circle_sample, 300, dt)
        for k in (150, 220):
            numeric = (out[k + 1].qdot - out[k - 1].qdot) / (2 * dt)
            assert np.allclose(out[k].qddot, numeric, rtol=1e-3, atol=1e-2)


def test_joint_limits_are_clamped_and_counted():
    robot = arm()
    robot.upper = robot.upper.copy()
    robot.upper[2] = 2.12  # joint3 may not open further than just above Q0
    solver = ClikSolver(robot, position_task(), make_inverse("pinv"), 20.0)
    out = run(solver, circle_sample, 200, 2e-3)
    assert max(r.q[2] for r in out) <= 2.12
    assert out[-1].diagnostics.limit_clamps > 0
    assert all(not (r.q[2] >= 2.12 and r.qdot[2] > 0) for r in out)


def test_divergence_is_detected_reset_and_never_published():
    """gamma 1e4 with lambda 0.01 at 2 ms is far beyond RK4's stability: every step is caught."""
    solver = ClikSolver(arm(), square_task(), make_inverse("mzn", gamma=1e4, damping=0.01), 20.0)
    reference = lambda t: circle_sample(t, theta=float(Q0.sum()))  # noqa: E731
    out = run(solver, reference, 100, 2e-3)
    assert out[-1].diagnostics.divergence_resets > 0
    for r in out:
        assert np.isfinite(r.q).all() and np.isfinite(r.qdot).all() and np.isfinite(r.qddot).all()
        assert np.abs(r.qdot).max() < 30.0
        assert r.diagnostics.mzn_residual < 1e-6 or not r.diagnostics.divergence_reset
    assert max(r.diagnostics.task_error for r in out[50:]) < 1e-2


def test_bad_use_raises():
    solver = ClikSolver(arm(), position_task(), make_inverse("pinv"), 20.0)
    with pytest.raises(IkError, match="before reset"):
        solver.step({"ee": circle_sample(0)}, {"ee": circle_sample(0.01)}, 0.01)
    with pytest.raises(IkError, match="gain"):
        ClikSolver(arm(), position_task(), make_inverse("pinv"), [1.0, 2.0, 3.0])
    with pytest.raises(IkError, match="q0"):
        solver.reset(np.zeros(2), {"ee": circle_sample(0)})
