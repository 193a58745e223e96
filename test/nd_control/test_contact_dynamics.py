"""Contact-consistent inverse dynamics on the project's Atlas, checked against the constrained forward
dynamics (the KKT system of M, h and the contact Jacobians, solved independently of the RNEA)."""

import numpy as np
import pinocchio as pin
import pytest

from nd_control.config import ConfigError, ControlParams, make_controller
from nd_control.contact_dynamics import ContactConsistentDynamics
from nd_control.load_sharing import ContactRampedGravity, LoadSharedGravity
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF
from nd_model.robots.atlas import ATLAS_URDF, STANCE_RAD

LOCAL = pin.ReferenceFrame.LOCAL
SOLES = {"left": "l_foot_sole", "right": "r_foot_sole"}


@pytest.fixture(scope="module")
def atlas():
    return RobotModel(ATLAS_URDF, floating_base=True)


def stance(robot, **changes):
    values = {**STANCE_RAD, **changes}
    return np.array([values.get(n, 0.0) for n in robot.joint_names])


def dynamics_on(robot, contacts=("left", "right"), released=True):
    ramped = ContactRampedGravity(LoadSharedGravity(robot, contacts=contacts), ramp_s=0.3)
    if released:
        ramped.update_contacts(0.0, {"l_foot": True, "r_foot": True})
        ramped.update_contacts(1.0, {"l_foot": True, "r_foot": True})
        ramped.gravity.set_contacts(contacts)
    return ContactConsistentDynamics(ramped)


def state_of(robot, dynamics, q):
    """The configuration the model uses (support sole level) and its Jacobians and dynamics terms."""
    full = dynamics.shared.full_configuration(q)
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, full)
    pin.updateFramePlacements(robot.model, data)
    jacobians = {side: pin.getFrameJacobian(robot.model, data, robot.frame_id(frame), LOCAL).copy()
                 for side, frame in SOLES.items()}
    return full, data, jacobians


def constrained_forward_dynamics(robot, full, v, tau_joints, feet, data):
    """nu' and the feet's wrenches from [M -J^T; J 0] [nu'; f] = [S^T tau - h; -Jdot nu]."""
    model = robot.model
    mass = pin.crba(model, data, full)
    mass = np.triu(mass) + np.triu(mass, 1).T
    bias = pin.nonLinearEffects(model, data, full, v)
    pin.forwardKinematics(model, data, full, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, full)
    jac = np.vstack([pin.getFrameJacobian(model, data, robot.frame_id(SOLES[s]), LOCAL) for s in feet])
    drift = np.concatenate([pin.getFrameAcceleration(model, data, robot.frame_id(SOLES[s]), LOCAL).vector
                            for s in feet])
    generalized = np.zeros(model.nv)
    generalized[robot.v_index] = tau_joints
    k = jac.shape[0]
    kkt = np.block([[mass, -jac.T], [jac, np.zeros((k, k))]])
    solution = np.linalg.solve(kkt, np.concatenate([generalized - bias, -drift]))
    return solution[:model.nv], solution[model.nv:]


def test_at_rest_it_is_the_load_shared_gravity(atlas):
    dynamics = dynamics_on(atlas)
    q = stance(atlas, back_bkx=-0.2, l_arm_shy=-0.4)
    zeros = np.zeros(atlas.n_joints)
    expected = LoadSharedGravity(atlas).gravity_torques(q)
    assert np.allclose(dynamics.torques(q, zeros, zeros), expected, atol=1e-8)


