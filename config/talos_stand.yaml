# Talos (PAL Robotics; example-robot-data's talos_reduced.urdf, 32 joints, 90.3 kg): the second humanoid,
# through the same four nodes as atlas_stand and with no code of its own: only this file. Harness start
# (lowered 1 cm onto the feet, unloaded over 3 s, released at 4.5 s), then stand; the start is the SRDF's
# half-sitting posture with the left sole level 1 cm above the ground, the tasks (COM, torso, right foot in
# the left foot's frame) and the inertia-capped gains from
#   python bench/humanoid_stand_start.py --urdf package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf \
#     --srdf package://example-robot-data/robots/talos_data/srdf/talos.srdf --left-foot leg_left_6_link \
#     --right-foot leg_right_6_link --left-sole left_sole_link --torso torso_2_link
# Controller: PD + the load-shared gravity prior; -p nd_control.controller.type:=nac for the NAC.
nd_run:
  ros__parameters:
    description: "Talos (example-robot-data): harness release, then stand; PD + load-shared gravity prior"
    nodes: [nd_sim_bridge, nd_trajectory, nd_ik, nd_control]
    duration_s: 10.0
nd_sim_bridge:
  ros__parameters:
    robot.urdf: package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf
    robot.fixed_base: false
    robot.base_position_m: [0.008846952891378433, -0.08655803614049955, 1.029125668431807]
    robot.base_orientation_xyzw: [0.0008539998961940264, 0.0, 0.0, 0.9999996353420222]
    robot.initial_positions: {leg_left_1_joint: 0.0, leg_left_2_joint: 0.0, leg_left_3_joint: -0.411354,
                             leg_left_4_joint: 0.859395, leg_left_5_joint: -0.448041, leg_left_6_joint:
                             -0.001708, leg_right_1_joint: 0.0, leg_right_2_joint: 0.0, leg_right_3_joint:
                             -0.411354, leg_right_4_joint: 0.859395, leg_right_5_joint: -0.448041,
                             leg_right_6_joint: -0.001708, torso_1_joint: 0.0, torso_2_joint: 0.006761,
                             arm_left_1_joint: 0.25847, arm_left_2_joint: 0.173046, arm_left_3_joint: -0.0002,
                             arm_left_4_joint: -0.525366, arm_left_5_joint: 0.0, arm_left_6_joint: 0.0,
                             arm_left_7_joint: 0.1, gripper_left_joint: 0.0, arm_right_1_joint: -0.25847,
                             arm_right_2_joint: -0.173046, arm_right_3_joint: 0.0002, arm_right_4_joint:
                             -0.525366, arm_right_5_joint: 0.0, arm_right_6_joint: 0.0, arm_right_7_joint: 0.1,
                             gripper_right_joint: 0.0, head_1_joint: 0.0, head_2_joint: 0.0}
    physics.time_step_s: 0.001
    world.ground_plane: true
    world.ground_friction: 1.0
    contacts.links: [leg_left_6_link, leg_right_6_link]
    harness.enabled: true
    harness.lower_start_s: 0.2
    harness.lower_duration_s: 1.0
    harness.lower_by_m: 0.010
    harness.release_time_s: 4.5
    harness.unload_duration_s: 3.0
    harness.max_force_n: 1200.0      # Talos weighs 886 N
nd_trajectory:
  ros__parameters:
    source: dnn
    frame_id: leg_left_6_link
    support_foot: leg_left_6_link
    hold_until_s: 5.5
    oscillator.omega_rad_s: 0.5235987755982988
    feedback.enabled: false            # every task is constant: nothing to feed back
    tasks: [com, torso, swing_foot]
    task.com.curve: constant
    task.com.value: [0.005683, -0.085077, 0.769539]
    output.com.coordinates: [x, y, z]
    task.torso.curve: constant
    task.torso.value: [0.001708, 0.006761, 1.2e-05]
    output.torso.coordinates: [roll, pitch, yaw]
    task.swing_foot.curve: constant
    task.swing_foot.value: [0.0, -0.17, -0.00029, 0.0, 0.0, 0.0]
    output.swing_foot.coordinates: [x, y, z, roll, pitch, yaw]
    walk.left_foot_frame: leg_left_6_link
    walk.right_foot_frame: leg_right_6_link
