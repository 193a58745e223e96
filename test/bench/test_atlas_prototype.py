"""The Atlas prototype's own controller and posture term (bench/atlas_prototype.py: bench-only code)."""

import sys
from pathlib import Path

import numpy as np
import pytest

from nd_control.load_sharing import LoadSharedGravity
from nd_ik.humanoid import HumanoidTasks, JointWeights
from nd_model.robot_model import RobotModel
from nd_model.robots.atlas import ATLAS_URDF, STANCE_RAD

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
import atlas_prototype as ap


@pytest.fixture(scope="module")
def atlas():
    return RobotModel(ATLAS_URDF, floating_base=True)


def stance(robot):
    return np.clip([STANCE_RAD.get(n, 0.0) for n in robot.joint_names], robot.lower, robot.upper)


def test_pd_controller_adds_feedback_and_clamps(atlas):
    gravity = LoadSharedGravity(atlas)
    limits = atlas.effort_limit
    controller = ap.PdLoadSharedGravityController(gravity, kp=100.0, kd=5.0, torque_limits_n_m=limits)
    q = stance(atlas)
    zero = np.zeros(atlas.n_joints)
    assert np.allclose(controller.compute(0.0, q, zero, q, zero, zero), np.clip(gravity.gravity_torques(q), -limits, limits))
    step = np.zeros(atlas.n_joints)
    step[0] = 0.01
    tau = controller.compute(0.0, q, zero, q + step, zero, zero)
    assert tau[0] - gravity.gravity_torques(q)[0] == pytest.approx(1.0)
    huge = controller.compute(0.0, q, zero, q + 10.0, zero, zero)
    assert np.all(np.abs(huge) <= limits) and controller.saturations > 0


def test_null_space_posture_does_not_disturb_the_tasks(atlas):
    tasks = HumanoidTasks(atlas)
    weights = JointWeights.from_patterns(atlas.joint_names)
    q = stance(atlas)
    posture = ap.NullSpacePosture(q + 0.1, gain_per_s=2.0, weights=weights)
    weighted = weights.scale_jacobian(tasks.jacobian(atlas.configuration(q)))
    rate = posture.joint_rate(q, weighted, np.linalg.pinv(weighted))
    assert np.linalg.norm(rate) > 0.05
    assert np.linalg.norm(tasks.jacobian(atlas.configuration(q)) @ rate) < 1e-9
