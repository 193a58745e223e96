# Talos walks dynamically: atlas_walk_dynamic's gait (COM from ZMP preview control over the footsteps,
# the DNN learns the steady cycle, start and stop analytic; 1.0 s single + 0.5 s double support) on
# Talos, 4 steps of 0.1 m, 5 cm lift, through the same four nodes; talos_stand (which this extends) with
# the gait's start stance and stiffer legs (K_p 5000, capped by each joint's inertia; at 3000 it falls
# after the 4th step), from
#   python bench/humanoid_stand_start.py --urdf package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf \
#     --srdf package://example-robot-data/robots/talos_data/srdf/talos.srdf --left-foot leg_left_6_link \
#     --right-foot leg_right_6_link --left-sole left_sole_link --torso torso_2_link --walk-step 0.1 --kp-legs 5000
nd_run:
  ros__parameters:
    extends: talos_stand
    description: "Talos walks dynamically: 4 steps of 0.1 m at 1.5 s per step, COM from ZMP preview control, DNN gait, PD + gravity prior"
    duration_after_walk_s: 1.0
nd_sim_bridge:
  ros__parameters:
    robot.base_position_m: [0.0009993498243215243, -0.0015942272915574346, 1.0215452465269967]
    robot.base_orientation_xyzw: [2.091624078858518e-05, -0.006724786176830782, -0.0031155714855273598,
                                 0.9999725346366796]
    robot.initial_positions: {leg_left_1_joint: 0.0062, leg_left_2_joint: 0.002323, leg_left_3_joint: -0.497007,
                             leg_left_4_joint: 0.891406, leg_left_5_joint: -0.380949, leg_left_6_joint:
                             -0.002323, leg_right_1_joint: 0.0062, leg_right_2_joint: 0.002318,
                             leg_right_3_joint: -0.34831, leg_right_4_joint: 0.907193, leg_right_5_joint:
                             -0.545432, leg_right_6_joint: -0.002318, torso_1_joint: 0.006231, torso_2_joint:
                             0.01345, arm_left_1_joint: 0.258474, arm_left_2_joint: 0.172999, arm_left_3_joint:
                             -0.000209, arm_left_4_joint: -0.525321, arm_left_5_joint: 1e-06, arm_left_6_joint:
                             -4e-06, arm_left_7_joint: 0.100008, gripper_left_joint: -0.02, arm_right_1_joint:
                             -0.258474, arm_right_2_joint: -0.173005, arm_right_3_joint: 0.000208,
                             arm_right_4_joint: -0.525322, arm_right_5_joint: -0.0, arm_right_6_joint: 3e-06,
                             arm_right_7_joint: 0.100007, gripper_right_joint: -0.02, head_1_joint: -2e-06,
                             head_2_joint: 0.0}
    lockstep.startup_timeout_s: 1800.0 # the first run trains the gait's networks
    contacts.report_other: true        # a fall: any other link on the ground
nd_trajectory:
  ros__parameters:
    frame_id: ~
    support_foot: ~
    oscillator.omega_rad_s: ~
    task.torso: ~
    output.torso: ~
    task.swing_foot: ~
    output.swing_foot: ~
    task.com.value: ~
    walk.enabled: true
    walk.confirm_contacts: true
    walk.touchdown_timeout_s: 0.2
    training.max_iterations: 150
    training.samples_per_cycle: 300
    gait.com_model: zmp_preview
    gait.step_length_m: 0.1
    gait.swing_height_m: 0.05
    gait.foot_separation_m: 0.17
    gait.step_period_s: 1.5
    gait.double_support_fraction: 0.3333333333333333
    gait.lift_fraction: 0.3
    gait.lower_fraction: 0.3
    gait.lead_s: 1.6
    gait.settle_s: 1.5
    gait.steps: 4
    gait.first_support: left
    gait.com_height_m: 0.87
    gait.ankle_height_m: 0.107         # leg_*_6_link above its sole
    gait.sole_offset_x_m: 0.0          # the sole's centre right below it
    tasks: [left_foot, right_foot, com]
    task.left_foot.curve: gait
    task.left_foot.gait_curve: left_foot
    task.left_foot.hidden: [15, 10]
    task.left_foot.activation: logsig
    output.left_foot.coordinates: [x, y, z]
    task.right_foot.curve: gait
    task.right_foot.gait_curve: right_foot
    task.right_foot.hidden: [15, 10]
    task.right_foot.activation: logsig
    output.right_foot.coordinates: [x, y, z]
    task.com.curve: gait
    task.com.gait_curve: com
    task.com.hidden: [10, 15]
    task.com.activation: logsig
nd_ik:
  ros__parameters:
    limits.enforce: false
nd_control:
  ros__parameters:
    pd.kp: {leg_left_1_joint: 5000.0, leg_left_2_joint: 5000.0, leg_left_3_joint: 5000.0, leg_left_4_joint:
           5000.0, leg_left_5_joint: 5000.0, leg_left_6_joint: 1679.398, leg_right_1_joint: 5000.0,
           leg_right_2_joint: 5000.0, leg_right_3_joint: 5000.0, leg_right_4_joint: 5000.0, leg_right_5_joint:
           5000.0, leg_right_6_joint: 1722.52, torso_1_joint: 5000.0, torso_2_joint: 5000.0, arm_left_1_joint:
           300.0, arm_left_2_joint: 300.0, arm_left_3_joint: 300.0, arm_left_4_joint: 300.0, arm_left_5_joint:
           300.0, arm_left_6_joint: 300.0, arm_left_7_joint: 300.0, gripper_left_joint: 276.69,
           arm_right_1_joint: 300.0, arm_right_2_joint: 300.0, arm_right_3_joint: 300.0, arm_right_4_joint:
           300.0, arm_right_5_joint: 300.0, arm_right_6_joint: 300.0, arm_right_7_joint: 300.0,
           gripper_right_joint: 276.797, head_1_joint: 300.0, head_2_joint: 300.0}
    pd.kd: {leg_left_1_joint: 30.0, leg_left_2_joint: 30.0, leg_left_3_joint: 30.0, leg_left_4_joint: 30.0,
           leg_left_5_joint: 10.699, leg_left_6_joint: 3.359, leg_right_1_joint: 30.0, leg_right_2_joint: 30.0,
           leg_right_3_joint: 30.0, leg_right_4_joint: 30.0, leg_right_5_joint: 10.661, leg_right_6_joint:
           3.445, torso_1_joint: 30.0, torso_2_joint: 30.0, arm_left_1_joint: 29.067, arm_left_2_joint: 30.0,
           arm_left_3_joint: 4.525, arm_left_4_joint: 29.094, arm_left_5_joint: 1.929, arm_left_6_joint: 4.648,
           arm_left_7_joint: 4.443, gripper_left_joint: 0.553, arm_right_1_joint: 29.073, arm_right_2_joint:
           30.0, arm_right_3_joint: 4.532, arm_right_4_joint: 29.279, arm_right_5_joint: 1.932,
           arm_right_6_joint: 4.557, arm_right_7_joint: 4.437, gripper_right_joint: 0.554, head_1_joint: 13.963,
           head_2_joint: 2.275}
    pd.load_follows_contacts: true
    pd.contact_ramp_s: 0.1
    stance_damping.left_joints: [leg_left_5_joint, leg_left_6_joint]
    stance_damping.right_joints: [leg_right_5_joint, leg_right_6_joint]
    stance_damping.left_link: leg_left_6_link
    stance_damping.right_link: leg_right_6_link
    stance_damping.kd: [30.0]
    stance_damping.full_load_n: 886.0  # Talos weighs 886 N
