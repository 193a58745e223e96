"""M-ZNN (eq. 6.12-6.21, 6.36): activation, matrix vs Kronecker form, tracking, stiffness."""

import numpy as np
import pytest
from ik_helpers import analytic_jacobian, analytic_jacobian_rate

from nd_ik.errors import IkError
from nd_ik.inverses import dls_inverse
from nd_ik.mzn import MZnn, diverged, power_sigmoid, power_sigmoid_slope_at_zero


def test_power_sigmoid_is_the_published_form_odd_continuous_and_increasing():
    zeta, p = 4.0, 3
    e = np.linspace(-0.99, 0.99, 41)
    published = ((1 + np.exp(-zeta)) / (1 - np.exp(-zeta))) * ((1 - np.exp(-zeta * e)) / (1 + np.exp(-zeta * e)))
    assert np.allclose(power_sigmoid(e, p, zeta), published, atol=1e-12)
    assert np.allclose(power_sigmoid(np.array([1.5, -2.0]), p, zeta), [1.5 ** 3, -8.0])
    for edge in (1.0, -1.0):
        inside, at_edge = power_sigmoid(np.array([edge * (1 - 1e-9), edge]), p, zeta)
        assert inside == pytest.approx(at_edge, abs=1e-7)
    grid = np.linspace(-3, 3, 601)
    values = power_sigmoid(grid, p, zeta)
    assert np.allclose(values, -power_sigmoid(-grid, p, zeta)) and np.all(np.diff(values) > 0)
    h = 1e-7
    assert (power_sigmoid(np.array([h]), p, zeta)[0] / h) == pytest.approx(power_sigmoid_slope_at_zero(zeta), rel=1e-6)


@pytest.mark.parametrize("shape", [(3, 3), (2, 3), (6, 10)])
def test_matrix_form_equals_the_vectorised_kronecker_form(shape):
    rng = np.random.default_rng(3)
    mzn = MZnn(gamma=7.0, damping=0.1)
    a, a_dot = rng.normal(size=shape), rng.normal(size=shape)
    x = dls_inverse(a, 0.1) + 0.4 * rng.normal(size=(shape[1], shape[0]))  # errors on both sides of |e| = 1
    assert np.allclose(mzn.rate(x, a, a_dot), mzn.rate_kronecker(x, a, a_dot), atol=1e-9)


def test_at_the_dls_inverse_the_dynamics_give_its_exact_derivative():
    """E = 0: Xdot = (Adot^T - A^dagger G) M^-1 = d(A^dagger)/dt (eq. 6.28)."""
    q, qdot = np.array([0.3, 0.05, -0.4]), np.array([0.5, -1.0, 0.7])
    mzn = MZnn(gamma=10.0, damping=0.05)
    a, a_dot = analytic_jacobian(q), analytic_jacobian_rate(q, qdot)
    h = 1e-6
    numeric = (dls_inverse(analytic_jacobian(q + h * qdot), 0.05) - dls_inverse(analytic_jacobian(q - h * qdot), 0.05)) / (2 * h)
    assert np.allclose(mzn.rate(mzn.warm_start(a), a, a_dot), numeric, rtol=1e-5, atol=1e-5)


def crossing_path(t):
    """Joint path of the 3x3 arm crossing q2 = 0 at t = 0.5 s and 1.5 s."""
    q = np.array([0.3 + 0.4 * np.sin(1.3 * t), 0.8 * np.sin(np.pi * (t - 0.5)), -0.4 + 0.6 * np.cos(2.1 * t)])
    qdot = np.array([0.52 * np.cos(1.3 * t), 0.8 * np.pi * np.cos(np.pi * (t - 0.5)), -1.26 * np.sin(2.1 * t)])
    return q, qdot


def track(mzn, x0, duration_s, dt_s):
    def jacobian_at(t):
        q, qdot = crossing_path(t)
        return analytic_jacobian(q), analytic_jacobian_rate(q, qdot)

    x, times, errors, residuals = x0, [], [], []
    for k in range(round(duration_s / dt_s)):
        t = k * dt_s
        x = mzn.step(x, lambda s, t=t: jacobian_at(t + s), dt_s)
        a, _ = jacobian_at(t + dt_s)
        exact = dls_inverse(a, mzn.damping)
        times.append(t + dt_s)
        errors.append(np.linalg.norm(x - exact) / np.linalg.norm(exact))
        residuals.append(mzn.residual(x, a))
    return np.array(times), np.array(errors), np.array(residuals)


