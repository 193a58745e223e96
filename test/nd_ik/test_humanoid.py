"""The humanoid task vector (thesis 8.4.1) on the project's Atlas: Jacobian against the thesis's
forward differences (eq. 8.3), dJ/dt against the tensor of eq. 8.5, support-foot switching, weights."""

import numpy as np
import pinocchio as pin
import pytest

from nd_common.errors import ConfigError
from nd_common.records import TaskSample
from nd_ik.humanoid import (
    HumanoidTaskConfig,
    HumanoidTasks,
    JointWeights,
    rpy_rate_matrix,
)
from nd_ik.jacobian_rate import jacobian_rate_directional
from nd_model.robot_model import ModelError, RobotModel
from nd_model.robots.atlas import ATLAS_URDF, STANCE_RAD

STANCE = STANCE_RAD


@pytest.fixture(scope="module")
def atlas():
    return RobotModel(ATLAS_URDF, floating_base=True)


def stance(robot, rng=None, noise=0.0):
    q = np.array([STANCE.get(n, 0.0) for n in robot.joint_names])
    if rng is not None:
        q = q + noise * rng.standard_normal(q.size)
    return np.clip(q, robot.lower, robot.upper)


def test_task_vector_rows(atlas):
    tasks = HumanoidTasks(atlas)
    assert tasks.names == ("com", "torso", "swing_foot") and tasks.dim == 12
    assert tasks.base_frame == "l_foot" and tasks.swing_frame == "r_foot"
    jac = tasks.jacobian(atlas.configuration(stance(atlas)))
    assert jac.shape == (12, 28)
    gait2 = HumanoidTasks(atlas, HumanoidTaskConfig(hands=("left", "right")))
    assert gait2.names[-2:] == ("left_hand", "right_hand") and gait2.dim == 14
    assert gait2.jacobian(atlas.configuration(stance(atlas))).shape == (14, 28)


def test_jacobian_equals_the_thesis_forward_difference_jacobian(atlas):
    """eq. 8.3 on the thesis's x_e (COM, torso rpy, swing-foot xyz + rpy, hands' x)."""
    tasks = HumanoidTasks(atlas, HumanoidTaskConfig(hands=("left", "right")))
    rng = np.random.default_rng(3)
    delta = 1e-7
    for _ in range(3):
        q = stance(atlas, rng, 0.3)
        x0 = tasks.thesis_task_vector(atlas.configuration(q))
        fd = np.column_stack([(tasks.thesis_task_vector(atlas.configuration(q + delta * e)) - x0) / delta
                              for e in np.eye(atlas.n_joints)])
        jac = tasks.thesis_jacobian(atlas.configuration(q))
        assert np.max(np.abs(jac - fd)) < 2e-5
        # the angular-velocity rows and the rpy rows differ by E(rpy): w = E rpy'
        ours = tasks.jacobian(atlas.configuration(q))
        assert np.allclose(ours[3:6], rpy_rate_matrix(x0[3:6]) @ fd[3:6], atol=2e-5)
        assert np.allclose(ours[:3], fd[:3], atol=2e-5) and np.allclose(ours[6:9], fd[6:9], atol=2e-5)


def test_jacobian_derivative_equals_the_thesis_tensor(atlas):
    """eq. 8.4-8.5: dJ/dt = sum_i (dJ/dq_i) q'_i with forward-difference slices dJ/dq_i."""
    tasks = HumanoidTasks(atlas)
    rng = np.random.default_rng(4)
    q = stance(atlas, rng, 0.2)
    qdot = rng.standard_normal(atlas.n_joints)
    delta = 1e-6
    jac = tasks.jacobian(atlas.configuration(q))
    tensor = np.stack([(tasks.jacobian(atlas.configuration(q + delta * e)) - jac) / delta for e in np.eye(atlas.n_joints)])
    expected = np.einsum("imn,i->mn", tensor, qdot)
    jdot = jacobian_rate_directional(atlas, tasks.stack, q, qdot)
    assert np.max(np.abs(expected)) > 0.1  # not trivially zero
    assert np.max(np.abs(jdot - expected)) < 1e-4


def test_tasks_do_not_depend_on_the_base_pose(atlas):
    tasks = HumanoidTasks(atlas)
    q = stance(atlas, np.random.default_rng(5), 0.2)
    base = pin.SE3(pin.exp3(np.array([0.3, -0.2, 1.0])), np.array([1.0, 2.0, 0.5]))
    targets = {name: TaskSample(name, [0.1, -0.1, 0.7]) for name in tasks.names}
    a, b = atlas.configuration(q), atlas.configuration(q, base_pose=base)
    assert np.allclose(tasks.jacobian(a), tasks.jacobian(b), atol=1e-10)
    assert np.allclose(tasks.error(a, targets), tasks.error(b, targets), atol=1e-10)


def _world_points(configuration, base_frame, targets):
    base = configuration.frame_pose(base_frame)
    return {name: base.act(sample.position) for name, sample in targets.items()}


