"""Controller parameters and the factory the node calls."""

from types import SimpleNamespace

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_control.computed_torque import ComputedTorqueController
from nd_control.config import CONTROL_PARAMS, ControlParams, make_controller
from nd_control.nac import NeuroAdaptiveController
from nd_control.pd import PDController
from nd_model.perturbation import PlantPerturbation, write_perturbed_urdf
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF
NAMES = ("joint1", "joint2", "joint3")
SCHEMA = ControlParams.schema()
# Atlas's 28 joints in the five networks of table 8.1 (sizes from the thesis, names from the URDF).
ATLAS_GROUPS = {
    "left_leg": (8, ["l_leg_hpz", "l_leg_hpx", "l_leg_hpy", "l_leg_kny", "l_leg_aky", "l_leg_akx"]),
    "right_leg": (8, ["r_leg_hpz", "r_leg_hpx", "r_leg_hpy", "r_leg_kny", "r_leg_aky", "r_leg_akx"]),
    "left_arm": (10, ["l_arm_shy", "l_arm_shx", "l_arm_ely", "l_arm_elx", "l_arm_wry", "l_arm_wrx"]),
    "right_arm": (10, ["r_arm_shy", "r_arm_shx", "r_arm_ely", "r_arm_elx", "r_arm_wry", "r_arm_wrx"]),
    "body": (10, ["back_bkz", "back_bky", "back_bkx", "neck_ry"]),
}


@pytest.fixture(scope="module")
def model():
    return RobotModel(URDF)


def build(model, **values):
    return make_controller(ControlParams.from_params(values), model, NAMES)


def test_defaults_validate_and_build_one_network_of_ten(model):
    controller = build(model)
    assert isinstance(controller, NeuroAdaptiveController)
    assert [(n.group.name, n.group.joints, n.group.hidden) for n in controller.networks] == [("all", NAMES, 10)]
    assert np.array_equal(controller.limiter.limits_n_m, [400.0, 250.0, 120.0])
    assert controller.integrator == "heun" and controller.gains.f == 200.0


def test_every_type_builds(model):
    assert isinstance(build(model, **{"controller.type": "pd"}), PDController)
    assert isinstance(build(model, **{"controller.type": "computed_torque"}), ComputedTorqueController)
    pd = build(model, **{"controller.type": "pd", "pd.kp": [1.0, 2.0, 3.0], "pd.gravity_compensation": True,
                         "torque_limit.scale": 0.5})
    assert np.array_equal(pd.kp, [1.0, 2.0, 3.0]) and pd.gravity_model is not None
    assert np.array_equal(pd.limiter.limits_n_m, [200.0, 125.0, 60.0])


def test_computed_torque_can_use_another_urdf(model, tmp_path):
    heavy = write_perturbed_urdf(URDF, PlantPerturbation(mass_scale=1.3, payload_kg=0.0), tmp_path / "heavy.urdf")
    nominal = build(model, **{"controller.type": "computed_torque"})
    other = build(model, **{"controller.type": "computed_torque", "computed_torque.model_urdf": str(heavy)})
    q = np.array([0.1, 1.5, -1.0])
    args = (0.0, q, np.zeros(3), q, np.zeros(3), np.zeros(3))
    assert np.allclose(other.compute(*args), 1.3 * nominal.compute(*args))  # gravity only: scales with mass
    with pytest.raises(ConfigError, match=r"computed_torque\.model_urdf"):
        build(model, **{"controller.type": "computed_torque", "computed_torque.model_urdf": "/nonexistent.urdf"})


def test_computed_torque_mass_scale_is_the_scaled_urdf(model, tmp_path):
    heavy = write_perturbed_urdf(URDF, PlantPerturbation(mass_scale=1.3, payload_kg=0.0), tmp_path / "heavy.urdf")
    from_file = build(model, **{"controller.type": "computed_torque", "computed_torque.model_urdf": str(heavy)})
    scaled = build(model, **{"controller.type": "computed_torque", "computed_torque.model_mass_scale": 1.3})
    q, qdot = np.array([0.1, 1.5, -1.0]), np.array([0.4, -0.3, 0.8])
    args = (0.0, q, qdot, q + 0.01, qdot, np.array([1.0, -2.0, 0.5]))
    assert np.allclose(scaled.compute(*args), from_file.compute(*args), rtol=1e-12, atol=1e-10)
    assert not np.allclose(scaled.compute(*args), build(model, **{"controller.type": "computed_torque"}).compute(*args))


def test_per_joint_gains_as_a_map_keyed_by_joint_name(model):
    as_list = build(model, **{"controller.type": "pd", "pd.kp": [1.0, 2.0, 3.0]})
    as_map = build(model, **{"controller.type": "pd", "pd.kp.joint3": 3.0, "pd.kp.joint1": 1.0, "pd.kp.joint2": 2.0})
    assert np.array_equal(as_map.kp, as_list.kp)  # by name, whatever the order written
    nac = build(model, **{"nac.kv.joint1": 7.0, "nac.kv.joint2": 8.0, "nac.kv.joint3": 9.0})
    assert np.array_equal(nac.gains.kv, [7.0, 8.0, 9.0])
    with pytest.raises(ConfigError, match=r"nac\.kv\.joint3.*missing"):
        build(model, **{"nac.kv.joint1": 7.0, "nac.kv.joint2": 8.0})
    with pytest.raises(ConfigError, match=r"nac\.lambda\.elbow.*not a controlled joint"):
        build(model, **{f"nac.lambda.{j}": 5.0 for j in (*NAMES, "elbow")})
    with pytest.raises(ConfigError, match=r"pd\.kp.*both as a list and as a map"):
        build(model, **{"controller.type": "pd", "pd.kp": [1.0], **{f"pd.kp.{j}": 1.0 for j in NAMES}})
    with pytest.raises(ConfigError, match=r"nac\.kv\.joint1"):
        SCHEMA.validate({"nac.kv.joint1": -1.0})  # the list's item check, per entry


