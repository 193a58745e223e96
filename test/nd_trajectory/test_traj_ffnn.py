"""Feedforward network: jets, Jacobians and parameter gradients against finite differences; training; storage."""

import numpy as np
import pytest

from nd_trajectory.errors import TrajectoryError
from nd_trajectory.ffnn import FeedForwardNetwork
from nd_trajectory.fit import Samples, fit_network


@pytest.fixture
def net():
    return FeedForwardNetwork.initialise([3, 6, 4, 2], ["tanh", "logsig"], np.random.default_rng(3))


def test_jacobian_matches_finite_differences(net):
    x = np.array([0.3, -0.7, 1.1])
    eps = 1e-6
    fd = np.column_stack([(net.forward(x + eps * e) - net.forward(x - eps * e)) / (2 * eps) for e in np.eye(3)])
    assert net.jacobian(x).shape == (2, 3)
    assert np.allclose(net.jacobian(x), fd, atol=1e-8)


def test_second_derivative_along_a_direction(net):
    x, v = np.array([0.3, -0.7, 1.1]), np.array([0.5, 0.2, -0.4])
    eps = 1e-4
    fd = (net.forward(x + eps * v) - 2 * net.forward(x) + net.forward(x - eps * v)) / eps**2
    assert np.allclose(net.second_derivative(x, v), fd, atol=1e-6)


def test_jet_is_the_chain_rule_along_a_curve(net):
    """y(t) = g(x0 + v t + w t²/2): y'(0) = J v, y''(0) = J w + D²g[v, v]; batch and single-sample paths agree."""
    rng = np.random.default_rng(0)
    x, v, w = rng.normal(size=(3, 5, 3))
    jet = net.jet(x, v, w)
    eps = 1e-4
    curve = lambda t: net.forward(x + v * t + 0.5 * w * t * t)  # noqa: E731
    assert np.allclose(jet.rate, (curve(eps) - curve(-eps)) / (2 * eps), atol=1e-7)
    assert np.allclose(jet.acceleration, (curve(eps) - 2 * curve(0) + curve(-eps)) / eps**2, atol=1e-5)
    for i in range(5):
        single = net.jet1(x[i], v[i], w[i])
        assert np.allclose(single[0], jet.value[i]) and np.allclose(single[1], jet.rate[i])
        assert np.allclose(single[2], jet.acceleration[i])
        assert np.allclose(net.jet1_rate(x[i], v[i])[1], jet.rate[i])
        assert np.allclose(net.forward(x[i]), jet.value[i])


@pytest.mark.parametrize("order", [0, 1, 2])
def test_parameter_gradient_by_backprop(net, order):
    rng = np.random.default_rng(1)
    x, v, w = rng.normal(size=(3, 7, 3))
    g = rng.normal(size=(3, 7, 2))

    def loss(params):
        net.set_params(params)
        jet = net.jet(x, v if order >= 1 else None, w if order >= 2 else None)
        total = np.sum(g[0] * jet.value)
        if order >= 1:
            total += np.sum(g[1] * jet.rate)
        if order >= 2:
            total += np.sum(g[2] * jet.acceleration)
        return total

    p0 = net.get_params()
    eps = 1e-6
    fd = np.array([(loss(p0 + eps * e) - loss(p0 - eps * e)) / (2 * eps) for e in np.eye(p0.size)])
    net.set_params(p0)
    jet = net.jet(x, v if order >= 1 else None, w if order >= 2 else None)
    grads = [g[0], g[1] if order >= 1 else None, g[2] if order >= 2 else None]
    analytic = net.backprop(jet, *grads)
    assert np.allclose(analytic, fd, atol=1e-6), np.max(np.abs(analytic - fd))
    per_sample = net.backprop(jet, *grads, per_sample=True)
    assert per_sample.shape == (7, p0.size)
    assert np.allclose(per_sample.sum(axis=0), analytic)


def test_affine_folding_is_exact(net):
    x = np.random.default_rng(2).normal(size=(4, 3))
    m, s, mu, sig = np.array([1.0, -2.0, 0.5]), np.array([2.0, 0.5, 3.0]), np.array([0.1, -0.3]), np.array([4.0, 0.2])
    folded = net.with_affine_io(m, s, mu, sig)
    assert np.allclose(folded.forward(x), mu + sig * net.forward((x - m) / s))