nd_ik:
  ros__parameters:
    robot.urdf: package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf
    robot.floating_base: true
    task_set: humanoid
    humanoid.support_foot: left
    humanoid.left_foot_frame: leg_left_6_link
    humanoid.right_foot_frame: leg_right_6_link
    humanoid.torso_frame: torso_2_link
    joint_weights.patterns: ["leg_*", "torso_*", "arm_*", "gripper_*", "head_*"]
    joint_weights.values: [1.0, 4.0, 100.0, 100.0, 100.0]
    solver: clik
    rate_divisor: 5
    clik.gain_per_s: [20.0]
    clik.posture_gain_per_s: 1.0
    inverse.kind: mzn
    inverse.mzn.gamma: 10.0
    inverse.mzn.damping: 0.01
nd_control:
  ros__parameters:
    robot.urdf: package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf
    robot.floating_base: true
    controller.type: pd
    feet.left_sole_frame: left_sole_link
    feet.right_sole_frame: right_sole_link
    feet.left_contact: leg_left_6_link
    feet.right_contact: leg_right_6_link
    pd.kp: {leg_left_1_joint: 1000.0, leg_left_2_joint: 1000.0, leg_left_3_joint: 1000.0, leg_left_4_joint:
           1000.0, leg_left_5_joint: 1000.0, leg_left_6_joint: 1000.0, leg_right_1_joint: 1000.0,
           leg_right_2_joint: 1000.0, leg_right_3_joint: 1000.0, leg_right_4_joint: 1000.0, leg_right_5_joint:
           1000.0, leg_right_6_joint: 1000.0, torso_1_joint: 1000.0, torso_2_joint: 1000.0, arm_left_1_joint:
           300.0, arm_left_2_joint: 300.0, arm_left_3_joint: 300.0, arm_left_4_joint: 300.0, arm_left_5_joint:
           300.0, arm_left_6_joint: 300.0, arm_left_7_joint: 300.0, gripper_left_joint: 276.84,
           arm_right_1_joint: 300.0, arm_right_2_joint: 300.0, arm_right_3_joint: 300.0, arm_right_4_joint:
           300.0, arm_right_5_joint: 300.0, arm_right_6_joint: 300.0, arm_right_7_joint: 300.0,
           gripper_right_joint: 276.937, head_1_joint: 300.0, head_2_joint: 300.0}
    pd.kd: {leg_left_1_joint: 30.0, leg_left_2_joint: 30.0, leg_left_3_joint: 30.0, leg_left_4_joint: 30.0,
           leg_left_5_joint: 10.65, leg_left_6_joint: 3.414, leg_right_1_joint: 30.0, leg_right_2_joint: 30.0,
           leg_right_3_joint: 30.0, leg_right_4_joint: 30.0, leg_right_5_joint: 10.649, leg_right_6_joint:
           3.416, torso_1_joint: 30.0, torso_2_joint: 30.0, arm_left_1_joint: 29.034, arm_left_2_joint: 30.0,
           arm_left_3_joint: 4.525, arm_left_4_joint: 29.107, arm_left_5_joint: 1.929, arm_left_6_joint: 4.648,
           arm_left_7_joint: 4.441, gripper_left_joint: 0.554, arm_right_1_joint: 29.041, arm_right_2_joint:
           30.0, arm_right_3_joint: 4.532, arm_right_4_joint: 29.293, arm_right_5_joint: 1.933,
           arm_right_6_joint: 4.557, arm_right_7_joint: 4.436, gripper_right_joint: 0.554, head_1_joint: 13.966,
           head_2_joint: 2.275}
    pd.gravity_compensation: true
    pd.gravity_model: load_shared
    pd.load_ramp_s: 0.3
    nac.kv: {leg_left_1_joint: 30.0, leg_left_2_joint: 30.0, leg_left_3_joint: 30.0, leg_left_4_joint: 30.0,
            leg_left_5_joint: 10.65, leg_left_6_joint: 3.414, leg_right_1_joint: 30.0, leg_right_2_joint: 30.0,
            leg_right_3_joint: 30.0, leg_right_4_joint: 30.0, leg_right_5_joint: 10.649, leg_right_6_joint:
            3.416, torso_1_joint: 30.0, torso_2_joint: 30.0, arm_left_1_joint: 29.034, arm_left_2_joint: 30.0,
            arm_left_3_joint: 4.525, arm_left_4_joint: 29.107, arm_left_5_joint: 1.929, arm_left_6_joint: 4.648,
            arm_left_7_joint: 4.441, gripper_left_joint: 0.554, arm_right_1_joint: 29.041, arm_right_2_joint:
            30.0, arm_right_3_joint: 4.532, arm_right_4_joint: 29.293, arm_right_5_joint: 1.933,
            arm_right_6_joint: 4.557, arm_right_7_joint: 4.436, gripper_right_joint: 0.554, head_1_joint:
            13.966, head_2_joint: 2.275}
    nac.lambda: {leg_left_1_joint: 33.333, leg_left_2_joint: 33.333, leg_left_3_joint: 33.333, leg_left_4_joint:
                33.333, leg_left_5_joint: 93.896, leg_left_6_joint: 292.889, leg_right_1_joint: 33.333,
                leg_right_2_joint: 33.333, leg_right_3_joint: 33.333, leg_right_4_joint: 33.333,
                leg_right_5_joint: 93.903, leg_right_6_joint: 292.708, torso_1_joint: 33.333, torso_2_joint:
                33.333, arm_left_1_joint: 10.333, arm_left_2_joint: 10.0, arm_left_3_joint: 66.301,
                arm_left_4_joint: 10.307, arm_left_5_joint: 155.53, arm_left_6_joint: 64.54, arm_left_7_joint:
                67.545, gripper_left_joint: 500.0, arm_right_1_joint: 10.33, arm_right_2_joint: 10.0,
                arm_right_3_joint: 66.195, arm_right_4_joint: 10.241, arm_right_5_joint: 155.223,
                arm_right_6_joint: 65.834, arm_right_7_joint: 67.631, gripper_right_joint: 500.0, head_1_joint:
                21.481, head_2_joint: 131.865}
    nac.f: 200.0
    nac.g: 50.0
    nac.prior: load_shared
    nac.kappa: 0.3
    nac.kz: 0.01
    nac.zb: 10.0
    nac.integrator: euler
    nac.groups.left_leg.joints: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint,
                                 leg_left_6_joint]
    nac.groups.left_leg.hidden: 8
    nac.groups.right_leg.joints: [leg_right_1_joint, leg_right_2_joint, leg_right_3_joint, leg_right_4_joint,
                                  leg_right_5_joint, leg_right_6_joint]
    nac.groups.right_leg.hidden: 8
    nac.groups.left_arm.joints: [arm_left_1_joint, arm_left_2_joint, arm_left_3_joint, arm_left_4_joint, arm_left_5_joint,
                                 arm_left_6_joint, arm_left_7_joint, gripper_left_joint]
    nac.groups.left_arm.hidden: 10
    nac.groups.left_arm.f: 5.0
    nac.groups.left_arm.g: 1.0
    nac.groups.right_arm.joints: [arm_right_1_joint, arm_right_2_joint, arm_right_3_joint, arm_right_4_joint,
                                  arm_right_5_joint, arm_right_6_joint, arm_right_7_joint, gripper_right_joint]
    nac.groups.right_arm.hidden: 10
    nac.groups.right_arm.f: 5.0
    nac.groups.right_arm.g: 1.0
    nac.groups.body.joints: [torso_1_joint, torso_2_joint, head_1_joint, head_2_joint]
    nac.groups.body.hidden: 10
    nac.groups.body.f: 5.0
    nac.groups.body.g: 1.0
