"""The solver interface the IK node uses: factories of the solver records, start/advance on task references."""

import numpy as np
import pytest
from ik_helpers import arm, circle_sample, position_task

from nd_common.errors import ConfigError
from nd_common.records import TaskReference, ViaPoint
from nd_ik.clik import ClikSolver, make_inverse
from nd_ik.config import IkConfig
from nd_ik.ik_params import ClikParams, InverseParams, PinvParams, ViaParams
from nd_ik.inverses import DampedLeastSquares, ExactInverse
from nd_ik.mzn import MZnn
from nd_ik.via_points import ViaPointPlanner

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


def test_make_inverse_from_the_record():
    mzn = make_inverse(IkConfig.from_params({"inverse.kind": "mzn", "inverse.mzn.gamma": 7.0,
                                             "inverse.mzn.damping": 0.08}).inverse)
    assert isinstance(mzn, MZnn) and (mzn.gamma, mzn.damping, mzn.p) == (7.0, 0.08, 3)
    dls = make_inverse(IkConfig.from_params({"inverse.kind": "dls", "inverse.dls.damping": 0.02}).inverse)
    assert isinstance(dls, DampedLeastSquares) and dls.damping == 0.02
    assert isinstance(make_inverse(InverseParams(kind="inverse")), ExactInverse)
    assert make_inverse(InverseParams(kind="dls"), damping=0.3).damping == 0.3  # keyword arguments override


@pytest.mark.parametrize(("key", "value", "problem"), [
    ("inverse.kind", "svd", "is not one of"),
    ("inverse.mzn.p", 2, "below the minimum"),
    ("inverse.pinv.rcond", "small", "expected float"),
    ("inverse.dls.damping", 0.0, "below the minimum"),
    ("inverse.variable_dls.epsilon", -1.0, "below the minimum"),
    ("clik.gain_per_s", 20.0, "expected a list of float"),
    ("via.method", "spline", "is not one of"),
    ("via.apf.max_iterations", 0, "below the minimum"),
])
def test_a_malformed_solver_key_is_named(key, value, problem):
    with pytest.raises(ConfigError, match=problem) as caught:
        IkConfig.from_params({key: value})
    assert caught.value.key == f"nd_ik.{key}"


def test_the_node_config_nests_the_solver_records():
    config = IkConfig.from_params({"inverse.kind": "pinv", "inverse.pinv.rcond": 1e-12, "clik.gain_per_s": [5.0],
                                   "via.apf.eta": 0.25})
    assert config.inverse == InverseParams(kind="pinv", pinv=PinvParams(rcond=1e-12))
    assert config.inverse.arguments() == {"rcond": 1e-12}
    assert config.clik == ClikParams(gain_per_s=(5.0,)) and config.via.apf.eta == 0.25


def test_clik_from_params_start_and_advance():
    config = IkConfig.from_params({"clik.gain_per_s": [15.0, 25.0]})
    solver = ClikSolver.from_params(arm(), position_task(), make_inverse(config.inverse), config.clik)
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
    planner = ViaPointPlanner.from_params(arm(), position_task(), ViaParams(method="linear"))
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
