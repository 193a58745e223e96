"""The swing-foot target offset after a support switch: held, then blended out; its rates match finite
differences of its positions."""

import numpy as np
import pytest

from nd_common.records import TaskReference, TaskSample
from nd_ik.swing_start import SwingStartOffset

OFFSET = np.array([0.006, -0.004, 0.001])


def reference(t_s: float) -> TaskReference:
    swing = TaskSample("swing_foot", np.array([0.4 + 0.1 * t_s, 0.27, 0.0]),
                       linear_velocity=np.array([0.1, 0.0, 0.0]))
    return TaskReference(int(t_s * 1e9), "l_foot", {"swing_foot": swing, "com": TaskSample("com")})


def test_the_offset_is_held_then_blended_out():
    start = SwingStartOffset(hold_s=0.5, blend_s=1.0)
    assert start.applied(reference(1.0), 1.0).tasks["swing_foot"].position[1] == 0.27  # before any switch
    start.begin(2.0, OFFSET)
    for t_s, w in ((2.0, 1.0), (2.5, 1.0), (3.0, 0.5), (3.5, 0.0), (9.0, 0.0)):
        original = reference(t_s)
        shifted = start.applied(original, t_s)
        assert np.allclose(shifted.tasks["swing_foot"].position, original.tasks["swing_foot"].position + w * OFFSET)
        assert shifted.tasks["com"] is original.tasks["com"]  # the other tasks untouched
    assert start.weight(3.0)[1] == pytest.approx(-1.875)  # the smoothstep's steepest rate, 15/8 per blend


def test_the_offset_rates_match_finite_differences():
    start = SwingStartOffset(hold_s=0.2, blend_s=0.8)
    start.begin(0.0, OFFSET)
    h = 1e-6
    for t_s in (0.1, 0.3, 0.55, 0.9, 0.99):
        sample = start.applied(reference(t_s), t_s).tasks["swing_foot"]
        before = start.applied(reference(t_s - h), t_s - h).tasks["swing_foot"]
        after = start.applied(reference(t_s + h), t_s + h).tasks["swing_foot"]
        assert np.allclose(sample.linear_velocity, (after.position - before.position) / (2 * h), atol=1e-7)
        assert np.allclose(sample.linear_acceleration, (after.linear_velocity - before.linear_velocity) / (2 * h),
                           atol=1e-5)


def test_bad_times_are_refused():
    with pytest.raises(ValueError, match="blend_s"):
        SwingStartOffset(hold_s=0.5, blend_s=0.0)