def test_single_support_torques_give_the_asked_accelerations_with_the_foot_still(atlas):
    rng = np.random.default_rng(3)
    dynamics = dynamics_on(atlas, contacts=("left",))
    q = stance(atlas) + rng.uniform(-0.1, 0.1, atlas.n_joints)
    qdot = rng.uniform(-0.5, 0.5, atlas.n_joints)
    wanted = rng.uniform(-3.0, 3.0, atlas.n_joints)
    tau = dynamics.torques(q, qdot, wanted)
    full, data, jacobians = state_of(atlas, dynamics, q)
    support = jacobians["left"]
    v = np.zeros(atlas.model.nv)
    v[atlas.v_index] = qdot
    v[:6] = np.linalg.solve(support[:, :6], -support[:, 6:] @ v[6:])
    assert np.allclose(support @ v, 0.0, atol=1e-12)
    acceleration, wrench = constrained_forward_dynamics(atlas, full, v, tau, ("left",), data)
    assert np.allclose(acceleration[atlas.v_index], wanted, atol=1e-7)
    assert np.allclose(acceleration[:6], dynamics.last_base_acceleration, atol=1e-7)
    assert np.allclose(wrench, dynamics.last_wrenches["left"], atol=1e-6)
    # the joint-space model of the robot in the air gives other torques for the same accelerations
    air = atlas.mass_matrix(q) @ wanted + atlas.bias_forces(q, qdot)
    assert np.linalg.norm(air - tau) > 100.0


def test_double_support_with_accelerations_both_feet_allow(atlas):
    rng = np.random.default_rng(7)
    dynamics = dynamics_on(atlas)
    q = stance(atlas) + rng.uniform(-0.05, 0.05, atlas.n_joints)
    full, data, jacobians = state_of(atlas, dynamics, q)
    both = np.vstack([jacobians["left"], jacobians["right"]])
    null = np.eye(atlas.model.nv) - np.linalg.pinv(both) @ both
    v = null @ rng.uniform(-0.5, 0.5, atlas.model.nv)  # both feet still
    pin.forwardKinematics(atlas.model, data, full, v, np.zeros(atlas.model.nv))
    drift = np.concatenate([pin.getFrameAcceleration(atlas.model, data, atlas.frame_id(SOLES[s]), LOCAL).vector
                            for s in ("left", "right")])
    a = -np.linalg.pinv(both) @ drift + null @ rng.uniform(-2.0, 2.0, atlas.model.nv)  # neither foot accelerates
    tau = dynamics.torques(q, v[atlas.v_index], a[atlas.v_index])
    acceleration, wrench = constrained_forward_dynamics(atlas, full, v, tau, ("left", "right"), data)
    assert np.allclose(acceleration, a, atol=1e-6)
    assert np.allclose(wrench, np.concatenate([dynamics.last_wrenches["left"], dynamics.last_wrenches["right"]]),
                       atol=1e-5)


def test_the_harness_start_blends_towards_the_fixed_base_dynamics(atlas):
    rng = np.random.default_rng(11)
    hanging = dynamics_on(atlas, released=False)  # support fraction 0: the pelvis held
    q = stance(atlas) + rng.uniform(-0.1, 0.1, atlas.n_joints)
    qdot, wanted = rng.uniform(-0.5, 0.5, atlas.n_joints), rng.uniform(-3.0, 3.0, atlas.n_joints)
    full = hanging.shared.full_configuration(q)
    v, a = atlas.full_v(qdot), atlas.full_v(wanted)
    fixed = pin.rnea(atlas.model, atlas.model.createData(), full, v, a)[atlas.v_index]
    assert np.allclose(hanging.torques(q, qdot, wanted), fixed, atol=1e-8)
    hanging.contacts.update_contacts(0.0, {"l_foot": True, "r_foot": True})
    hanging.contacts.update_contacts(0.15, {"l_foot": True, "r_foot": True})  # halfway up the 0.3 s ramp
    standing = dynamics_on(atlas)
    assert np.allclose(hanging.torques(q, qdot, wanted),
                       0.5 * (fixed + standing.torques(q, qdot, wanted)), atol=1e-8)


def test_joint_order_is_the_callers(atlas):
    names = tuple(reversed(atlas.joint_names))
    ours = dynamics_on(atlas)
    ramped = ContactRampedGravity(LoadSharedGravity(atlas, joint_names=names), ramp_s=0.0)
    ramped.update_contacts(0.0, {"l_foot": True, "r_foot": True})
    theirs = ContactConsistentDynamics(ramped)
    rng = np.random.default_rng(5)
    q = stance(atlas) + rng.uniform(-0.1, 0.1, atlas.n_joints)
    qdot, wanted = rng.uniform(-0.5, 0.5, atlas.n_joints), rng.uniform(-3.0, 3.0, atlas.n_joints)
    assert np.allclose(theirs.torques(q[::-1], qdot[::-1], wanted[::-1]), ours.torques(q, qdot, wanted)[::-1],
                       atol=1e-8)


