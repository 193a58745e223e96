"""Superquadric APF (eq. 5.3-5.10): pseudo-distance fixed point, gradient vs finite differences, planner."""

import numpy as np
import pytest

from nd_ik.apf import ApfPlanner, ApfSettings, AttractiveWell, GlobalPotential, SuperquadricRepulsion
from nd_ik.errors import IkError

CENTRE = np.array([0.0, 0.0, np.pi])
WIDTHS = np.array([np.inf, 0.3, 0.3])  # q1 free, as for the arm's singular configurations


def obstacle(**kw):
    params = {"gain": 1e-3, "alpha": 4.0, "beta_n": 1.0} | kw
    return SuperquadricRepulsion(CENTRE, WIDTHS, **params)


def test_pseudo_distance_is_the_fixed_point_of_eq_5_5_and_5_6():
    rep = obstacle()
    rng = np.random.default_rng(5)
    for q in CENTRE + np.column_stack([rng.uniform(-3, 3, 50), rng.uniform(-0.8, 0.8, (50, 2))]):
        d = rep.pseudo_distance(q)
        if d.inside:
            assert np.abs(rep.normalised_offset(q)).max() <= 1.0
            continue
        z = rep.normalised_offset(q)
        n = 1.0 / (1.0 - np.exp(-rep.alpha * rep.beta_n * d.k))  # eq. 5.6
        k = np.mean(np.abs(z) ** (2 * n)) ** (1 / (2 * n)) - 1.0  # eq. 5.5, equal widths: weights 1, c_i from eq. 5.4
        assert d.k == pytest.approx(k, rel=1e-9, abs=1e-12)
        assert d.n == pytest.approx(n, rel=1e-9)
        assert d.iterations <= 12


def test_pseudo_distance_limits_and_free_joint():
    rep = obstacle()
    corner = CENTRE + np.array([5.0, 0.15, 0.15])  # the n-ellipse passes the box corners for every n
    assert rep.pseudo_distance(corner).k == pytest.approx(0.0, abs=1e-12)
    assert rep.pseudo_distance(CENTRE + np.array([0.0, 0.1, 0.0])).inside
    far = rep.pseudo_distance(CENTRE + np.array([0.0, 3.0, 0.0]))
    assert far.n == pytest.approx(1.0, abs=1e-6)  # n -> 1 far away (a sphere)
    near = rep.pseudo_distance(CENTRE + np.array([0.0, 0.151, 0.0]))
    assert near.n > 50  # n -> inf at the buffer (a box)
    q = CENTRE + np.array([0.0, 0.4, -0.2])
    assert rep.potential(q) == rep.potential(q + np.array([1.7, 0.0, 0.0]))  # free joint
    assert rep.potential(q) == pytest.approx(rep.potential(q + np.array([0.0, 2 * np.pi, 0.0])))  # periodic


@pytest.mark.parametrize("offset", [[0.3, 0.2, 0.05], [0.0, -0.16, 0.01], [2.0, 0.5, -0.7], [0.0, 0.25, 0.25]])
def test_repulsive_gradient_matches_finite_differences(offset):
    rep = obstacle()
    q = CENTRE + np.array(offset)
    h = 1e-7
    numeric = np.array([(rep.potential(q + h * e) - rep.potential(q - h * e)) / (2 * h) for e in np.eye(3)])
    assert np.allclose(rep.gradient(q), numeric, rtol=1e-5, atol=1e-10 * max(1.0, np.abs(numeric).max()))
    assert rep.gradient(q)[0] == 0.0


def test_global_potential_is_the_sum_and_its_gradient():
    well = AttractiveWell(np.array([0.2, 0.5, 2.5]), kappa=2.0)
    reps = [obstacle(), SuperquadricRepulsion(np.zeros(3), WIDTHS, gain=2e-3, alpha=3.0)]
    total = GlobalPotential(well, reps)
    q = np.array([0.1, 0.3, 2.8])
    assert total.potential(q) == pytest.approx(well.potential(q) + sum(r.potential(q) for r in reps))
    h = 1e-7
    numeric = np.array([(total.potential(q + h * e) - total.potential(q - h * e)) / (2 * h) for e in np.eye(3)])
    assert np.allclose(total.gradient(q), numeric, rtol=1e-5)


def test_planner_goes_round_an_obstacle_between_start_and_goal():
    """Start and goal on opposite sides of the singular point: the straight line crosses the buffer."""
    rep = obstacle(gain=5e-3)
    start, goal = CENTRE + np.array([0.0, -0.4, 0.0]), CENTRE + np.array([0.1, 0.4, 0.0])
    path = ApfPlanner([rep]).plan(start, goal)
    assert path.reached and not path.forced
    assert np.allclose(path.points[0], start) and np.allclose(path.points[-1], goal)
    assert all(not rep.contains(p) for p in path.points)
    assert path.min_pseudo_distance > 0.0
    straight = [start + s * (goal - start) for s in np.linspace(0, 1, 101)]
    assert any(rep.contains(p) for p in straight)


def test_symmetric_saddle_stall_is_escaped():
    """Goal straight behind the obstacle: descent alone stalls in front of it; the planner escapes."""
    rep = obstacle(gain=5e-2)
    start, goal = CENTRE + np.array([0.0, -0.5, 0.0]), CENTRE + np.array([0.0, 0.5, 0.0])
    path = ApfPlanner([rep], ApfSettings(max_iterations=3000)).plan(start, goal)
    assert path.reached and not path.forced
    assert path.stalls >= 1 and path.tangential_escapes >= 1
    assert all(not rep.contains(p) for p in path.points)


def test_goal_next_to_the_buffer_is_reached_by_annealing():
    rep = obstacle(gain=5e-2)
    start, goal = CENTRE + np.array([0.0, 0.8, 0.3]), CENTRE + np.array([0.0, 0.17, 0.05])
    path = ApfPlanner([rep]).plan(start, goal)
    assert path.reached and path.gain_reductions >= 1
    assert np.linalg.norm(path.points[-2] - goal) < 1e-3


def test_bad_parameters_raise():
    with pytest.raises(IkError, match="widths"):
        SuperquadricRepulsion(CENTRE, np.full(3, np.inf))
    with pytest.raises(IkError, match="gain"):
        SuperquadricRepulsion(CENTRE, WIDTHS, gain=0.0)
    with pytest.raises(IkError, match="kappa"):
        AttractiveWell(CENTRE, kappa=-1.0)
    with pytest.raises(IkError, match="eta"):
        ApfPlanner([], ApfSettings(eta=0.0))
