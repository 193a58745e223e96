"""Double-support load-shared gravity on the project's Atlas: statics, load split, and PyBullet."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from nd_control.load_sharing import LoadSharedGravity, LoadSharingError
from nd_model.robot_model import RobotModel
from nd_model.robots.atlas import ATLAS_URDF, STANCE_RAD

GRAVITY = 9.81
STANCE = STANCE_RAD


@pytest.fixture(scope="module")
def atlas():
    return RobotModel(ATLAS_URDF, floating_base=True)


def stance(robot, **changes):
    values = {**STANCE, **changes}
    return np.array([values.get(n, 0.0) for n in robot.joint_names])


def test_wrenches_balance_the_weight_and_split_by_the_com(atlas):
    gravity = LoadSharedGravity(atlas)
    q = stance(atlas)
    wrenches = gravity.contact_wrenches(q)
    weight = atlas.total_mass * GRAVITY
    assert wrenches["left"][2] + wrenches["right"][2] == pytest.approx(weight, rel=1e-9)
    assert wrenches["left"][2] == pytest.approx(wrenches["right"][2], rel=0.01)  # nearly symmetric stance
    # lean the torso to the left (back_bkx): the left foot takes more; the split follows the lever rule
    leaning = stance(atlas, back_bkx=-0.3)
    w = gravity.contact_wrenches(leaning)
    configuration = atlas.configuration(leaning)
    com = configuration.point_in_base(configuration.com(), "l_foot_sole")
    right = configuration.relative_pose("r_foot_sole", "l_foot_sole").translation
    assert com[1] > right[1] / 2 + 0.01  # the COM moved towards the left foot
    assert w["left"][2] > 1.1 * w["right"][2]
    assert w["right"][2] / weight == pytest.approx(com[1] / right[1], abs=2e-3)
    # centres of pressure (sole axes): sideways within a millimetre of the sole centres; fore-aft the
    # weighted CoP is under the COM (both soles have the same x here)
    cops = {side: np.array([-w[side][4], w[side][3]]) / w[side][2] for side in ("left", "right")}
    assert abs(cops["left"][1]) < 1e-3 and abs(cops["right"][1]) < 1e-3
    assert (w["left"][2] * cops["left"][0] + w["right"][2] * cops["right"][0]) / weight == pytest.approx(com[0], abs=1e-6)


def test_torques_satisfy_floating_base_statics(atlas):
    gravity = LoadSharedGravity(atlas)
    q = stance(atlas, back_bkz=0.2, l_arm_shy=-0.5)
    tau = gravity.gravity_torques(q)
    wrenches = gravity.last_wrenches
    # rebuild with the same base orientation (left sole level) and check M*0 + g = S^T tau + J^T f
    full = atlas.full_q(q)
    data = atlas.model.createData()
    pin.framesForwardKinematics(atlas.model, data, full)
    full[3:7] = pin.Quaternion(data.oMf[atlas.frame_id("l_foot_sole")].rotation.T).coeffs()
    g = pin.computeGeneralizedGravity(atlas.model, data, full)
    pin.computeJointJacobians(atlas.model, data, full)
    pin.updateFramePlacements(atlas.model, data)
    contact = sum(pin.getFrameJacobian(atlas.model, data, atlas.frame_id(f"{s[0]}_foot_sole"), pin.ReferenceFrame.LOCAL).T
                  @ wrenches[s] for s in ("left", "right"))
    generalized = np.zeros(atlas.model.nv)
    generalized[atlas.v_index] = tau
    assert np.allclose(g, generalized + contact, atol=1e-8)
    # the plain fixed-base gravity torques are not a valid standing solution: the base rows stay unbalanced
    assert np.linalg.norm(g[:6]) > 100


def test_single_support_and_support_fraction(atlas):
    q = stance(atlas)
    single = LoadSharedGravity(atlas, contacts=("left",))
    wrench = single.contact_wrenches(q)
    assert set(wrench) == {"left"} and wrench["left"][2] == pytest.approx(atlas.total_mass * GRAVITY, rel=1e-9)
    shared = LoadSharedGravity(atlas)
    hanging = shared.gravity_torques(q, support_fraction=0.0)
    full = atlas.full_q(q)
    data = atlas.model.createData()
    pin.framesForwardKinematics(atlas.model, data, full)
    full[3:7] = pin.Quaternion(data.oMf[atlas.frame_id("l_foot_sole")].rotation.T).coeffs()
    assert np.allclose(hanging, pin.computeGeneralizedGravity(atlas.model, data, full)[atlas.v_index], atol=1e-9)
    half = shared.gravity_torques(q, support_fraction=0.5)
    assert np.allclose(half, 0.5 * (hanging + shared.gravity_torques(q)), atol=1e-9)


def test_joint_order_is_the_callers(atlas):
    names = tuple(reversed(atlas.joint_names))
    q = stance(atlas, back_bkx=0.1)
    ours = LoadSharedGravity(atlas).gravity_torques(q)
    theirs = LoadSharedGravity(atlas, joint_names=names).gravity_torques(q[::-1])
    assert np.allclose(theirs, ours[::-1], atol=1e-9)
    with pytest.raises(LoadSharingError):
        LoadSharedGravity(atlas, joint_names=names[1:])
    with pytest.raises(LoadSharingError):
        LoadSharedGravity(RobotModel(ATLAS_URDF))  # fixed base


def _hold_in_pybullet(atlas, torques_of, seconds=0.3):
    """Stand the robot on a plane at ``stance`` and apply torques_of(q) (no feedback gains)."""
    from nd_sim_bridge.world import SimWorld, WorldSpec

    q0 = stance(atlas)
    configuration = atlas.configuration(q0)
    base = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.0005])) * configuration.frame_pose("l_foot_sole").inverse()
    world = SimWorld(WorldSpec(str(ATLAS_URDF), fixed_base=False, base_position_m=tuple(base.translation),
                               base_orientation_xyzw=tuple(pin.Quaternion(base.rotation).coeffs()),
                               joint_names=atlas.joint_names, initial_positions=dict(zip(atlas.joint_names, q0, strict=True)),
                               ground_plane=True))
    try:
        for _ in range(round(seconds / world.spec.time_step_s)):
            q, _ = world.joint_positions_velocities()
            world.apply_efforts(torques_of(q))
            world.step()
        q, _ = world.joint_positions_velocities()
        return float(np.max(np.abs(q - q0)))
    finally:
        world.close()


def test_load_shared_gravity_holds_atlas_in_pybullet_where_plain_gravity_does_not(atlas):
    shared = LoadSharedGravity(atlas)
    drift_shared = _hold_in_pybullet(atlas, shared.gravity_torques)
    drift_plain = _hold_in_pybullet(atlas, atlas.gravity_torques)
    assert drift_shared < 0.01
    assert drift_plain > 10 * drift_shared


def resident_kib() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    raise AssertionError("no VmRSS in /proc/self/status")


def test_gravity_torques_run_in_bounded_native_memory(atlas):
    # pin.Quaternion(rotation matrix) leaked ~80 B of native memory per call: 60 000 calls (a minute
    # at 1 kHz) grew the process's RSS by 3 MiB; Python's allocations stayed flat, so only RSS shows it
    gravity = LoadSharedGravity(atlas)
    q = stance(atlas)
    for _ in range(2_000):
        gravity.gravity_torques(q)
    before = resident_kib()
    for _ in range(60_000):
        gravity.gravity_torques(q)
    assert resident_kib() - before < 1024
