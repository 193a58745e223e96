"""Static inverse providers (exact, pinv, DLS eq. 6.8, variable damping) and the factory."""

import numpy as np
import pytest

from nd_ik.clik import make_inverse
from nd_ik.errors import IkError
from nd_ik.inverses import DampedLeastSquares, ExactInverse, PseudoInverse, VariableDamping, dls_inverse, dls_residual


def test_dls_inverse_matches_the_formula_and_the_svd_filter():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(3, 5))
    lam = 0.3
    expected = a.T @ np.linalg.inv(a @ a.T + lam ** 2 * np.eye(3))
    assert np.allclose(dls_inverse(a, lam), expected, atol=1e-12)
    u, s, vt = np.linalg.svd(a, full_matrices=False)
    assert np.allclose(dls_inverse(a, lam), vt.T @ np.diag(s / (s ** 2 + lam ** 2)) @ u.T, atol=1e-12)
    assert dls_residual(expected, a, lam) < 1e-12
    assert dls_residual(np.zeros((5, 3)), a, lam) == pytest.approx(np.linalg.norm(a))


def test_exact_and_pseudo_inverse():
    rng = np.random.default_rng(1)
    square = rng.normal(size=(3, 3))
    assert np.allclose(ExactInverse().inverse(square) @ square, np.eye(3), atol=1e-10)
    wide = rng.normal(size=(2, 3))
    assert np.allclose(wide @ PseudoInverse().inverse(wide), np.eye(2), atol=1e-12)
    with pytest.raises(IkError, match="square"):
        ExactInverse().inverse(wide)
    with pytest.raises(IkError, match="singular"):
        ExactInverse().inverse(np.array([[1.0, 2.0], [2.0, 4.0]]))


def test_variable_damping_rises_from_zero_to_the_maximum():
    provider = VariableDamping(max_damping=0.1, epsilon=0.2)
    assert provider.damping_squared(0.5) == 0.0
    assert provider.damping_squared(0.0) == pytest.approx(0.01)
    assert provider.damping_squared(0.1) == pytest.approx(0.01 * (1 - 0.25))
    far = np.diag([1.0, 0.5])
    assert np.allclose(provider.inverse(far), np.diag([1.0, 2.0]))
    near = np.diag([1.0, 0.05])
    x = provider.inverse(near)
    lam_sq = 0.01 * (1 - 0.0625)
    assert provider.damping == pytest.approx(np.sqrt(lam_sq))
    assert x[1, 1] == pytest.approx(0.05 / (0.05 ** 2 + lam_sq))


@pytest.mark.parametrize("provider", [ExactInverse(), PseudoInverse(), DampedLeastSquares(0.2),
                                      VariableDamping(max_damping=0.2, epsilon=5.0)])
def test_inverse_rate_is_the_derivative_of_the_formula(provider):
    rng = np.random.default_rng(2)
    rows = 3 if isinstance(provider, ExactInverse) else 2
    a0, a1 = rng.normal(size=(rows, 3)), rng.normal(size=(rows, 3))

    def a_of(t):
        return a0 + t * a1 + 0.3 * t * t * a0[:, ::-1]

    t, h = 0.4, 1e-6
    a, a_dot = a_of(t), a1 + 0.6 * t * a0[:, ::-1]
    numeric = (provider.inverse(a_of(t + h)) - provider.inverse(a_of(t - h))) / (2 * h)
    assert np.allclose(provider.inverse_rate(provider.inverse(a), a, a_dot), numeric, atol=1e-6)


def test_make_inverse_names_bad_kinds_and_parameters():
    assert make_inverse("dls", damping=0.1).damping == 0.1
    assert make_inverse("mzn", gamma=5.0, damping=0.05).is_dynamic
    assert isinstance(make_inverse("variable_dls", max_damping=0.1, epsilon=0.05), VariableDamping)
    with pytest.raises(IkError, match="unknown inverse kind"):
        make_inverse("svd")
    with pytest.raises(IkError, match="lambda"):
        make_inverse("dls", **{"lambda": 0.1})
    with pytest.raises(IkError, match="damping"):
        make_inverse("dls", damping=0.0)