def test_switch_support_re_expresses_targets(atlas):
    tasks = HumanoidTasks(atlas)
    q = stance(atlas, np.random.default_rng(6), 0.1)
    configuration = atlas.configuration(q)
    measured = tasks.measure(configuration)
    targets = {name: TaskSample(name, s.position, s.quaternion_xyzw) for name, s in measured.items()}
    targets["com"].position = targets["com"].position + np.array([0.01, -0.02, 0.03])
    targets["com"].linear_velocity = np.array([0.0, 0.0, 0.1])
    world_before = _world_points(configuration, "l_foot", targets)
    switched = tasks.switch_support(targets, configuration)
    assert tasks.support_foot == "right" and tasks.base_frame == "r_foot" and tasks.swing_frame == "l_foot"
    error = tasks.error(configuration, switched)
    assert np.allclose(error[3:], 0.0, atol=1e-9)  # torso and swing foot (the old support) at their targets
    assert np.allclose(world_before["com"], configuration.frame_pose("r_foot").act(switched["com"].position), atol=1e-12)
    rotation = configuration.relative_pose("l_foot", "r_foot").rotation
    assert np.allclose(switched["com"].linear_velocity, rotation @ targets["com"].linear_velocity)
    # switching back without a configuration (from the swing-foot target) restores the targets
    restored = tasks.switch_support(switched)
    assert tasks.support_foot == "left"
    for name in targets:
        assert np.allclose(restored[name].position, targets[name].position, atol=1e-9), name
        assert abs(abs(restored[name].quaternion_xyzw @ targets[name].quaternion_xyzw) - 1) < 1e-9, name


def test_weighted_inverse_minimises_the_weighted_rate(atlas):
    tasks = HumanoidTasks(atlas)
    weights = JointWeights.from_patterns(atlas.joint_names)
    q = stance(atlas)
    jac = tasks.jacobian(atlas.configuration(q))
    rate = np.random.default_rng(7).standard_normal(12)
    qdot = weights.joint_rate(np.linalg.pinv(weights.scale_jacobian(jac)) @ rate)
    w_inv = np.diag(1 / weights.weights)
    expected = w_inv @ jac.T @ np.linalg.solve(jac @ w_inv @ jac.T, rate)
    assert np.allclose(qdot, expected, atol=1e-8)
    assert np.allclose(jac @ qdot, rate, atol=1e-8)
    arms = [i for i, n in enumerate(atlas.joint_names) if "_arm_" in n]
    legs = [i for i, n in enumerate(atlas.joint_names) if "_leg_" in n]
    plain = np.linalg.pinv(jac) @ rate
    assert np.abs(qdot[arms]).sum() / np.abs(qdot[legs]).sum() < 0.2 * np.abs(plain[arms]).sum() / np.abs(plain[legs]).sum()


def test_config_errors_name_the_key(atlas):
    with pytest.raises(ConfigError, match="support_foot"):
        HumanoidTaskConfig(support_foot="middle")
    with pytest.raises(ConfigError, match="swing"):
        HumanoidTaskConfig.from_params({"swing": "left"})
    config = HumanoidTaskConfig.from_params({"support_foot": "right", "hands": ["left"]})
    assert config.hands == ("left",) and config.swing_foot == "left"
    with pytest.raises(ConfigError, match="joint_weights"):
        JointWeights(np.zeros(28))


def test_another_humanoid_by_its_frame_names():
    """Talos (example-robot-data) through nd_ik's parameters: the same task vector on its own frames,
    its Jacobian against finite differences of the task error."""
    from nd_ik.config import IkConfig
    from nd_model.robots import resolve_urdf

    talos = RobotModel(resolve_urdf("package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf"),
                       floating_base=True)
    config = IkConfig.from_params({"humanoid.left_foot_frame": "leg_left_6_link",
                                   "humanoid.right_foot_frame": "leg_right_6_link",
                                   "humanoid.torso_frame": "torso_2_link"}).humanoid_tasks()
    tasks = HumanoidTasks(talos, config)
    assert tasks.base_frame == "leg_left_6_link" and tasks.swing_frame == "leg_right_6_link" and tasks.dim == 12
    q = np.clip(np.random.default_rng(5).uniform(-0.3, 0.3, 32), talos.lower, talos.upper)
    targets = {"com": TaskSample("com"), "torso": TaskSample("torso"), "swing_foot": TaskSample("swing_foot")}
    jac = tasks.jacobian(talos.configuration(q))
    assert jac.shape == (12, 32)
    h = 1e-6
    for j in range(0, 32, 5):
        dq = np.zeros(32)
        dq[j] = h
        minus, plus = (tasks.error(talos.configuration(q + sign * dq), targets) for sign in (-1, 1))
        numeric = (minus - plus) / (2 * h)
        assert np.allclose(numeric[:3], jac[:3, j], atol=1e-6) and np.allclose(numeric[6:9], jac[6:9, j], atol=1e-6)
    with pytest.raises(ModelError, match="unknown frame"):
        HumanoidTasks(talos)  # Atlas's default frame names are not Talos's
