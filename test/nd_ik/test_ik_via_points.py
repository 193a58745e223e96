"""Streaming via-point planner: IK at via points, linear and APF segments, the chapter-5 failure case."""

import numpy as np
import pytest
from ik_helpers import arm, circle_sample, position_task

from nd_ik.errors import IkError
from nd_ik.via_points import PathSegment, ViaPointPlanner

CENTRE = (1.45, 0.0)


def start_q(last_link_angle, point=(1.7, 0.0)):
    wx, wy = point[0] - 0.6 * np.cos(last_link_angle), point[1] - 0.6 * np.sin(last_link_angle)
    q2 = -np.arccos((wx * wx + wy * wy - 1.64) / 1.6)
    q1 = np.arctan2(wy, wx) - np.arctan2(0.8 * np.sin(q2), 1 + 0.8 * np.cos(q2))
    return np.array([q1, q2, last_link_angle - q1 - q2])


def drive(planner, q0, via_count, per_cycle=20, rate=1000):
    planner.reset(q0, 0.0)
    period = 1.0 / per_cycle
    for k in range(1, via_count + 1):
        planner.add_via_point(k * period, {"ee": circle_sample(k * period, centre=CENTRE)})
    times = np.arange(round(via_count * period * rate) + 1) / rate
    return times, [planner.sample(t) for t in times]


def cond(robot, stack, q):
    s = np.linalg.svd(stack.jacobian(robot.configuration(q)), compute_uv=False)
    return s[0] / s[-1]


def test_linear_segments_hit_the_via_solutions_at_constant_velocity():
    robot, stack = arm(), position_task()
    planner = ViaPointPlanner(robot, stack, "linear")
    times, samples = drive(planner, start_q(1.3), 8)  # the planner keeps the last 8 segments
    reports = planner.totals.reports
    assert all(r.ik_converged for r in reports)
    for r in reports:
        q, _, _ = planner.sample(r.t_s)
        assert np.allclose(q, r.q, atol=1e-12)
        x = stack.measure(robot.configuration(r.q))["ee"].position
        assert np.allclose(x, circle_sample(r.t_s, centre=CENTRE).position, atol=1e-9)
    mid = [s for t, s in zip(times, samples, strict=True) if 0.2 < t < 0.25]
    assert all(np.allclose(s[1], mid[0][1]) for s in mid)  # one segment: one velocity
    q_hold, qd_hold, _ = planner.sample(10.0)
    assert np.allclose(q_hold, reports[-1].q) and not qd_hold.any()


def test_path_segment_is_traversed_at_constant_speed_with_continuous_velocity():
    angles = np.linspace(0, np.pi / 2, 40)
    points = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(40)])
    segment = PathSegment(1.0, 1.5, points)
    q0, _, _ = segment.sample(1.0)
    q1, _, _ = segment.sample(1.5)
    assert np.allclose(q0, points[0]) and np.allclose(q1, points[-1])
    speeds = [np.linalg.norm(segment.sample(t)[1]) for t in np.linspace(1.01, 1.49, 50)]
    assert np.allclose(speeds, segment.length / 0.5, rtol=2e-3)
    dt = 1e-6
    for t in np.linspace(1.02, 1.48, 9):
        numeric = (segment.sample(t + dt)[0] - segment.sample(t - dt)[0]) / (2 * dt)
        assert np.allclose(segment.sample(t)[1], numeric, atol=1e-4)


def test_baseline_fails_and_apf_pipeline_does_not_on_the_designed_start():
    """The chapter-5 design over two cycles: q0 chosen so the unaware IK meets (0, 0, pi) at t = 1.5 s."""
    robot, stack = arm(), position_task()
    q0 = start_q(1.4597)
    results = {}
    for method in ("linear", "apf"):
        planner = ViaPointPlanner(robot, stack, method)
        _, samples = drive(planner, q0, 34)
        qs = np.array([s[0] for s in samples])
        results[method] = (max(cond(robot, stack, q) for q in qs[::5]), np.abs([s[1] for s in samples]).max(), planner)
    lin_cond, lin_qdot, _ = results["linear"]
    apf_cond, apf_qdot, apf = results["apf"]
    assert lin_cond > 1000 and lin_qdot > 40
    assert apf_cond < 10 and apf_qdot < 5
    assert all(r.ik_converged and not r.apf_forced for r in apf.totals.reports)
    assert apf.diagnostics.counts["buffer_entries"] == 0


def test_solutions_are_brought_into_the_joint_limits():
    robot = arm()
    planner = ViaPointPlanner(robot, position_task(), "linear")
    q = planner._into_limits(np.array([0.1, -0.5, 8.0]), np.array([0.0, 0.0, 2.0]))
    assert np.allclose(q, [0.1, -0.5, 8.0 - 2 * np.pi])


def test_bad_use_raises():
    planner = ViaPointPlanner(arm(), position_task(), "linear")
    with pytest.raises(IkError, match="before reset"):
        planner.add_via_point(0.1, {"ee": circle_sample(0.1)})
    planner.reset(start_q(1.3), 0.0)
    planner.add_via_point(0.1, {"ee": circle_sample(0.1, centre=CENTRE)})
    with pytest.raises(IkError, match="increase"):
        planner.add_via_point(0.1, {"ee": circle_sample(0.1, centre=CENTRE)})
    with pytest.raises(IkError, match="method"):
        ViaPointPlanner(arm(), position_task(), "spline")