def test_mzn_tracks_the_dls_inverse_across_q2_zero_warm_start():
    """Acceptance: ||X - A^dagger|| / ||A^dagger|| <= 1e-4 after 1 s, gamma 10, lambda 0.05, 1 ms."""
    mzn = MZnn(gamma=10.0, damping=0.05)
    x0 = mzn.warm_start(analytic_jacobian(crossing_path(0.0)[0]))
    times, errors, _ = track(mzn, x0, 2.0, 1e-3)
    assert errors[times >= 1.0].max() <= 1e-4
    assert errors.max() <= 1e-4  # warm: never worse


def test_from_zero_the_residual_converges_but_x_lags_where_m_is_ill_conditioned():
    """X(0) = 0: E decays at the rate gamma f(.) everywhere, X - A^dagger = E M^-1 is amplified by up
    to 1 / lambda^2 at the singularity, so small lambda with X(0) = 0 misses the first crossing."""
    good = MZnn(gamma=10.0, damping=0.05)
    times, errors, residuals = track(good, np.zeros((3, 3)), 1.2, 1e-3)
    assert residuals[0] > 1.0 and residuals[times >= 1.0].max() < 1e-4
    assert errors[times >= 1.0].max() <= 1e-4
    thesis = MZnn(gamma=2.1, damping=0.01)
    times, errors_zero, _ = track(thesis, np.zeros((3, 3)), 0.6, 1e-3)
    _, errors_warm, _ = track(thesis, thesis.warm_start(analytic_jacobian(crossing_path(0.0)[0])), 0.6, 1e-3)
    at_crossing = np.argmin(np.abs(times - 0.5))
    assert errors_zero[at_crossing] > 10.0 * errors_warm[at_crossing]


def test_linearised_rates_match_the_numerical_jacobian_of_the_dynamics():
    q, qdot = np.array([0.3, 0.02, -0.4]), np.array([0.5, -1.5, 0.7])
    mzn = MZnn(gamma=3.0, damping=0.05)
    a, a_dot = analytic_jacobian(q), analytic_jacobian_rate(q, qdot)
    x0 = mzn.warm_start(a)
    h = 1e-7
    columns = []
    for i in range(9):
        dx = np.zeros(9)
        dx[i] = h
        plus, minus = mzn.rate(x0 + dx.reshape(3, 3), a, a_dot), mzn.rate(x0 - dx.reshape(3, 3), a, a_dot)
        columns.append(((plus - minus) / (2 * h)).ravel())
    numeric = np.sort(np.linalg.eigvals(np.column_stack(columns)).real)
    expected = np.sort(np.repeat(mzn.linearised_rates(a, a_dot), 3))
    assert np.allclose(numeric, expected, rtol=1e-4, atol=1e-3)
    assert mzn.max_stable_step(a, a_dot) < 2.785 / (mzn.gamma * power_sigmoid_slope_at_zero(mzn.zeta))


def test_stiffness_at_the_singularity_grows_like_one_over_lambda():
    """At q2 = 0 the G M^-1 modes scale as ||Adot|| / lambda (the bound ||G|| / lambda^2 is loose)."""
    q, qdot = np.array([0.3, 0.0, -0.4]), np.array([0.5, -1.5, 0.7])
    a, a_dot = analytic_jacobian(q), analytic_jacobian_rate(q, qdot)
    scaled = []
    for lam in (0.1, 0.05, 0.01):
        g_modes = np.abs(MZnn(gamma=1e-9, damping=lam).linearised_rates(a, a_dot)).max()
        assert g_modes <= np.linalg.norm(a_dot, 2) / lam <= np.linalg.norm(MZnn.gram_rate(a, a_dot), 2) / lam ** 2
        scaled.append(g_modes * lam)
    assert np.ptp(scaled) < 0.02 * np.mean(scaled)


def test_stiff_parameters_diverge_and_the_test_detects_it():
    mzn = MZnn(gamma=1000.0, damping=0.01)
    x = np.zeros((3, 3))  # e^p branch with gamma dt f'(e) >> 2.785
    a = analytic_jacobian(np.array([0.3, 0.6, -0.4]))
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(3):
            x = mzn.step_linear(x, a, np.zeros((3, 3)), 1e-3)
    assert diverged(x, a, mzn, 0.5)[0]
    assert not diverged(mzn.warm_start(a), a, mzn, 0.5)[0]


def test_parameters_are_validated():
    for bad in ({"gamma": 0.0}, {"damping": -1.0}, {"p": 4}, {"p": 1}, {"zeta": 1.0}):
        with pytest.raises(IkError):
            MZnn(**bad)
