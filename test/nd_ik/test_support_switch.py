"""Support-foot switching in the CLIK (issue 11): re-expressing the targets and the M-ZNN state at a
switch leaves the joint-rate reference unchanged (no transient) and keeps the M-ZNN near A'^dagger."""

import numpy as np
import pytest

from nd_common.records import TaskSample
from nd_ik.clik import ClikSolver
from nd_ik.humanoid import HumanoidTasks, JointWeights
from nd_ik.inverses import WeightedInverse
from nd_ik.mzn import MZnn
from nd_model.robot_model import RobotModel
from nd_model.robots.atlas import ATLAS_URDF, STANCE_RAD


@pytest.fixture(scope="module")
def atlas():
    return RobotModel(ATLAS_URDF, floating_base=True)


def test_rebase_keeps_the_joint_rate(atlas):
    q0 = np.clip(np.array([STANCE_RAD.get(n, 0.0) for n in atlas.joint_names]), atlas.lower, atlas.upper)
    tasks = HumanoidTasks(atlas)
    weights = JointWeights.from_patterns(atlas.joint_names).weights
    solver = ClikSolver(atlas, tasks.stack, WeightedInverse(MZnn(10.0, 0.01), weights), 20.0)
    measured = tasks.measure(atlas.configuration(q0))
    targets = {name: TaskSample(name, s.position + (0.002 if name == "com" else 0.0), s.quaternion_xyzw,
                                [0.01, 0.02, 0.0] if name == "com" else np.zeros(3))
               for name, s in measured.items()}
    solver.reset(q0, targets)
    for _ in range(50):  # let the M-ZNN settle
        result = solver.step(targets, targets, 0.005)
    before = solver._evaluate(solver.q, solver.x, targets, solver.inverse).qdot
    switched = tasks.switch_support(targets, atlas.configuration(solver.q))
    report = solver.rebase(tasks.stack)
    after = solver._evaluate(solver.q, solver.x, switched, solver.inverse).qdot
    assert report["link_fit"] < 1e-9  # the new rows are a linear map of the old ones
    # equal up to the old swing-foot error K e_sw, which the new frame does not carry (its target is the foot itself)
    assert np.max(np.abs(after - before)) < 1e-2 * np.max(np.abs(before))
    dls = solver.inverse.inverse(tasks.stack.jacobian(atlas.configuration(solver.q)))
    assert np.linalg.norm(solver.x - dls) / np.linalg.norm(dls) < 1e-2
    result = solver.step(switched, switched, 0.005)
    assert result.diagnostics.divergence_resets == 0
