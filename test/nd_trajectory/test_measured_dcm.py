"""The measured DCM of step adjustment (nd_trajectory.measured_dcm): Atlas's COM from its joints and base
pose, in the support foot's level frame, its rate by differencing."""

import numpy as np
import pinocchio as pin
import pytest

from nd_common.dcm import pendulum_omega, point_in_level_frame
from nd_model.robot_model import RobotModel
from nd_model.robots import resolve_urdf
from nd_trajectory.measured_dcm import MeasuredDcm


@pytest.fixture(scope="module")
def atlas() -> RobotModel:
    return RobotModel(resolve_urdf("atlas/atlas.urdf"), floating_base=True)


def test_the_dcm_is_the_com_over_the_support_foot_plus_its_differenced_rate_over_omega(atlas):
    omega = pendulum_omega(0.86)
    dcm = MeasuredDcm(atlas, omega, velocity_time_constant_s=0.0)
    q = np.zeros(atlas.n_joints)
    yaw = pin.utils.rpyToMatrix(0.0, 0.0, 0.3)
    velocity = np.array([0.2, -0.1, 0.0])
    samples = []
    for k in range(3):
        base = pin.SE3(yaw, np.array([0.1, 0.0, 0.9]) + velocity * 0.001 * k)
        samples.append(dcm.update(q, base, "l_foot", 0.001))
    configuration = atlas.configuration(q, None, pin.SE3(yaw, np.array([0.1, 0.0, 0.9])))
    foot = configuration.frame_pose("l_foot")
    com = point_in_level_frame(configuration.com(), foot.rotation, foot.translation)
    np.testing.assert_allclose(samples[0], com, atol=1e-12)  # no rate yet
    # the whole robot translates: the COM relative to the foot stands still
    np.testing.assert_allclose(samples[2], com, atol=1e-9)


def test_a_moving_com_over_a_standing_foot_reads_as_its_rate(atlas):
    omega = pendulum_omega(0.86)
    dcm = MeasuredDcm(atlas, omega, velocity_time_constant_s=0.0)
    names = list(atlas.joint_names)
    q0 = np.zeros(atlas.n_joints)
    base = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.9]))
    joint = names.index("back_bkx")  # the torso leans: the COM moves, the foot does not
    values = []
    for k in range(2):
        q = q0.copy()
        q[joint] = 0.01 * k
        values.append((dcm.update(q, base, "l_foot", 0.001), atlas.configuration(q, None, base)))
    (_, first), (xi, second) = values
    foot = second.frame_pose("l_foot")
    c0 = point_in_level_frame(first.com(), foot.rotation, foot.translation)
    c1 = point_in_level_frame(second.com(), foot.rotation, foot.translation)
    np.testing.assert_allclose(xi, c1 + (c1 - c0) / 0.001 / omega, atol=1e-9)
