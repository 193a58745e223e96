# Atlas walks (thesis 8.5.2, gait 1): a statically stable gait from the DNN (one relay oscillator, two
# steps per cycle, shaping FFNNs for the two feet (15 + 10 sigmoid) and the COM (10 + 15 sigmoid)),
# expressed in the current support foot's frame, switching the support foot at every touchdown
# (confirmed by /nd_sim/contacts) -> 12 x 28 M-ZNN CLIK -> NAC on a contact-phase load-shared gravity prior.
# Thesis pace: 23 s per step (6 steps in 140 s); 10 steps of 0.35 m.
# Change the pace, step length and count with -p, e.g.
#   nd run atlas_walk_gait1 -p nd_trajectory.gait.step_period_s:=6 -p nd_trajectory.gait.steps:=4
# (the run's duration follows: hold + steps x period + nd_run.duration_after_walk_s).
# It extends atlas_com (the harness, IK and controller of 8.5.1) with its own start stance and DNN gait.
# Baselines: -p nd_control.controller.type:=pd (PD + the same gravity), -p nd_control.nac.prior:=none
# (the thesis's model-free NAC).
nd_run:
  ros__parameters:
    extends: atlas_com
    description: "Atlas walks (thesis 8.5.2, gait 1): DNN gait, support-foot switching at touchdown, M-ZNN CLIK, NAC + gravity prior"
    duration_s: 240.0
    duration_after_walk_s: 4.0
nd_sim_bridge:
  ros__parameters:
    # the start stance of the gait (bench/atlas_walk_start.py): left foot half a step ahead of the centre,
    # right foot half a step behind, 0.27 m apart, COM at the centre 0.86 m above the ground; the left
    # sole 1 cm above the ground, level; harness as atlas_com (lowered 1 cm, paid out 1.5-4.5 s, released at 4.5 s)
    robot.base_position_m: [-0.051918652067193094, 0.002615023998052246, 0.8227012757874855]
    robot.base_orientation_xyzw: [0.006955873570013243, -0.06642632866510367, -0.002167857665354955, 0.9977647313250235]
    robot.initial_positions: {back_bkz: 0.003432, back_bky: 0.132976, back_bkx: -0.013714, l_arm_shy: 0.000158,
                              l_arm_shx: -1.30118, l_arm_ely: 0.300024, l_arm_elx: 0.499369, l_arm_wry: 0.200003,
                              l_arm_wrx: -9.9e-05, neck_ry: -7.8e-05, r_arm_shy: 0.000151, r_arm_shx: 1.301285,
                              r_arm_ely: 0.30003, r_arm_elx: -0.499339, r_arm_wry: 0.200003, r_arm_wrx: 0.000103,
                              l_leg_hpz: -0.002595, l_leg_hpx: 0.045029, l_leg_hpy: -0.705157, l_leg_kny: 1.132062,
                              l_leg_aky: -0.293792, l_leg_akx: -0.059145, r_leg_hpz: 0.014087, r_leg_hpx: -0.079484,
                              r_leg_hpy: -0.141161, r_leg_kny: 1.000877, r_leg_aky: -0.726313, r_leg_akx: 0.066479}
    lockstep.startup_timeout_s: 1800.0 # the first run trains the gait's networks (minutes on 2 cores; cached after)
    contacts.report_other: true       # a fall: any other link on the ground
nd_trajectory:
  ros__parameters:
    # the gait replaces atlas_com's tasks (~ removes an inherited key and the keys under it); its frames
    # follow the support foot, the oscillator runs at the gait's pace
    frame_id: ~
    support_foot: ~
    oscillator.omega_rad_s: ~
    feedback.hidden: ~
    task.torso: ~
    output.torso: ~
    task.swing_foot: ~
    output.swing_foot: ~
    task.com.mean: ~
    task.com.amplitude: ~
    walk.enabled: true
    walk.confirm_contacts: true
    walk.touchdown_timeout_s: 1.0
    feedback.enabled: false            # the relay drives the RNN (thesis 8.4.3)
    training.max_iterations: 150
    training.samples_per_cycle: 300
    gait.step_length_m: 0.35
    gait.swing_height_m: 0.10
    gait.foot_separation_m: 0.27
    gait.step_period_s: 23.0           # thesis pace; the oscillator runs at pi / period (two steps per cycle)
    gait.double_support_fraction: 0.5  # the COM shifts only in double support: half of each step
    gait.lift_fraction: 0.25           # single support: lift, move (the rest), lower
    gait.lower_fraction: 0.25
    gait.steps: 10
    gait.first_support: left
    gait.com_height_m: 0.86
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
    # humanoid.support_foot switches whenever the reference arrives in the other foot's frame; the switch
    # rebases the IK's targets and the joint reference steps there (34 samples over the limits in a
    # two-step walk): the limiter only counts until its effect on the walk is measured
    limits.enforce: false
nd_control:
  ros__parameters:
    # atlas_com's gains: K_p 1000, K_d 50, capped by each joint's effective inertia at 1 ms. Measured at 8 s
    # per step: legs and back at K_p 5000 (K_d 50) walk but rock (COM +-20 mm at ~1 Hz: the stance ankle's
    # capped K_d leaves the whole body undamped on it); K_d 200 clamps torques and falls; K_p 1000 walks
    # without a clamp (README)
    pd.load_follows_contacts: true     # single support: the support foot carries the weight; double: shared
    pd.contact_ramp_s: 0.1
