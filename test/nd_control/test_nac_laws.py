"""The neuro-adaptive laws (eq. 7.10-7.26) against finite differences and the Lyapunov derivative."""

import numpy as np
import pytest

from nd_control.nac import (
    control_law,
    hidden_layer,
    network_input,
    robustifying_term,
    sigma_prime_matrix,
    sigmoid,
    tuning_laws,
)

N, L = 3, 6
N_X = 1 + 5 * N


def random_case(seed: int):
    rng = np.random.default_rng(seed)
    x = network_input(*rng.normal(size=(5, N)))
    return dict(
        x=x,
        r=rng.normal(size=N),
        w_hat=rng.normal(size=(L + 1, N)),
        v_hat=0.3 * rng.normal(size=(N_X, L)),
        w_ideal=rng.normal(size=(L + 1, N)),
        v_ideal=0.3 * rng.normal(size=(N_X, L)),
        mass=(lambda a: a @ a.T + N * np.eye(N))(rng.normal(size=(N, N))),
        kv=rng.uniform(5, 50, N),
    )


def test_sigmoid_is_logistic_and_saturates_without_overflow():
    z = np.linspace(-30, 30, 61)
    assert np.allclose(sigmoid(z), 1 / (1 + np.exp(-z)), atol=1e-15)
    with np.errstate(over="raise"):
        assert sigmoid(np.array([-1e4, 1e4])).tolist() == [0.0, 1.0]


def test_network_input_is_bias_then_the_five_signals():
    signals = np.arange(15.0).reshape(5, 3)
    x = network_input(*signals)
    assert x.shape == (16,)
    assert x[0] == 1.0 and np.array_equal(x[1:], signals.ravel())


@pytest.mark.parametrize("seed", range(3))
def test_sigma_prime_is_the_jacobian_of_sigma_with_a_zero_bias_row(seed):
    case = random_case(seed)
    z = case["v_hat"].T @ case["x"]
    _, slope = hidden_layer(case["v_hat"], case["x"])
    analytic = sigma_prime_matrix(slope)
    h = 1e-6
    numeric = np.zeros((L + 1, L))
    for j in range(L):
        dz = np.zeros(L)
        dz[j] = h
        plus = np.concatenate(([1.0], sigmoid(z + dz)))
        minus = np.concatenate(([1.0], sigmoid(z - dz)))
        numeric[:, j] = (plus - minus) / (2 * h)
    assert analytic.shape == (L + 1, L)
    assert np.all(analytic[0] == 0.0)
    assert np.allclose(analytic, numeric, atol=1e-9)


def central_gradient(objective, at: np.ndarray, h: float) -> np.ndarray:
    """d objective / d at, entry by entry, by central differences of step h."""
    gradient = np.zeros_like(at)
    for idx in np.ndindex(*at.shape):
        step = np.zeros_like(at)
        step[idx] = h
        gradient[idx] = (objective(at + step) - objective(at - step)) / (2 * h)
    return gradient


