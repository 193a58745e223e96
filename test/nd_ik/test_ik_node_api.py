"""The solver interface the IK node uses: parameter snapshot factories, start/advance on task references."""

import numpy as np
import pytest
from ik_helpers import arm, circle_sample, position_task

from nd_common.errors import ConfigError
from nd_common.params import Schema
from nd_common.records import TaskReference, ViaPoint
from nd_ik.clik import ClikSolver, make_inverse
from nd_ik.ik_params import IK_PARAMS
from nd_ik.inverses import DampedLeastSquares
from nd_ik.mzn import MZnn
from nd_ik.via_points import ViaPointPlanner

SCHEMA = Schema("nd_ik", IK_PARAMS)
Q0 = np.array([-0.107, -0.55, 2.107])
CENTRE = (1.45, 0.0)


def reference(k, dt=1e-3, via_per_second=None):
    t = k * dt
    via = None
    if via_per_second:
        index = int(np.floor(t * via_per_second + 1e-9)) + 1  # as the trajectory node announces them
        t_via = index / via_per_second
        via = ViaPoint(round(t_via * 1e9), {"ee": circle_sample(t_via, centre=CENTRE)})
    return TaskReference(round(t * 1e9), "base_link", {"ee": circle_sample(t, centre=CENTRE)}, via)


def test_make_inverse_from_a_snapshot():
    mzn = make_inverse(SCHEMA.validate({"inverse.kind": "mzn", "inverse.mzn.gamma": 7.0, "inverse.mzn.damping": 0.08}))
    assert isinstance(mzn, MZnn) and (mzn.gamma, mzn.damping, mzn.p) == (7.0, 0.08, 3)
    dls = make_inverse(SCHEMA.validate({"inverse.kind": "dls", "inverse.dls.damping": 0.02}))
    assert isinstance(dls, DampedLeastSquares) and dls.damping == 0.02
    with pytest.raises(ConfigError, match=r"inverse\.kind"):
        SCHEMA.validate({"inverse.kind": "svd"})


def test_clik_from_params_start_and_advance():
    params = SCHEMA.validate({"clik.gain_per_s": [15.0, 25.0]})
    solver = ClikSolver.from_params(arm(), position_task(), make_inverse(params), params)
    assert np.array_equal(solver.gain, [15.0, 25.0]) and solver.jacobian_rate_method == "analytic"
    previous = reference(0)
    result = solver.start(Q0, previous, 0.0)
    for k in range(1, 200):
        current = reference(k)
        result = solver.advance(previous, current, k * 1e-3, 1e-3)
        previous = current
    assert result.diagnostics.task_error < 2e-3
    assert solver.statistics()["divergence_resets"] == 0


def test_via_point_planner_takes_the_announced_via_points():
    params = SCHEMA.validate({"via.method": "linear"})
    planner = ViaPointPlanner.from_params(arm(), position_task(), params)
    previous = reference(0, via_per_second=20)
    result = planner.start(Q0, previous, 0.0)
    assert planner.totals.counts["via_points"] == 1 and np.allclose(result.q, Q0)
    for k in range(1, 301):
        current = reference(k, via_per_second=20)
        result = planner.advance(previous, current, k * 1e-3, 1e-3)
        previous = current
        if k % 50 == 0:  # at a via time the reference passes through the via point's IK solution
            assert result.diagnostics.task_error < 1e-8
    assert planner.totals.counts["via_points"] == 7  # via points 1..7 announced by t = 0.3 s
    assert planner.statistics()["ik_failures"] == 0 and result.diagnostics.condition_number < 10
