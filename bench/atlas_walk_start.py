"""Start posture and gains of the walking scenarios (config/atlas_walk_gait*.yaml).

The start stance of nd_trajectory.gait: the first support (left) foot half a step ahead of the
centre, the right foot half a step behind, the COM at the centre at gait.com_height_m; torso upright,
feet flat. Solves the static IK (the prototype's weighted DLS, nearest the arms-down posture), puts
the left sole level 1 cm above its planned footstep, and prints the YAML lines of the scenario:
robot.base_position_m / base_orientation_xyzw / initial positions, the hands' x ahead of the COM
(gait.hand_offset_x_m) and the inertia-capped PD gains (legs and back K_p 5000).

    python bench/atlas_walk_start.py [--com-height 0.86] [--step 0.35]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).parent))
import atlas_prototype as ap

from nd_common.records import TaskSample
from nd_control.joint_gains import capped_pd_gains, effective_joint_inertia
from nd_ik.humanoid import HumanoidTasks, JointWeights
from nd_model.robot_model import RobotModel
from nd_model.robots.atlas import ATLAS_URDF
from nd_trajectory.gait import Gait, GaitConfig


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--com-height", type=float, default=0.86)
    parser.add_argument("--step", type=float, default=0.35)
    parser.add_argument("--clearance", type=float, default=0.01)
    parser.add_argument("--kp-legs", type=float, default=5000.0)
    args = parser.parse_args()
    robot = RobotModel(ATLAS_URDF, floating_base=True)
    names = robot.joint_names
    gait = Gait(GaitConfig(com_height_m=args.com_height, step_length_m=args.step))
    support, back = gait.footstep(1), gait.footstep(0)
    com = gait.world("com", 0.0)[0]
    tasks = HumanoidTasks(robot)
    weights = JointWeights.from_patterns(names)
    posture = np.clip(np.array([ap.START_POSTURE.get(n, 0.0) for n in names]), robot.lower + 0.02, robot.upper - 0.02)
    clik = ap.WeightedDlsClik(robot, tasks, weights, ap.NullSpacePosture(posture, 1.0, weights), 20.0, 0.01)
    targets = {"com": TaskSample("com", com - support.position), "torso": TaskSample("torso"),
               "swing_foot": TaskSample("swing_foot", back.position - support.position)}
    q = clik.solve_static(posture, targets, 5000)
    configuration = robot.configuration(q)
    base_in_foot = configuration.frame_pose("l_foot").inverse()
    foot_world = pin.SE3(np.eye(3), support.position + np.array([0.0, 0.0, args.clearance]))
    base = foot_world * base_in_foot
    world = robot.configuration(q, base_pose=base)
    hands = [world.frame_pose(f).translation[0] for f in ("l_hand", "r_hand")]
    com_world = world.com()
    inertia = effective_joint_inertia(robot, q)
    kp, kd = capped_pd_gains(names, inertia, 0.001, kp_nominal={"*_leg_*": args.kp_legs, "back_*": args.kp_legs, "*": 1000.0},
                             kd_nominal=50.0)
    print(f"# static IK error {clik.task_error_norm:.2e}; COM in the world {np.round(com_world, 4).tolist()}")
    print(f"robot.base_position_m: {base.translation.tolist()}")
    print(f"robot.base_orientation_xyzw: {pin.Quaternion(base.rotation).coeffs().tolist()}")
    print("robot.initial_positions: {" + ", ".join(f"{n}: {round(float(v), 6)}" for n, v in zip(names, q, strict=True))
          + "}")
    print(f"gait.hand_offset_x_m: {float(np.mean(hands) - com_world[0]):.4f}")
    for key, values in (("pd.kp", kp), ("pd.kd", kd), ("nac.lambda", kp / kd)):  # maps keyed by joint name
        print(f"{key}: {{" + ", ".join(f"{n}: {round(float(v), 3)}" for n, v in zip(names, values, strict=True)) + "}")


if __name__ == "__main__":
    main()
