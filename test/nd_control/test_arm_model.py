"""The pure-numpy planar arm against Pinocchio on the project's URDF, and its Lagrangian structure."""


import numpy as np
import pytest

from nd_control.arm_model import PlanarArm, three_link_arm
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF


@pytest.fixture(scope="module")
def pinocchio_arm():
    return RobotModel(URDF)


def random_states(seed, count=20):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (count, 3)), rng.uniform(-4, 4, (count, 3))


def test_dynamics_match_pinocchio(pinocchio_arm):
    arm = three_link_arm()
    for q, qdot in zip(*random_states(0), strict=True):
        assert np.allclose(arm.mass_matrix(q), pinocchio_arm.mass_matrix(q), atol=1e-12)
        assert np.allclose(arm.gravity_torques(q), pinocchio_arm.gravity_torques(q), atol=1e-11)
        assert np.allclose(arm.bias_forces(q, qdot), pinocchio_arm.bias_forces(q, qdot), atol=1e-11)
        assert np.allclose(arm.coriolis_matrix(q, qdot) @ qdot + arm.gravity_torques(q),
                           pinocchio_arm.bias_forces(q, qdot), atol=1e-11)
        qddot = np.sin(q) * 3
        assert np.allclose(arm.inverse_dynamics(q, qdot, qddot), pinocchio_arm.inverse_dynamics(q, qdot, qddot),
                           atol=1e-10)


def test_urdf_figures():
    arm = three_link_arm()
    assert np.allclose(arm.masses_kg, [3.0, 2.4, 1.8])
    assert np.allclose(arm.inertia_kg_m2, [0.2512, 0.12896, 0.05472])


def test_mass_matrix_is_spd_and_mdot_minus_2c_is_skew():
    arm = three_link_arm()
    h = 1e-6
    for q, qdot in zip(*random_states(1), strict=True):
        mass = arm.mass_matrix(q)
        assert np.allclose(mass, mass.T) and np.all(np.linalg.eigvalsh(mass) > 0)
        mass_dot = (arm.mass_matrix(q + h * qdot) - arm.mass_matrix(q - h * qdot)) / (2 * h)
        skew = mass_dot - 2 * arm.coriolis_matrix(q, qdot)
        assert np.allclose(skew, -skew.T, atol=1e-7)


def test_gravity_is_the_gradient_of_the_potential_energy():
    arm = three_link_arm()

    def potential(q):
        theta = np.cumsum(q)
        y_joint = np.concatenate(([0.0], np.cumsum(arm.lengths_m * np.sin(theta))[:-1]))
        y_com = y_joint + arm.com_m * np.sin(theta)
        return arm.gravity_m_s2 * arm.masses_kg @ y_com

    h = 1e-6
    for q in random_states(2)[0]:
        numeric = [(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(3)]
        assert np.allclose(arm.gravity_torques(q), numeric, atol=1e-7)


def test_energy_is_conserved_without_friction_and_torque():
    arm = three_link_arm()
    q, qdot = np.array([0.3, -0.5, 0.8]), np.array([1.0, -2.0, 0.5])

    def energy(q, qdot):
        theta = np.cumsum(q)
        y_joint = np.concatenate(([0.0], np.cumsum(arm.lengths_m * np.sin(theta))[:-1]))
        potential = arm.gravity_m_s2 * arm.masses_kg @ (y_joint + arm.com_m * np.sin(theta))
        return 0.5 * qdot @ arm.mass_matrix(q) @ qdot + potential

    start = energy(q, qdot)
    for _ in range(2000):  # 0.2 s, semi-implicit Euler at 0.1 ms
        q, qdot = arm.step(q, qdot, np.zeros(3), 1e-4)
    assert energy(q, qdot) == pytest.approx(start, rel=2e-3)


def test_payload_and_mass_scale_combine_like_rigid_bodies():
    arm = three_link_arm()
    heavy = arm.with_mass_scale(1.3).with_payload(1.0, link=2, inertia_kg_m2=0.001)
    assert heavy.total_mass_kg == pytest.approx(1.3 * arm.total_mass_kg + 1.0)
    # the payload at the tip: link 3's centre of mass moves toward it
    assert heavy.com_m[2] == pytest.approx((1.3 * 1.8 * 0.3 + 1.0 * 0.6) / (1.3 * 1.8 + 1.0))
    # a point mass on a straight arm (q = 0) adds m * 2.4^2 to M_11
    light = arm.with_payload(0.5, link=2)
    assert light.mass_matrix(np.zeros(3))[0, 0] - arm.mass_matrix(np.zeros(3))[0, 0] == pytest.approx(0.5 * 2.4**2)


def test_friction_opposes_motion_and_is_smooth():
    arm = three_link_arm().with_joint_friction([0.5, 0.5, 0.5], [1.0, 1.0, 1.0])
    qdot = np.array([-0.2, 0.0, 0.3])
    friction = arm.friction_torques(qdot)
    assert friction[0] < 0 and friction[1] == 0 and friction[2] > 0
    assert friction[2] == pytest.approx(0.5 * 0.3 + 1.0, rel=1e-6)


def test_rejects_non_finite_parameters():
    with pytest.raises(ValueError, match="masses_kg"):
        PlanarArm(lengths_m=[1.0], masses_kg=[np.nan], com_m=[0.5], inertia_kg_m2=[0.1])
