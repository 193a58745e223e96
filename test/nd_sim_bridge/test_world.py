"""The PyBullet world against Pinocchio's dynamics, effort clamping and the floating-base frame."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from nd_model.robot_model import RobotModel
from nd_model.robots import ROBOTS_DIR
from nd_sim_bridge.world import FrictionSpec, HarnessSpec, SimError, SimWorld, WorldSpec

ROBOTS = ROBOTS_DIR
ARM = ROBOTS / "three_link" / "three_link.urdf"


@pytest.fixture
def arm_world():
    world = SimWorld(WorldSpec(str(ARM), fixed_base=True, initial_positions={"joint1": 0.3, "joint2": -0.5}))
    yield world
    world.close()


def test_joint_order_limits_and_initial_state(arm_world):
    assert arm_world.joint_names == ("joint1", "joint2", "joint3")
    assert np.allclose(arm_world.effort_limit, [400.0, 250.0, 120.0])
    q, v = arm_world.joint_positions_velocities()
    assert np.allclose(q, [0.3, -0.5, 0.0]) and np.allclose(v, 0.0)


def test_one_step_matches_pinocchio_forward_dynamics(arm_world):
    robot = RobotModel(ARM)
    tau = np.array([20.0, -5.0, 1.0])
    q0, v0 = arm_world.joint_positions_velocities()
    arm_world.apply_efforts(tau)
    arm_world.step()
    _, v1 = arm_world.joint_positions_velocities()
    acceleration = pin.aba(robot.model, robot.data, robot.full_q(q0), robot.full_v(v0), robot.full_v(tau))
    # semi-implicit Euler: v1 = v0 + dt * qdd
    assert np.allclose((v1 - v0) / 0.001, acceleration[robot.v_index], rtol=2e-3, atol=2e-2)


def test_efforts_are_clamped_and_saturations_counted(arm_world):
    applied = arm_world.apply_efforts(np.array([1000.0, -10.0, -500.0]))
    assert np.allclose(applied, [400.0, -10.0, -120.0])
    assert arm_world.saturation_counts.tolist() == [1, 0, 1]
    with pytest.raises(SimError):
        arm_world.apply_efforts(np.zeros(2))


def test_plant_friction_opposes_motion():
    spec = WorldSpec(str(ARM), fixed_base=True, gravity_m_s2=(0.0, 0.0, 0.0),
                     friction=FrictionSpec(viscous_n_m_s=5.0))
    world = SimWorld(spec)
    world.apply_efforts(np.array([10.0, 0.0, 0.0]))
    for _ in range(200):
        world.apply_efforts(np.array([10.0, 0.0, 0.0]))
        world.step()
    _, with_friction = world.joint_positions_velocities()
    world.close()
    free = SimWorld(WorldSpec(str(ARM), fixed_base=True, gravity_m_s2=(0.0, 0.0, 0.0)))
    for _ in range(200):
        free.apply_efforts(np.array([10.0, 0.0, 0.0]))
        free.step()
    _, without = free.joint_positions_velocities()
    free.close()
    assert 0 < with_friction[0] < 0.9 * without[0]


def test_unknown_names_are_rejected():
    with pytest.raises(SimError, match="joints not in the URDF"):
        SimWorld(WorldSpec(str(ARM), joint_names=("joint1", "elbow")))
    with pytest.raises(SimError, match="URDF not found"):
        SimWorld(WorldSpec("/nonexistent.urdf"))


def floating_urdf(tmp_path: Path) -> Path:
    """A one-joint floating robot whose base has an offset, rotated inertial frame."""
    text = """<?xml version="1.0"?>
<robot name="probe">
  <link name="body"><inertial><origin xyz="0.05 -0.02 0.1" rpy="0.1 0.2 0.3"/><mass value="5"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial>
    <collision><geometry><box size="0.3 0.3 0.3"/></geometry></collision></link>
  <joint name="hinge" type="revolute"><parent link="body"/><child link="arm"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="arm"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>"""
    path = tmp_path / "probe.urdf"
    path.write_text(text)
    return path


def test_base_pose_is_the_link_frame_not_the_inertial_frame(tmp_path):
    path = floating_urdf(tmp_path)
    orientation = tuple(pin.Quaternion(pin.rpy.rpyToMatrix(0.0, 0.0, 0.7)).coeffs())
    world = SimWorld(WorldSpec(str(path), fixed_base=False, base_position_m=(1.0, 2.0, 3.0),
                               base_orientation_xyzw=orientation, gravity_m_s2=(0.0, 0.0, 0.0)))
    position, quaternion = world.base_pose()
    assert np.allclose(position, [1.0, 2.0, 3.0], atol=1e-6)
    assert np.allclose(abs(np.dot(quaternion, orientation)), 1.0, atol=1e-6)
    # the COM reported by PyBullet agrees with Pinocchio's for that link pose
    robot = RobotModel(path, floating_base=True)
    config = robot.configuration(np.zeros(1), base_pose=pin.XYZQUATToSE3(np.r_[position, quaternion]))
    assert np.allclose(world.center_of_mass(), config.com(), atol=1e-6)
    world.close()


def test_pose_places_a_recorded_state_without_physics(tmp_path):
    """``pose`` (what ``nd render`` draws with): the base link frame at the given pose (its inertial
    frame is offset and rotated), the named joints set, the others kept, nothing stepped."""
    world = SimWorld(WorldSpec(str(floating_urdf(tmp_path)), fixed_base=False, initial_positions={"hinge": 0.2}))
    orientation = tuple(pin.Quaternion(pin.rpy.rpyToMatrix(0.1, -0.2, 1.2)).coeffs())
    world.pose({}, (0.5, -1.0, 2.0), orientation)
    position, quaternion = world.base_pose()
    assert np.allclose(position, [0.5, -1.0, 2.0], atol=1e-9)
    assert np.allclose(abs(np.dot(quaternion, orientation)), 1.0, atol=1e-9)
    assert world.joint_positions_velocities()[0] == pytest.approx([0.2])  # not named: kept
    world.pose({"hinge": -0.4})
    assert world.joint_positions_velocities()[0] == pytest.approx([-0.4])
    assert np.allclose(world.base_pose()[0], [0.5, -1.0, 2.0], atol=1e-9) and world.steps == 0
    with pytest.raises(SimError, match="unknown joints"):
        world.pose({"elbow": 0.0})
    world.close()


SLAB_URDF = """<?xml version="1.0"?>
<robot name="slab">
  <link name="slab"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial><collision><geometry><box size="0.4 0.4 0.04"/></geometry></collision></link>
  <joint name="hinge" type="revolute"><parent link="slab"/><child link="flap"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <link name="flap"><inertial><mass value="0.01"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial></link>