def test_npz_round_trip_without_pickle(net, tmp_path):
    path = tmp_path / "net.npz"
    net.save(path)
    with np.load(path, allow_pickle=False) as data:
        assert "activations" in data.files
    loaded = FeedForwardNetwork.load(path)
    x = np.array([0.1, 0.2, 0.3])
    assert loaded.activations == ["tanh", "logsig"]
    assert np.array_equal(loaded.forward(x), net.forward(x))


def test_rejects_unknown_activation():
    with pytest.raises(TrajectoryError, match="activation"):
        FeedForwardNetwork.initialise([1, 2, 1], "relu", np.random.default_rng(0))


def _regression_samples():
    x = np.linspace(-2, 2, 120)[:, None]
    return Samples(x, np.column_stack([np.sin(2 * x[:, 0]), 0.5 * x[:, 0] ** 2]))


@pytest.mark.parametrize("method, iterations, goal", [("lm", 100, 5e-3), ("gd", 3000, 5e-2)])
def test_training_fits_and_is_deterministic(method, iterations, goal):
    samples = _regression_samples()

    def run(seed):
        net = FeedForwardNetwork.initialise([1, 8, 2], "tanh", np.random.default_rng(seed))
        return fit_network(net, samples, method, iterations)

    first, again, other = run(5), run(5), run(6)
    rms = max(first.rms["value"])
    print(f"\n{method}: {first.iterations} iterations, rms {rms:.2e}, loss {first.losses[0]:.3e} -> {first.losses[-1]:.3e}")
    assert rms < goal
    assert first.losses[-1] < 0.01 * first.losses[0]
    assert np.array_equal(first.network.get_params(), again.network.get_params())
    assert not np.array_equal(first.network.get_params(), other.network.get_params())


def test_derivative_loss_fits_rates_and_accelerations():
    """A net trained on values + rates + accelerations of y = sin(2x) along x(t) = t matches all three."""
    x = np.linspace(-1.5, 1.5, 80)[:, None]
    ones, zeros = np.ones_like(x), np.zeros_like(x)
    samples = Samples(x, np.sin(2 * x), ones, zeros, 2 * np.cos(2 * x), -4 * np.sin(2 * x), 0.5, 0.25)
    net = FeedForwardNetwork.initialise([1, 8, 1], "tanh", np.random.default_rng(0))
    result = fit_network(net, samples, "lm", 200)
    assert result.rms["value"][0] < 1e-4
    assert result.rms["rate"][0] < 1e-3
    assert result.rms["acceleration"][0] < 1e-2


def test_levenberg_marquardt_jacobian_matches_finite_differences():
    """The residual Jacobian LM uses (all three channels, per-sample weights) against differences of the residuals."""
    from nd_trajectory.fit import _Problem

    rng = np.random.default_rng(4)
    x, v, w = rng.normal(size=(3, 9, 2))
    y, yd, ydd = rng.normal(size=(3, 9, 3))
    samples = Samples(x, y, v, w, yd, ydd, 0.7, 0.3, weights=rng.uniform(0.5, 2.0, size=9))
    net = FeedForwardNetwork.initialise([2, 5, 3], "tanh", rng)
    problem = _Problem(net, samples)
    p0 = problem.net.get_params()

    def residuals(p):
        problem.net.set_params(p)
        return problem.flat(problem.residuals(problem.jet()))

    eps = 1e-6
    fd = np.column_stack([(residuals(p0 + eps * e) - residuals(p0 - eps * e)) / (2 * eps) for e in np.eye(p0.size)])
    problem.net.set_params(p0)
    jac = problem.jacobian(problem.jet())
    assert jac.shape == fd.shape == (3 * 9 * 3, p0.size)
    assert np.allclose(jac, fd, atol=1e-6)
    grad = problem.gradient(problem.jet(), problem.residuals(problem.jet()))
    assert np.allclose(grad, jac.T @ residuals(p0), atol=1e-8)