@pytest.mark.parametrize("seed", range(3))
def test_w_update_is_f_times_the_gradient_of_r_dot_the_linearised_output(seed):
    """kappa = 0: W' = F d/dW [r^T W^T (sigma_hat - sigma_hat' V^T x)], where sigma_hat' V^T x is
    the derivative of sigma(s V^T x) at s = 1 (finite differences, not sigma_prime_matrix)."""
    c = random_case(seed)
    sigma, slope = hidden_layer(c["v_hat"], c["x"])
    w_dot, _ = tuning_laws(c["w_hat"], c["v_hat"], c["x"], c["r"], sigma, slope, f=7.0, g=3.0, kappa=0.0)
    h = 1e-6
    scaled = [hidden_layer(c["v_hat"] * (1 + s), c["x"])[0] for s in (h, -h)]
    linearised = sigma - (scaled[0] - scaled[1]) / (2 * h)

    gradient = central_gradient(lambda w: c["r"] @ (w.T @ linearised), c["w_hat"], h)
    assert np.allclose(w_dot, 7.0 * gradient, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("seed", range(3))
def test_v_update_is_g_times_the_gradient_of_r_dot_the_network_output(seed):
    """kappa = 0: V' = G d/dV [r^T W^T sigma(V^T x)] (backpropagation through the hidden layer)."""
    c = random_case(seed)
    sigma, slope = hidden_layer(c["v_hat"], c["x"])
    _, v_dot = tuning_laws(c["w_hat"], c["v_hat"], c["x"], c["r"], sigma, slope, f=7.0, g=3.0, kappa=0.0)

    gradient = central_gradient(lambda v: c["r"] @ (c["w_hat"].T @ hidden_layer(v, c["x"])[0]), c["v_hat"], 1e-6)
    assert np.allclose(v_dot, 3.0 * gradient, rtol=1e-6, atol=1e-7)


def test_kappa_terms_decay_the_weights_in_proportion_to_the_filtered_error():
    c = random_case(4)
    sigma, slope = hidden_layer(c["v_hat"], c["x"])
    args = (c["w_hat"], c["v_hat"], c["x"], c["r"], sigma, slope)
    w0, v0 = tuning_laws(*args, f=7.0, g=3.0, kappa=0.0)
    w1, v1 = tuning_laws(*args, f=7.0, g=3.0, kappa=0.2)
    r_norm = np.linalg.norm(c["r"])
    assert np.allclose(w1 - w0, -0.2 * 7.0 * r_norm * c["w_hat"])
    assert np.allclose(v1 - v0, -0.2 * 3.0 * r_norm * c["v_hat"])


def test_robustifying_term_adds_damping_on_r():
    """tau = ... - v with v = -K_z(||Z|| + Z_b) r: the control gains +K_z(||Z|| + Z_b) along r."""
    r = np.array([0.3, -0.2, 0.1])
    v = robustifying_term(z_norm=4.0, r=r, kz=0.5, zb=2.0)
    tau = control_law(np.zeros(3), r, np.zeros(3), v)
    assert np.allclose(tau, 0.5 * (4.0 + 2.0) * r)
    assert r @ tau > 0


@pytest.mark.parametrize("seed", range(4))
def test_lyapunov_derivative_along_the_tuning_laws(seed):
    """d/dt of L = 1/2 r^T M r + 1/2 tr(W~^T F^-1 W~) + 1/2 tr(V~^T G^-1 V~) (eq. 7.24), by central
    differences along the exact closed loop M r' = f(x) - tau (eq. 7.5, constant M, V_m = 0,
    f = W^T sigma(V^T x) exactly) and the tuning laws, equals eq. 7.28:
    -r^T K_v r + kappa ||r|| tr(Z~^T Z_hat) + r^T (v + w), with w the remainder of eq. 7.21-7.22.
    The W~ and V~ cross terms of eq. 7.27 cancel only if eq. 7.25-7.26 are implemented exactly."""
    c = random_case(seed)
    f_gain, g_gain, kappa, kz, zb = 4.0, 2.5, 0.3, 0.7, 1.5
    x, r, mass, kv = c["x"], c["r"], c["mass"], c["kv"]
    w_ideal, v_ideal = c["w_ideal"], c["v_ideal"]
    sigma_ideal, _ = hidden_layer(v_ideal, x)
    f_true = w_ideal.T @ sigma_ideal

    def derivatives(r_, w_hat, v_hat):
        sigma, slope = hidden_layer(v_hat, x)
        z_norm = np.sqrt(np.sum(w_hat**2) + np.sum(v_hat**2))
        v = robustifying_term(z_norm, r_, kz, zb)
        tau = control_law(w_hat.T @ sigma, r_, kv, v)
        r_dot = np.linalg.solve(mass, f_true - tau)
        w_dot, v_dot = tuning_laws(w_hat, v_hat, x, r_, sigma, slope, f_gain, g_gain, kappa)
        return r_dot, w_dot, v_dot, v

    def lyapunov(r_, w_hat, v_hat):
        w_err, v_err = w_ideal - w_hat, v_ideal - v_hat
        return 0.5 * r_ @ mass @ r_ + 0.5 * np.sum(w_err**2) / f_gain + 0.5 * np.sum(v_err**2) / g_gain

    r_dot, w_dot, v_dot, v = derivatives(r, c["w_hat"], c["v_hat"])
    h = 1e-6
    numeric = (lyapunov(r + h * r_dot, c["w_hat"] + h * w_dot, c["v_hat"] + h * v_dot)
               - lyapunov(r - h * r_dot, c["w_hat"] - h * w_dot, c["v_hat"] - h * v_dot)) / (2 * h)

    sigma, slope = hidden_layer(c["v_hat"], x)
    sp = sigma_prime_matrix(slope)
    w_err, v_err = w_ideal - c["w_hat"], v_ideal - c["v_hat"]
    f_hat = c["w_hat"].T @ sigma
    first_order = w_err.T @ (sigma - sp @ c["v_hat"].T @ x) + c["w_hat"].T @ sp @ v_err.T @ x  # eq. 7.21
    w = (f_true - f_hat) - first_order  # eq. 7.22
    z_err_dot_z_hat = np.sum(w_err * c["w_hat"]) + np.sum(v_err * c["v_hat"])
    expected = -r @ (kv * r) + kappa * np.linalg.norm(r) * z_err_dot_z_hat + r @ (v + w)  # eq. 7.28
    assert numeric == pytest.approx(expected, rel=1e-6, abs=1e-6)
    # and the robustifying term's contribution is -K_z (||Z|| + Z_b) ||r||^2 <= 0
    assert r @ v < 0
