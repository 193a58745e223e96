"""Singularity map: the singular configurations of the arm's tasks found numerically (appendix A, DESIGN 7)."""

import numpy as np
import pytest
from ik_helpers import arm, position_task, square_task

from nd_ik.apf import wrap
from nd_ik.errors import IkError
from nd_ik.singularity_map import SingularityMapper, singularity_map


def as_set(found):
    return {(tuple(np.round(wrap(s.center[~s.free]), 6)), tuple(s.free)) for s in found}


def test_square_task_is_singular_at_q2_n_pi_for_any_q1_q3():
    found = singularity_map(arm(), square_task(), resolution=25)  # odd grid: no grid point on q2 = 0
    assert as_set(found) == {((0.0,), (True, False, True)), ((-np.round(np.pi, 6),), (True, False, True))}
    assert all(s.sigma_min < 1e-8 for s in found)


def test_position_task_is_singular_only_with_all_links_collinear():
    found = singularity_map(arm(), position_task(), resolution=17)
    pi = np.round(np.pi, 6)
    expected = {(a, b) for a in (0.0, -pi) for b in (0.0, -pi)}
    assert {c for c, _ in as_set(found)} == expected
    assert all(tuple(s.free) == (True, False, False) for s in found)


def test_free_joint_detection_and_region_validation():
    mapper = SingularityMapper(arm(), position_task())
    assert mapper.free_joints(np.full(3, -np.pi), np.full(3, np.pi)).tolist() == [True, False, False]
    with pytest.raises(IkError, match="lower < upper"):
        singularity_map(arm(), position_task(), np.zeros(3), np.zeros(3))


def test_local_region_and_repulsions():
    """A region around the folded-wrist singularity returns just that one, ready for the APF."""
    found = singularity_map(arm(), position_task(), np.array([-0.5, -0.7, 2.4]), np.array([0.5, 0.6, 3.9]), resolution=9)
    assert len(found) == 1
    assert np.allclose(found[0].center[1:], [0.0, np.pi], atol=1e-6)
    repulsion = found[0].repulsion(0.3, gain=1e-3, alpha=4.0)
    assert np.isinf(repulsion.widths[0]) and repulsion.contains(np.array([2.0, 0.1, np.pi - 0.1]))
