"""Task curves: values, exact phase derivatives, periodic C² keyframe splines."""

import math

import numpy as np
import pytest

from nd_trajectory.curves import (
    Circle,
    Constant,
    FigureEight,
    PiecewiseCurve,
    Sinusoid,
    curve_from_dict,
    curve_to_dict,
)
from nd_trajectory.errors import TrajectoryError

CURVES = [
    Circle((1.2, 0.4), 0.5),
    Circle((0.0, 0.0, 0.3), 0.8, direction=-1, phase_offset_rad=0.7),
    FigureEight((0.1, -0.2), (0.5, 0.5)),
    Sinusoid((0.0, 0.0, 0.7), (0.0, 0.0, 0.1)),
    Constant((0.3, 0.2)),
    PiecewiseCurve(np.array([0.0, 1.0, 2.5, 4.0, 5.5]), np.array([[0, 0], [1, 0.5], [0.5, 1.0], [-0.5, 0.2], [-0.2, -0.4]])),
]


@pytest.mark.parametrize("curve", CURVES, ids=lambda c: type(c).__name__)
def test_derivatives_match_finite_differences(curve):
    theta = np.linspace(0.0, 2 * math.pi, 57)
    v, d1, d2 = curve.evaluate(theta)
    assert v.shape == (57, curve.dimension)
    eps = 1e-5
    assert np.allclose(d1, (curve.value(theta + eps) - curve.value(theta - eps)) / (2 * eps), atol=1e-7)
    eps = 1e-4
    fd2 = (curve.value(theta + eps) - 2 * v + curve.value(theta - eps)) / eps**2
    assert np.allclose(d2, fd2, atol=1e-4)
    for i in range(0, 57, 8):
        assert np.allclose(curve.value_at(theta[i]), v[i])
    assert np.allclose(curve.value(theta[0]), curve.value(theta[-1]))  # periodic


def test_shapes_are_what_they_say():
    c = Circle((1.0, 2.0), 0.5)
    v = c.value(np.linspace(0, 2 * math.pi, 100))
    assert np.allclose(np.linalg.norm(v - [1.0, 2.0], axis=1), 0.25)
    assert np.allclose(c.value(0.0), [1.25, 2.0]) and np.allclose(c.value(math.pi / 2), [1.0, 2.25])
    assert np.allclose(Circle((0.0, 0.0), 1.0, -1).value(math.pi / 2), [0.0, -0.5])
    f8 = FigureEight((0.0, 0.0), (0.5, 0.5))
    th = np.linspace(0, 2 * math.pi, 50)
    assert np.allclose(f8.value(th), np.column_stack([0.5 * np.cos(th), -0.5 * np.sin(2 * th)]))
    assert np.allclose(f8.value(math.pi / 2), [0.0, 0.0]) and np.allclose(f8.value(3 * math.pi / 2), [0.0, 0.0])
    s = Sinusoid((0.0, 0.0, 0.7), (0.0, 0.0, 0.1))
    assert np.allclose(s.value(0.0), [0, 0, 0.8]) and np.allclose(s.value(math.pi), [0, 0, 0.6])


def test_piecewise_interpolates_and_is_c2_across_knots_and_the_wrap():
    phases = np.array([0.2, 1.0, 2.5, 4.0, 5.5])
    frames = np.array([[0.0], [1.0], [0.5], [-0.5], [-0.2]])
    curve = PiecewiseCurve(phases, frames)
    assert np.allclose(curve.value(phases), frames)
    eps = 1e-9
    for knot in [*phases, phases[0] + 2 * math.pi]:
        left, right = curve.evaluate(knot - eps), curve.evaluate(knot + eps)
        for a, b in zip(left, right, strict=True):
            assert np.allclose(a, b, atol=1e-6)


@pytest.mark.parametrize("curve", CURVES, ids=lambda c: type(c).__name__)
def test_dict_round_trip(curve):
    again = curve_from_dict(curve_to_dict(curve))
    theta = np.linspace(0, 6, 13)
    assert np.allclose(again.value(theta), curve.value(theta))


def test_bad_curves_are_rejected():
    with pytest.raises(TrajectoryError):
        Circle((1.0,), 0.5)
    with pytest.raises(TrajectoryError):
        PiecewiseCurve(np.array([0.0, 1.0]), np.zeros((2, 1)))
    with pytest.raises(TrajectoryError):
        PiecewiseCurve(np.array([0.0, 2.0, 1.0]), np.zeros((3, 1)))
    with pytest.raises(TrajectoryError):
        Sinusoid((0.0, 1.0), (0.1,))