</robot>"""


@pytest.mark.parametrize(("robot_friction", "slides"), [(0.5, True), (1.0, False)])
def test_the_contact_friction_is_ground_times_robot(tmp_path, robot_friction, slides):
    """Bullet multiplies the two bodies' friction coefficients: on ground of friction 1.0 a flat slab
    under a horizontal load of 0.61 g (a 31 deg incline) slides with the links' default 0.5 and holds
    with 1.0."""
    path = tmp_path / "slab.urdf"
    path.write_text(SLAB_URDF)
    world = SimWorld(WorldSpec(str(path), fixed_base=False, base_position_m=(0.0, 0.0, 0.02),
                               gravity_m_s2=(6.0, 0.0, -9.81), ground_plane=True, ground_friction=1.0,
                               robot_friction=robot_friction))
    for _ in range(100):  # settle on the ground
        world.apply_efforts(np.zeros(1))
        world.step()
    start_m = world.base_pose()[0][0]
    for _ in range(500):
        world.apply_efforts(np.zeros(1))
        world.step()
    moved_m = world.base_pose()[0][0] - start_m
    # sliding: a = (0.61 - 0.5) g = 1.1 m/s^2, so over 10 cm in 0.5 s; held: under 1 mm
    assert (moved_m > 0.1) if slides else (abs(moved_m) < 1e-3), moved_m
    world.close()


def test_harness_holds_lowers_and_releases(tmp_path):
    path = floating_urdf(tmp_path)
    harness = HarnessSpec(enabled=True, lower_start_s=0.1, lower_duration_s=0.2, lower_by_m=0.1, release_time_s=0.5)
    world = SimWorld(WorldSpec(str(path), fixed_base=False, base_position_m=(0.0, 0.0, 2.0), harness=harness))
    heights = {}
    for _ in range(700):
        world.apply_efforts(np.zeros(1))
        world.step()
        heights[round(world.time_s, 3)] = world.base_pose()[0][2]
    assert abs(heights[0.05] - 2.0) < 1e-3          # held
    assert abs(heights[0.45] - 1.9) < 2e-3          # lowered by 0.1 m
    assert not world.harness_engaged and heights[0.7] < 1.8  # released: falls (0.2 s free fall ~ 0.2 m)
    world.close()


def test_harness_unloads_gradually(tmp_path):
    """With an unload time the force limit falls linearly to 0, so a 6 kg body hanging in the harness
    is held while the limit exceeds its weight (59 N) and starts to sink once it drops below it."""
    harness = HarnessSpec(enabled=True, release_time_s=1.0, max_force_n=200.0, unload_duration_s=0.8)
    assert harness.force_limit_n(0.1) == 200.0 and harness.force_limit_n(0.6) == pytest.approx(100.0)
    assert harness.force_limit_n(1.0) == 0.0 and HarnessSpec(max_force_n=50.0).force_limit_n(0.9) == 50.0
    world = SimWorld(WorldSpec(str(floating_urdf(tmp_path)), fixed_base=False, base_position_m=(0.0, 0.0, 2.0),
                               harness=harness))
    heights = {}
    for _ in range(1000):
        world.apply_efforts(np.zeros(1))
        world.step()
        heights[round(world.time_s, 3)] = world.base_pose()[0][2]
    assert abs(heights[0.7] - 2.0) < 2e-3                      # limit 125 N > 59 N: held
    assert heights[0.99] < heights[0.9] - 1e-3 < 2.0           # limit below the weight: sinking before the release
    world.close()


def test_a_robot_can_start_moving():
    world = SimWorld(WorldSpec(str(ARM), fixed_base=True, initial_positions={"joint1": 0.3},
                               initial_velocities={"joint1": 0.8, "joint3": -0.1}))
    _, velocity = world.joint_positions_velocities()
    assert np.allclose(velocity, [0.8, 0.0, -0.1])
    with pytest.raises(SimError, match="unknown joints"):
        world.reset({}, {"elbow": 1.0})
    world.close()