def test_groups_from_wildcard_keys(model):
    controller = build(model, **{"nac.groups.upper.joints": ["joint1", "joint2"], "nac.groups.upper.hidden": 6,
                                 "nac.groups.wrist.joints": ["joint3"]})
    assert [(n.group.name, n.group.hidden) for n in controller.networks] == [("upper", 6), ("wrist", 10)]


def test_group_learning_rates_and_the_gravity_prior(model):
    controller = build(model, **{"nac.groups.upper.joints": ["joint1", "joint2"], "nac.groups.upper.f": 20.0,
                                 "nac.groups.wrist.joints": ["joint3"], "nac.groups.wrist.g": 5.0, "nac.f": 300.0})
    assert [(net.f, net.g) for net in controller.networks] == [(20.0, 50.0), (300.0, 5.0)]
    q = np.array([0.1, 1.5, -1.0])
    args = (0.0, q, np.zeros(3), q, np.zeros(3), np.zeros(3))
    gravity = build(model, **{"controller.type": "pd", "pd.gravity_compensation": True, "pd.kp": [0.0]})
    prior = build(model, **{"nac.prior": "fixed_base"})
    assert np.allclose(prior.compute(*args) - build(model).compute(*args), gravity.compute(*args))
    with pytest.raises(ConfigError) as error:
        build(model, **{"nac.groups.wrist.joints": list(NAMES), "nac.groups.wrist.rate": 1.0})
    assert error.value.key.removeprefix("nd_control.") == "nac.groups.wrist.rate"


def test_atlas_table_8_1_groups():
    joints = [j for _, names in ATLAS_GROUPS.values() for j in names]
    values = {}
    for name, (hidden, names) in ATLAS_GROUPS.items():
        values[f"nac.groups.{name}.joints"] = names
        values[f"nac.groups.{name}.hidden"] = hidden
    fake_model = SimpleNamespace(joint_names=tuple(joints), effort_limit=np.full(len(joints), 100.0))
    controller = make_controller(ControlParams.from_params(values), fake_model, joints)
    assert len(joints) == 28
    assert [(n.group.name, len(n.index), n.group.hidden) for n in controller.networks] == [
        ("left_leg", 6, 8), ("right_leg", 6, 8), ("left_arm", 6, 10), ("right_arm", 6, 10), ("body", 4, 10)]
    tau = controller.compute(0.0, *np.zeros((5, 28)))
    assert tau.shape == (28,)


@pytest.mark.parametrize("values, key", [
    ({"nac.kv": [1.0, 2.0]}, "nac.kv"),
    ({"nac.kv": [0.0]}, "nac.kv"),
    ({"nac.lambda": "five"}, "nac.lambda"),
    ({"nac.integrator": "rk4"}, "nac.integrator"),
    ({"nac.f": -1.0}, "nac.f"),
    ({"controller.type": "lqr"}, "controller.type"),
    ({"nac.groups.arm.hidden": 4}, "nac.groups.arm.joints"),
    ({"nac.groups.arm.joints": ["joint1", "joint7"]}, "nac.groups.arm.joints"),
    ({"nac.groups.arm.joints": ["joint1", "joint1"]}, "nac.groups.arm.joints"),
    ({"nac.groups.arm.joints": ["joint1", "joint2"]}, "nac.groups"),
    ({"nac.groups.a.joints": ["joint1", "joint2", "joint3"], "nac.groups.b.joints": ["joint3"]}, "nac.groups.b.joints"),
    ({"nac.groups.arm.hidden": 0, "nac.groups.arm.joints": list(NAMES)}, "nac.groups.arm.hidden"),
    ({"nac.kappaa": 0.1}, "nac.kappaa"),
])
def test_bad_values_name_their_key(model, values, key):
    with pytest.raises(ConfigError) as error:
        build(model, **values)
    assert error.value.key.removeprefix("nd_control.") == key


def test_a_plain_dict_without_some_keys_uses_the_defaults(model):
    controller = make_controller(ControlParams.from_params({"controller.type": "pd"}), model, NAMES)
    assert np.array_equal(controller.kp, [250.0] * 3) and np.array_equal(controller.kd, [50.0] * 3)


def test_every_parameter_is_described():
    assert all(p.description for p in CONTROL_PARAMS)
    assert len({p.name for p in CONTROL_PARAMS}) == len(CONTROL_PARAMS)


def test_the_load_shared_prior_on_another_humanoid_by_its_feet_parameters():
    """Talos (example-robot-data): feet.* name its sole frames and contact links; the defaults (Atlas's
    names) are a config error naming the key, not a crash."""
    from nd_model.robots import resolve_urdf

    talos = RobotModel(resolve_urdf("package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf"),
                       floating_base=True)
    values = {"controller.type": "pd", "pd.gravity_compensation": True, "pd.gravity_model": "load_shared",
              "pd.kp": [0.0], "pd.kd": [1.0]}
    feet = {"feet.left_sole_frame": "left_sole_link", "feet.right_sole_frame": "right_sole_link",
            "feet.left_contact": "leg_left_6_link", "feet.right_contact": "leg_right_6_link"}
    controller = make_controller(ControlParams.from_params({**values, **feet}), talos, talos.joint_names)
    assert controller.contact_gravity.contact_names == {"leg_left_6_link": "left", "leg_right_6_link": "right"}
    with pytest.raises(ConfigError) as error:
        make_controller(ControlParams.from_params(values), talos, talos.joint_names)
    assert error.value.key.removeprefix("nd_control.") == "feet.left_sole_frame"
