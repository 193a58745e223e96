"""Start stance and gains of a humanoid scenario from a named posture (e.g. config/talos_stand.yaml).

Takes a posture (an SRDF ``group_state``, e.g. Talos's ``half_sitting`` from example-robot-data),
puts the base so that the left sole is level and ``--clearance`` above the ground, and prints the
YAML of the scenario: robot.base_position_m / base_orientation_xyzw / initial positions, the
standing tasks in the left foot's frame (COM, torso orientation, right foot pose) and the
inertia-capped PD gains (K_d dt / I <= 0.5, K_p <= (0.5 / dt)^2 I; nd_control.joint_gains).

    python bench/humanoid_stand_start.py \\
        --urdf package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf \\
        --srdf package://example-robot-data/robots/talos_data/srdf/talos.srdf --posture half_sitting \\
        --left-foot leg_left_6_link --right-foot leg_right_6_link --left-sole left_sole_link --torso torso_2_link

With ``--walk-step L`` it solves instead the start stance of nd_trajectory's gait (config/talos_walk_dynamic.yaml):
the left foot half a step ahead of the centre, the right half a step behind, ``--foot-separation``
apart, the COM at the centre ``--com-height`` above the ground, torso upright, feet flat; the static
IK (weighted DLS, nearest the posture) is bench/atlas_prototype.py's, on this robot's frames.
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).parent))
import atlas_prototype as ap

from nd_common.records import TaskSample
from nd_control.joint_gains import capped_pd_gains, effective_joint_inertia
from nd_ik.humanoid import HumanoidTaskConfig, HumanoidTasks, JointWeights
from nd_model.robot_model import RobotModel
from nd_model.robots import resolve_package_uri, resolve_urdf
from nd_trajectory.gait import Gait, GaitConfig


def srdf_posture(path: str, name: str) -> dict[str, float]:
    """The one-value joints of an SRDF ``group_state`` (the root joint's pose is left out)."""
    file = resolve_package_uri(path, "--srdf") if path.startswith("package://") else path
    root = ET.parse(file).getroot()
    state = next((g for g in root.iter("group_state") if g.get("name") == name), None)
    if state is None:
        raise SystemExit(f"no group_state {name!r} in {file}")
    return {j.get("name", ""): float(j.get("value", "0")) for j in state.iter("joint")
            if len(j.get("value", "").split()) == 1}


def walking_start(robot: RobotModel, posture: np.ndarray, args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray]:
    """The gait's start stance nearest ``posture``, and where its left sole goes in the world."""
    gait = Gait(GaitConfig(com_height_m=args.com_height, step_length_m=args.walk_step,
                           foot_separation_m=args.foot_separation, ankle_height_m=args.ankle_height,
                           sole_offset_x_m=0.0))
    support, back = gait.footstep(1), gait.footstep(0)
    tasks = HumanoidTasks(robot, HumanoidTaskConfig(left_foot_frame=args.left_foot, right_foot_frame=args.right_foot,
                                                    torso_frame=args.torso))
    patterns = dict(item.split("=") for item in args.weights.split(","))
    weights = JointWeights.from_patterns(robot.joint_names, {k: float(v) for k, v in patterns.items()})
    start = np.clip(posture, robot.lower + ap.LIMIT_MARGIN_RAD, robot.upper - ap.LIMIT_MARGIN_RAD)
    clik = ap.WeightedDlsClik(robot, tasks, weights, ap.NullSpacePosture(start, 1.0, weights), 20.0, 0.01)
    com = gait.world("com", 0.0)[0]
    targets = {"com": TaskSample("com", com - support.position), "torso": TaskSample("torso"),
               "swing_foot": TaskSample("swing_foot", back.position - support.position)}
    q = clik.solve_static(start, targets, 5000)
    print(f"# static IK error {clik.task_error_norm:.2e}; support foot at {np.round(support.position, 4).tolist()}")
    configuration = robot.configuration(q)
    sole_in_foot = configuration.frame_pose(args.left_foot).inverse() * configuration.frame_pose(args.left_sole)
    return q, support.position + sole_in_foot.translation + np.array([0.0, 0.0, args.clearance])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--urdf", required=True)
    parser.add_argument("--srdf", required=True)
    parser.add_argument("--posture", default="half_sitting")
    parser.add_argument("--left-foot", required=True, help="the left foot's frame (the tasks' frame)")
    parser.add_argument("--right-foot", required=True)
    parser.add_argument("--left-sole", required=True, help="the left sole's frame (levelled, --clearance up)")
    parser.add_argument("--torso", required=True)
    parser.add_argument("--clearance", type=float, default=0.01)
    parser.add_argument("--kp-legs", type=float, default=1000.0, help="nominal K_p of the legs and torso")
    parser.add_argument("--kp", type=float, default=300.0, help="nominal K_p of the other joints")
    parser.add_argument("--kd", type=float, default=30.0, help="nominal K_d")
    parser.add_argument("--dt", type=float, default=0.001)
    parser.add_argument("--walk-step", type=float, default=0.0, help="> 0: the gait's start stance for this step length")
    parser.add_argument("--foot-separation", type=float, default=0.17)
    parser.add_argument("--com-height", type=float, default=0.87)
    parser.add_argument("--ankle-height", type=float, default=0.107, help="the foot frame above the sole")
    parser.add_argument("--weights", default="leg_*=1,torso_*=4,*=100", help="IK joint weights: pattern=w,...")
    args = parser.parse_args()
    robot = RobotModel(resolve_urdf(args.urdf, "--urdf"), floating_base=True)
    names = robot.joint_names
    posture = srdf_posture(args.srdf, args.posture)
    q = np.clip(np.array([posture.get(n, 0.0) for n in names]), robot.lower, robot.upper)
    sole_at = np.array([0.0, 0.0, args.clearance])
    if args.walk_step > 0:
        q, sole_at = walking_start(robot, q, args)
    sole_in_base = robot.configuration(q).frame_pose(args.left_sole)
    level = pin.SE3(np.eye(3), sole_at)  # the left sole level, --clearance above the ground
    base = level * sole_in_base.inverse()
    world = robot.configuration(q, base_pose=base)
    left = world.frame_pose(args.left_foot)
    com_in_left_foot = left.inverse().act(world.com())
    right_in_left = left.inverse() * world.frame_pose(args.right_foot)
    torso_in_left = left.inverse() * world.frame_pose(args.torso)
    rpy = lambda rotation: pin.rpy.matrixToRpy(rotation).round(6).tolist()  # noqa: E731
    inertia = effective_joint_inertia(robot, q)
    kp, kd = capped_pd_gains(names, inertia, args.dt, kp_nominal={"leg_*": args.kp_legs, "torso_*": args.kp_legs,
                                                                  "*": args.kp}, kd_nominal=args.kd)
    print(f"# COM in the world {np.round(world.com(), 4).tolist()}")
    print(f"robot.base_position_m: {base.translation.tolist()}")
    print(f"robot.base_orientation_xyzw: {pin.Quaternion(base.rotation).coeffs().tolist()}")
    print("robot.initial_positions: {" + ", ".join(f"{n}: {round(float(v), 6)}" for n, v in zip(names, q, strict=True))
          + "}")
    print(f"task.com.value: {np.round(com_in_left_foot, 6).tolist()}")
    print(f"task.torso.value: {rpy(torso_in_left.rotation)}")
    print(f"task.swing_foot.value: {[*np.round(right_in_left.translation, 6).tolist(), *rpy(right_in_left.rotation)]}")
    for key, values in (("pd.kp", kp), ("pd.kd", kd), ("nac.kv", kd), ("nac.lambda", kp / kd)):
        print(f"{key}: {{" + ", ".join(f"{n}: {round(float(v), 3)}" for n, v in zip(names, values, strict=True)) + "}")


if __name__ == "__main__":
    main()