def test_the_controller_uses_it_and_a_fixed_base_robot_is_refused(atlas):
    params = ControlParams.from_params({"controller.type": "computed_torque",
                                        "computed_torque.dynamics": "contact_consistent"})
    controller = make_controller(params, atlas, atlas.joint_names)
    assert controller.uses_contacts
    controller.update_contacts(0.0, {"l_foot": True, "r_foot": True})
    controller.update_contacts(1.0, {"l_foot": True, "r_foot": True})
    q = stance(atlas)
    zeros = np.zeros(atlas.n_joints)
    # at rest on the reference: the load-shared gravity (inside the torque limits at this stance)
    assert np.allclose(controller.compute(1.0, q, zeros, q, zeros, zeros),
                       LoadSharedGravity(atlas).gravity_torques(q), atol=1e-8)
    arm = RobotModel(THREE_LINK_URDF)
    with pytest.raises(ConfigError, match=r"computed_torque\.dynamics"):
        make_controller(params, arm, arm.joint_names)


def standing_controller(params, robot):
    """The configured controller, both feet down past the harness release's load ramp."""
    controller = make_controller(params, robot, robot.joint_names)
    controller.update_contacts(0.0, {"l_foot": True, "r_foot": True})
    controller.update_contacts(1.0, {"l_foot": True, "r_foot": True})
    return controller


def tracking_state(robot, seed):
    """q, q' near the stance and a reference (q_d, q_d', q_d'') to track."""
    rng = np.random.default_rng(seed)
    q = stance(robot) + rng.uniform(-0.05, 0.05, robot.n_joints)
    qdot, q_d = rng.uniform(-0.2, 0.2, robot.n_joints), stance(robot)
    return q, qdot, q_d, rng.uniform(-0.2, 0.2, robot.n_joints), rng.uniform(-1.0, 1.0, robot.n_joints)


def test_pd_feedback_adds_the_pds_gains_to_the_contact_consistent_feedforward(atlas):
    params = ControlParams.from_params({"controller.type": "computed_torque", "computed_torque.dynamics": "contact_consistent",
                                        "computed_torque.feedback": "pd", "pd.kp": [800.0], "pd.kd": [40.0],
                                        "torque_limit.scale": 100.0})
    controller = standing_controller(params, atlas)
    q, qdot, q_d, qdot_d, qddot_d = tracking_state(atlas, seed=13)
    tau = controller.compute(1.0, q, qdot, q_d, qdot_d, qddot_d)
    feedforward = dynamics_on(atlas).torques(q, qdot, qddot_d)
    assert np.allclose(tau, feedforward + 800.0 * (q_d - q) + 40.0 * (qdot_d - qdot), atol=1e-8)


def test_as_the_nacs_prior_it_adds_the_feedforward_of_the_reference_motion(atlas):
    values = {"controller.type": "nac", "torque_limit.scale": 100.0}
    with_prior = standing_controller(ControlParams.from_params({**values, "nac.prior": "contact_dynamics"}), atlas)
    model_free = standing_controller(ControlParams.from_params(values), atlas)
    q, qdot, q_d, qdot_d, qddot_d = tracking_state(atlas, seed=17)
    difference = (with_prior.compute(1.0, q, qdot, q_d, qdot_d, qddot_d)
                  - model_free.compute(1.0, q, qdot, q_d, qdot_d, qddot_d))
    assert np.allclose(difference, dynamics_on(atlas).torques(q, qdot, qddot_d), atol=1e-8)
    arm = RobotModel(THREE_LINK_URDF)
    with pytest.raises(ConfigError, match=r"nac\.prior"):
        make_controller(ControlParams.from_params({**values, "nac.prior": "contact_dynamics"}), arm, arm.joint_names)
