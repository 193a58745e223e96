# Atlas walks gait 2 (arm swing) at 6 s per step (4x the thesis's pace): atlas_walk_gait2 (which this
# extends) with the load-weighted stance-ankle damping of atlas_walk_gait1_fast, and the hip yaw joints
# made 20x as expensive in the weighted IK: with the default weights the IK swings the hands by turning
# the pelvis on the hip yaws, which reach their limits late in each single support (then the M-ZNN falls
# back to DLS and the reference is clamped); this pace fell in its 9th step that way.
nd_run:
  ros__parameters:
    extends: atlas_walk_gait2
    description: "Atlas walks gait 2 (arm swing) at 6 s per step with load-weighted stance-ankle damping and heavier hip yaws"
nd_trajectory:
  ros__parameters:
    gait.step_period_s: 6.0
nd_ik:
  ros__parameters:
    # W in q'^T W q' (first match wins): the humanoid defaults (legs 1, back 4, arms and neck 100) and hip yaw 20
    joint_weights.patterns: ["*_leg_hpz", "*_leg_*", "back_*", "*_arm_*", "neck_*"]
    joint_weights.values: [20.0, 1.0, 4.0, 100.0, 100.0]
nd_control:
  ros__parameters:
    stance_damping.left_joints: [l_leg_aky, l_leg_akx]
    stance_damping.right_joints: [r_leg_aky, r_leg_akx]
    stance_damping.kd: [30.0]              # N m s/rad on each stance ankle joint at full load
    stance_damping.full_load_n: 900.0      # weight min(1, F_n / 900 N) per foot (Atlas weighs 892 N)
