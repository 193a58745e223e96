"""ZMP preview control of the linear inverted pendulum (nd_trajectory.zmp_preview, ROS-free)."""

import numpy as np
import pytest

from nd_trajectory.errors import TrajectoryError
from nd_trajectory.zmp_preview import (
    PreviewConfig,
    cart_table_model,
    preview_com,
    preview_gains,
    solve_dare,
)

CONFIG = PreviewConfig(com_height_m=0.86)


def test_the_riccati_solution_satisfies_its_equation():
    a, b, c = cart_table_model(0.86, 0.005)
    a_aug = np.zeros((4, 4))
    a_aug[0, 0], a_aug[0, 1:], a_aug[1:, 1:] = 1.0, c @ a, a
    b_aug = np.concatenate([[c @ b], b])
    q = np.diag([1.0, 0.0, 0.0, 0.0])
    r = 1e-6
    p = solve_dare(a_aug, b_aug, q, r)
    pb = p @ b_aug
    residual = q + a_aug.T @ p @ a_aug - np.outer(a_aug.T @ pb, a_aug.T @ pb) / (r + b_aug @ pb) - p
    assert np.max(np.abs(residual)) < 1e-8 * np.max(np.abs(p))
    closed_loop = a_aug - np.outer(b_aug, (b_aug @ p @ a_aug) / (r + b_aug @ pb))
    assert np.max(np.abs(np.linalg.eigvals(closed_loop))) < 1.0  # the optimal loop is stable


def test_the_zmp_follows_a_step_and_the_com_moves_before_it():
    reference = np.zeros((1200, 1))
    reference[400:, 0] = 0.1
    plan = preview_com(reference, CONFIG)
    zmp, com = plan.zmp[:, 0], plan.state[:, 0, 0]
    assert com[399] > 0.02  # anticipation: the COM is on its way before the reference moves
    assert np.max(np.abs(zmp[:380])) < 2e-3  # ... with the ZMP still at the old point
    assert np.max(np.abs(zmp[420:] - 0.1)) < 1e-3
    assert abs(com[-1] - 0.1) < 1e-3 and abs(plan.state[-1, 1, 0]) < 1e-3  # comes to rest over the new point


def test_between_samples_the_com_is_the_held_jerks_cubic():
    reference = np.zeros((600, 2))
    reference[200:, 0], reference[300:, 1] = 0.2, -0.1
    plan = preview_com(reference, CONFIG, t0_s=-0.5)
    t = np.linspace(-0.5, 2.4, 3001)
    _value, rate, acceleration = plan.at(t)
    h = 1e-6
    assert np.max(np.abs((plan.at(t + h)[0] - plan.at(t - h)[0]) / (2 * h) - rate)) < 1e-5
    assert np.max(np.abs((plan.at(t + h)[1] - plan.at(t - h)[1]) / (2 * h) - acceleration)) < 1e-3
    samples = -0.5 + np.arange(599) * CONFIG.dt_s
    assert np.allclose(plan.at(samples)[0], plan.state[:599, 0], atol=1e-12)  # through the samples
    for time in (-0.5, 0.1234, 1.0, 2.99, 5.0):
        for one, many in zip(plan.at_time(time), plan.at(np.array([time])), strict=True):
            assert np.allclose(one, many[0], atol=1e-12)


def test_gains_decay_over_the_preview():
    gains = preview_gains(CONFIG)
    assert gains.preview.size == 320
    assert abs(gains.preview[-1]) < 0.02 * abs(gains.preview).max()


@pytest.mark.parametrize("kwargs", [{"com_height_m": 0.0}, {"com_height_m": 0.8, "dt_s": 0.0},
                                    {"com_height_m": 0.8, "preview_s": 0.001}, {"com_height_m": 0.8, "jerk_weight": 0.0}])
def test_a_bad_configuration_is_refused(kwargs):
    with pytest.raises(TrajectoryError):
        PreviewConfig(**kwargs)


def test_a_non_finite_reference_is_refused():
    with pytest.raises(TrajectoryError):
        preview_com(np.array([[0.0], [np.nan]]), CONFIG)
