"""Per-joint PD gains capped by the effective joint inertia (docs/ARCHITECTURE.md, Thesis pitfalls)."""

import numpy as np
import pinocchio as pin
import pytest

from nd_common.errors import ConfigError
from nd_control.joint_gains import capped_pd_gains, effective_joint_inertia
from nd_model.robot_model import RobotModel
from nd_model.robots.atlas import ATLAS_URDF

STANCE = {"l_leg_hpy": -0.4, "r_leg_hpy": -0.4, "l_leg_kny": 0.9, "r_leg_kny": 0.9, "l_leg_aky": -0.5,
          "r_leg_aky": -0.5, "l_arm_shx": -1.3, "r_arm_shx": 1.3, "l_arm_ely": 0.3, "r_arm_ely": 0.3}


@pytest.fixture(scope="module")
def atlas():
    return RobotModel(ATLAS_URDF, floating_base=True)


def stance(robot):
    return np.array([STANCE.get(n, 0.0) for n in robot.joint_names])


def test_gains_are_capped_by_effective_inertia(atlas):
    q = stance(atlas)
    inertia = effective_joint_inertia(atlas, q)
    mass = pin.crba(atlas.model, atlas.model.createData(), atlas.full_q(q))
    mass = np.triu(mass) + np.triu(mass, 1).T
    assert np.allclose(inertia, 1 / np.diag(np.linalg.inv(mass))[atlas.v_index], rtol=1e-9)
    names = atlas.joint_names
    kp, kd = capped_pd_gains(names, inertia, 0.001, kp_nominal={"*_arm_*": 300.0, "*": 1000.0}, kd_nominal=50.0)
    assert np.all(kd <= 0.5 * inertia / 0.001 + 1e-12) and np.all(kp <= 0.25e6 * inertia + 1e-9)
    wrist, knee = names.index("l_arm_wry"), names.index("l_leg_kny")
    assert kd[wrist] < 5 and kd[knee] == 50.0 and kp[knee] == 1000.0 and kp[names.index("l_arm_shx")] == 300.0


def test_gain_errors_name_the_key(atlas):
    inertia = np.ones(atlas.n_joints)
    with pytest.raises(ConfigError, match="kp_nominal"):
        capped_pd_gains(atlas.joint_names, inertia, 0.001, kp_nominal={"*_leg_*": 1000.0})
    with pytest.raises(ConfigError, match="inertia_kgm2"):
        capped_pd_gains(atlas.joint_names, inertia[:3], 0.001)
