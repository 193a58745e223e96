"""Cubic Hermite interpolation of reference samples between two stamps."""

import numpy as np
import pytest

from nd_common.records import TaskSample
from nd_common.rotations import quaternion_from_rpy, rpy_from_quaternion
from nd_ik.errors import IkError
from nd_ik.interpolation import HermiteSegment


def cubic(t):
    return np.array([1 + 2 * t - t ** 2 + 0.5 * t ** 3, -t ** 3, 0.3]), np.array([2 - 2 * t + 1.5 * t ** 2, -3 * t ** 2, 0.0])


def test_hermite_reproduces_a_cubic_and_its_endpoints():
    t0, t1 = 0.2, 0.7
    (p0, v0), (p1, v1) = cubic(t0), cubic(t1)
    previous, current = {"a": TaskSample("a", p0, linear_velocity=v0)}, {"a": TaskSample("a", p1, linear_velocity=v1)}
    segment = HermiteSegment(previous, current, t1 - t0)
    for s in (0.0, 0.1, 0.25, 0.5):
        p, v = cubic(t0 + s)
        sample = segment.sample(s)["a"]
        assert np.allclose(sample.position, p, atol=1e-12) and np.allclose(sample.linear_velocity, v, atol=1e-12)


def test_planar_rotation_at_constant_rate_across_pi():
    omega, duration = 3.0, 0.2
    start, end = 3.0, 3.0 + omega * duration  # crosses +pi
    previous = {"a": TaskSample("a", quaternion_xyzw=quaternion_from_rpy(0, 0, start), angular_velocity=[0, 0, omega])}
    current = {"a": TaskSample("a", quaternion_xyzw=quaternion_from_rpy(0, 0, end), angular_velocity=[0, 0, omega])}
    sample = HermiteSegment(previous, current, duration).sample(0.13)["a"]
    yaw = rpy_from_quaternion(sample.quaternion_xyzw)[2]
    assert np.isclose(np.angle(np.exp(1j * (yaw - (start + omega * 0.13)))), 0.0, atol=1e-12)
    assert np.allclose(sample.angular_velocity, [0, 0, omega])


def test_bad_segments_raise():
    with pytest.raises(IkError, match="lacks"):
        HermiteSegment({}, {"a": TaskSample("a")}, 0.1)
    with pytest.raises(IkError, match="duration"):
        HermiteSegment({"a": TaskSample("a")}, {"a": TaskSample("a")}, 0.0)
