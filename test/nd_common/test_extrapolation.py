"""The constant-acceleration extrapolation the IK and the trajectory node use between solves."""

import numpy as np

from nd_common.extrapolation import constant_acceleration


def test_a_constant_acceleration_motion_is_continued_exactly():
    """Dyadic numbers: every product and sum is exact, so the formula's result is the motion itself, bit for bit."""
    x0, v0, a = np.array([0.5, -1.25, 3.0]), np.array([0.25, 2.0, -0.75]), np.array([2.0, -4.0, 0.5])
    for h in (0.0, 0.125, 0.5, 2.0):
        x, v, acc = constant_acceleration(x0, v0, a, h)
        assert x.tolist() == (x0 + v0 * h + a * (h * h / 2)).tolist()
        assert v.tolist() == (v0 + a * h).tolist()
        assert acc is a


def test_the_expression_is_the_ik_one_bit_for_bit():
    """The formula the IK node used inline before it moved here (any reordering would change the last bits)."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        x0, v0, a = rng.normal(size=(3, 28))
        h = float(rng.uniform(0.0, 0.01))
        x, v, _ = constant_acceleration(x0, v0, a, h)
        assert x.tolist() == (x0 + h * v0 + 0.5 * h * h * a).tolist()
        assert v.tolist() == (v0 + h * a).tolist()


def test_the_error_on_a_curved_motion_is_third_order():
    """On sin(ω t): |x error| ≤ ω³ h³ / 6 and |x' error| ≤ ω³ h² / 2, and it is not zero."""
    omega, t0 = 3.0, 0.4
    for h in (1e-3, 2e-3, 4e-3):
        x, v, _ = constant_acceleration(np.array([np.sin(omega * t0)]), np.array([omega * np.cos(omega * t0)]),
                                        np.array([-omega**2 * np.sin(omega * t0)]), h)
        err_x = abs(x[0] - np.sin(omega * (t0 + h)))
        err_v = abs(v[0] - omega * np.cos(omega * (t0 + h)))
        assert 0.0 < err_x <= omega**3 * h**3 / 6 * (1 + 1e-6)
        assert 0.0 < err_v <= omega**3 * h**2 / 2 * (1 + 1e-6)
