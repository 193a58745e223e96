"""The COP limit: a loaded foot's ankle torques bounded to what its sole can carry."""

import numpy as np
import pinocchio as pin
import pytest

from nd_common.errors import ConfigError
from nd_control.config import ControlParams, make_controller
from nd_control.controller import ControlError
from nd_control.cop_limit import CopLimit, SoleSpec
from nd_model.robot_model import RobotModel
from nd_model.robots import ROBOTS_DIR, THREE_LINK_URDF
from nd_tools.support_polygon import sole_box

ATLAS_URDF = ROBOTS_DIR / "atlas" / "atlas.urdf"
NAMES = ("joint1", "joint2", "joint3")


def test_the_ankle_torques_of_a_cop_are_its_moment_arm_times_the_load():
    """tau = -J^T f for a vertical force F at a point p of the flat Atlas sole (Pinocchio): the pitch
    joint carries p_x F, the roll joint -p_y F, as the module's law says."""
    model = pin.buildModelFromUrdf(str(ATLAS_URDF))
    data = model.createData()
    q = pin.neutral(model)  # legs straight, feet level
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    foot = model.getFrameId("l_foot")
    jacobian = pin.getFrameJacobian(model, data, foot, pin.LOCAL_WORLD_ALIGNED)
    assert np.allclose(data.oMf[foot].rotation, np.eye(3))
    force_n = 700.0
    for cop in ([0.15, 0.0], [-0.07, 0.0], [0.02, 0.05], [0.1, -0.04]):
        arm_m = np.array([cop[0], cop[1], -0.081])  # to the sole
        point_jacobian = jacobian[:3] - pin.skew(arm_m) @ jacobian[3:]
        tau = -point_jacobian.T @ np.array([0.0, 0.0, force_n])
        pitch = model.joints[model.getJointId("l_leg_aky")].idx_v
        roll = model.joints[model.getJointId("l_leg_akx")].idx_v
        assert tau[pitch] == pytest.approx(cop[0] * force_n, abs=1e-9)
        assert tau[roll] == pytest.approx(-cop[1] * force_n, abs=1e-9)


def urdf_sole(foot: str) -> tuple[float, float, float]:
    """Atlas's sole around that ankle from the URDF's collision box: (x_min, x_max, half width) (m)."""
    (cx, cy, _), (length, width) = sole_box(ATLAS_URDF, foot)
    assert abs(cy) < 1e-9
    return cx - length / 2, cx + length / 2, width / 2


def atlas_sole() -> SoleSpec:
    return SoleSpec("l_foot", "joint1", "joint2", *urdf_sole("l_foot"))


def test_a_loaded_foot_is_bounded_and_a_lifted_one_is_not():
    sole = atlas_sole()
    assert (sole.x_min_m, sole.x_max_m, sole.half_width_m) == pytest.approx((-0.082, 0.178, 0.0624435))
    limit = CopLimit(NAMES, [sole], margin_m=0.01)
    effort = np.array([-200.0, 100.0, 5.0])
    assert limit.bound(effort) is effort and limit.limited_samples == 0  # no contact seen yet
    limit.update_contacts(0.0, {"l_foot": True}, {"l_foot": 800.0})
    bounded = limit.bound(effort)
    assert bounded == pytest.approx([800.0 * (-0.082 + 0.01), 800.0 * (0.0624435 - 0.01), 5.0])
    assert limit.limited_samples == 2 and effort[0] == -200.0  # the input is not changed
    inside = np.array([100.0, -20.0, 5.0])  # COP at x 0.125, y 0.025: inside
    assert limit.bound(inside) is inside and limit.limited_samples == 2
    assert limit.bound(np.array([150.0, 0.0, 0.0]))[0] == pytest.approx(800.0 * (0.178 - 0.01))
    limit.update_contacts(0.1, {"l_foot": False}, {"l_foot": 800.0})  # lifted (the force is stale)
    assert limit.bound(effort) is effort


def test_bad_settings_are_clear_errors():
    with pytest.raises(ControlError, match="not controlled"):
        CopLimit(NAMES, [SoleSpec("l_foot", "joint1", "nope", -0.1, 0.1, 0.05)])
    with pytest.raises(ControlError, match="empty"):
        CopLimit(NAMES, [SoleSpec("l_foot", "joint1", "joint2", -0.01, 0.01, 0.05)], margin_m=0.02)
    with pytest.raises(ConfigError, match=r"cop_limit\.left_joints"):
        ControlParams.from_params({"cop_limit.left_joints": ["joint1"]})
    with pytest.raises(ConfigError, match="cop_limit"):
        make_controller(ControlParams.from_params({"cop_limit.left_joints": ["joint1", "nope"]}),
                        RobotModel(THREE_LINK_URDF), NAMES)


def test_the_factory_attaches_it_after_the_control_law():
    model = RobotModel(THREE_LINK_URDF)
    values = {"controller.type": "pd", "pd.kp": [1000.0], "cop_limit.left_joints": ["joint1", "joint2"],
              "cop_limit.sole_x_m": [-0.05, 0.1], "cop_limit.sole_half_width_m": 0.05, "cop_limit.margin_m": 0.0}
    plain = make_controller(ControlParams.from_params({"controller.type": "pd", "pd.kp": [1000.0]}), model, NAMES)
    bounded = make_controller(ControlParams.from_params(values), model, NAMES)
    assert plain.cop_limit is None and bounded.uses_contacts
    bounded.update_contacts(0.0, {"l_foot": True}, {"l_foot": 100.0})
    q = np.array([0.1, 0.2, 0.3])
    args = (0.0, q, np.zeros(3), q + np.array([1.0, -1.0, 0.01]), np.zeros(3), np.zeros(3))
    free, held = plain.compute(*args), bounded.compute(*args)
    assert held[0] == pytest.approx(min(free[0], 10.0)) and held[1] == pytest.approx(max(free[1], -5.0))
    assert held[2] == pytest.approx(free[2]) and bounded.cop_limit.limited_samples >= 1


def test_the_walking_scenario_sole_is_the_urdf_sole():
    """atlas_walk_dynamic_cop's cop_limit sole (config numbers) is the URDF's collision box around each ankle."""
    from nd_tools.scenario import load_scenario

    control = load_scenario("atlas_walk_dynamic_cop").sections["nd_control"]
    for foot in ("l_foot", "r_foot"):
        x_min_m, x_max_m, half_width_m = urdf_sole(foot)
        assert control["cop_limit.sole_x_m"] == pytest.approx([x_min_m, x_max_m], abs=1e-3)
        assert control["cop_limit.sole_half_width_m"] == pytest.approx(half_width_m, abs=1e-3)
