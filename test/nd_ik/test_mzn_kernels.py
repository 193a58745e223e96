"""The fused M-ZNN kernels (nd_ik.mzn_kernels) against the numpy reference (inverse.mzn.kernel numpy):
right-hand side, RK4 step and residual to ~1e-12, near convergence and far from it (|E| >= 1, the
power branch of F), and a CLIK run of the three-link arm with each."""

import numpy as np
import pytest

from nd_ik.mzn import MZnn

SHAPES = [(2, 3), (3, 3), (12, 28), (14, 28)]


def relative(a, b):
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: f"{s[0]}x{s[1]}")
@pytest.mark.parametrize("offset", [1e-3, 2.0], ids=["near", "far"])
def test_fused_rate_step_and_residual_match_numpy(shape, offset):
    rng = np.random.default_rng(shape[0] * 100 + shape[1])
    a, a_dot = rng.normal(size=shape), rng.normal(size=shape)
    fused, reference = MZnn(10.0, 0.05), MZnn(10.0, 0.05, kernel="numpy")
    x = reference.warm_start(a) + offset * rng.normal(size=(shape[1], shape[0]))
    assert relative(fused.rate(x, a, a_dot), reference.rate(x, a, a_dot)) < 1e-12
    assert fused.residual(x, a) == pytest.approx(reference.residual(x, a), rel=1e-12)
    dt = 1e-3
    stages = {0.0: (a, a_dot), 0.5 * dt: (a + 0.5 * dt * a_dot, a_dot), dt: (a + dt * a_dot, a_dot)}
    assert relative(fused.step(x, stages.__getitem__, dt), reference.step(x, stages.__getitem__, dt)) < 1e-12


def test_unknown_kernel_is_refused():
    with pytest.raises(Exception, match="kernel"):
        MZnn(kernel="cuda")


def test_clik_with_the_fused_kernels_follows_the_reference():
    from ik_helpers import arm, circle_sample, position_task

    from nd_ik.clik import ClikSolver

    robot = arm()
    runs = {}
    for kernel in ("fused", "numpy"):
        solver = ClikSolver(robot, position_task(), MZnn(10.0, 0.05, kernel=kernel), 20.0)
        solver.reset(np.array([-0.107, -0.55, 2.107]), {"ee": circle_sample(0.0)})
        results = [solver.step({"ee": circle_sample((k - 1) * 1e-3)}, {"ee": circle_sample(k * 1e-3)}, 1e-3)
                   for k in range(1, 301)]
        runs[kernel] = (np.array([r.q for r in results]), np.array([r.qddot for r in results]), solver.x)
    for fused, reference in zip(runs["fused"], runs["numpy"], strict=True):
        assert relative(fused, reference) < 1e-11
