# Atlas walks (thesis 8.5.2, gait 1): a statically stable gait from the DNN (one relay oscillator, two
# steps per cycle, shaping FFNNs for the two feet (15 + 10 sigmoid) and the COM (10 + 15 sigmoid)),
# expressed in the current support foot's frame, switching the support foot at every touchdown
# (confirmed by /nd_sim/contacts) -> 12 x 28 M-ZNN CLIK -> NAC on a contact-phase load-shared gravity prior.
# Thesis pace: 23 s per step (6 steps in 140 s); 10 steps of 0.35 m.
# Change the pace, step length and count with -p, e.g.
#   nd run atlas_walk_gait1 -p nd_trajectory.gait.step_period_s:=6 -p nd_trajectory.gait.steps:=4
# (the run's duration follows: hold + steps x period + nd_run.duration_after_walk_s).
# Baselines: -p nd_control.controller.type:=pd (PD + the same gravity), -p nd_control.nac.prior:=none
# (the thesis's model-free NAC).
nd_run:
  ros__parameters:
    description: "Atlas walks (thesis 8.5.2, gait 1): DNN gait, support-foot switching at touchdown, M-ZNN CLIK, NAC + gravity prior"
    nodes: [nd_sim_bridge, nd_trajectory, nd_ik, nd_control]
    duration_s: 240.0
    duration_after_walk_s: 4.0
nd_sim_bridge:
  ros__parameters:
    robot.urdf: atlas/atlas.urdf
    robot.fixed_base: false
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
    physics.time_step_s: 0.001
    lockstep.startup_timeout_s: 1800.0 # the first run trains the gait's networks (minutes on 2 cores; cached after)
    world.ground_plane: true
    world.ground_friction: 1.0
    contacts.links: [l_foot, r_foot]
    contacts.report_other: true       # a fall: any other link on the ground
    harness.enabled: true
    harness.lower_start_s: 0.2
    harness.lower_duration_s: 1.0
    harness.lower_by_m: 0.010
    harness.release_time_s: 4.5
    harness.unload_duration_s: 3.0
    harness.max_force_n: 1200.0
nd_trajectory:
  ros__parameters:
    source: dnn
    walk.enabled: true
    walk.confirm_contacts: true
    walk.touchdown_timeout_s: 1.0
    hold_until_s: 5.5                  # stand still until 1 s after the release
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
    output.com.coordinates: [x, y, z]
nd_ik:
  ros__parameters:
    robot.urdf: atlas/atlas.urdf
    robot.floating_base: true
    task_set: humanoid                 # COM (3) + torso rpy (3) + swing foot pose (6) = 12 rows x 28 joints
    humanoid.support_foot: left        # switched whenever the reference arrives in the other foot's frame
    solver: clik
    # the support switch rebases the IK's targets and the joint reference steps there (34 samples over
    # the limits in a two-step walk): the limiter only counts until its effect on the walk is measured
    limits.enforce: false
    rate_divisor: 5
    clik.gain_per_s: [20.0]
    clik.posture_gain_per_s: 1.0
    inverse.kind: mzn
    inverse.mzn.gamma: 10.0
    inverse.mzn.damping: 0.01
nd_control:
  ros__parameters:
    robot.urdf: atlas/atlas.urdf
    robot.floating_base: true
    controller.type: nac
    # gains of atlas_com: K_p 1000, K_d 50, capped by each joint's effective inertia at 1 ms (K_d dt / I <= 0.5,
    # K_p <= (0.5/dt)^2 I). Measured at 8 s per step: legs and back at K_p 5000 (K_d 50) walk but rock (COM
    # +-20 mm at ~1 Hz: the stance ankle's capped K_d leaves the whole body undamped on it); K_d 200 clamps
    # torques and falls; K_p 1000 walks without a clamp (README)
    pd.kp: {back_bkz: 1000.0, back_bky: 1000.0, back_bkx: 1000.0, l_arm_shy: 1000.0, l_arm_shx: 1000.0,
            l_arm_ely: 1000.0, l_arm_elx: 1000.0, l_arm_wry: 639.872, l_arm_wrx: 1000.0, neck_ry: 1000.0,
            r_arm_shy: 1000.0, r_arm_shx: 1000.0, r_arm_ely: 1000.0, r_arm_elx: 1000.0, r_arm_wry: 639.885,
            r_arm_wrx: 1000.0, l_leg_hpz: 1000.0, l_leg_hpx: 1000.0, l_leg_hpy: 1000.0, l_leg_kny: 1000.0,
            l_leg_aky: 1000.0, l_leg_akx: 1000.0, r_leg_hpz: 1000.0, r_leg_hpx: 1000.0, r_leg_hpy: 1000.0,
            r_leg_kny: 1000.0, r_leg_aky: 1000.0, r_leg_akx: 1000.0}
    pd.kd: {back_bkz: 50.0, back_bky: 50.0, back_bkx: 50.0, l_arm_shy: 50.0, l_arm_shx: 50.0, l_arm_ely: 8.977,
            l_arm_elx: 23.113, l_arm_wry: 1.28, l_arm_wrx: 4.492, neck_ry: 6.739, r_arm_shy: 50.0, r_arm_shx: 50.0,
            r_arm_ely: 8.981, r_arm_elx: 23.114, r_arm_wry: 1.28, r_arm_wrx: 4.492, l_leg_hpz: 44.072, l_leg_hpx: 50.0,
            l_leg_hpy: 50.0, l_leg_kny: 50.0, l_leg_aky: 5.766, l_leg_akx: 2.728, r_leg_hpz: 44.057, r_leg_hpx: 50.0,
            r_leg_hpy: 50.0, r_leg_kny: 50.0, r_leg_aky: 5.765, r_leg_akx: 2.728}
    pd.gravity_compensation: true
    pd.gravity_model: load_shared
    pd.load_ramp_s: 0.3
    pd.load_follows_contacts: true     # single support: the support foot carries the weight; double: shared
    pd.contact_ramp_s: 0.1
    nac.kv: {back_bkz: 50.0, back_bky: 50.0, back_bkx: 50.0, l_arm_shy: 50.0, l_arm_shx: 50.0, l_arm_ely: 8.977,
             l_arm_elx: 23.113, l_arm_wry: 1.28, l_arm_wrx: 4.492, neck_ry: 6.739, r_arm_shy: 50.0, r_arm_shx: 50.0,
             r_arm_ely: 8.981, r_arm_elx: 23.114, r_arm_wry: 1.28, r_arm_wrx: 4.492, l_leg_hpz: 44.072,
             l_leg_hpx: 50.0, l_leg_hpy: 50.0, l_leg_kny: 50.0, l_leg_aky: 5.766, l_leg_akx: 2.728, r_leg_hpz: 44.057,
             r_leg_hpx: 50.0, r_leg_hpy: 50.0, r_leg_kny: 50.0, r_leg_aky: 5.765, r_leg_akx: 2.728}
    nac.lambda: {back_bkz: 20.0, back_bky: 20.0, back_bkx: 20.0, l_arm_shy: 20.0, l_arm_shx: 20.0, l_arm_ely: 111.396,
                 l_arm_elx: 43.266, l_arm_wry: 499.9, l_arm_wrx: 222.618, neck_ry: 148.39, r_arm_shy: 20.0,
                 r_arm_shx: 20.0, r_arm_ely: 111.346, r_arm_elx: 43.264, r_arm_wry: 499.91, r_arm_wrx: 222.618,
                 l_leg_hpz: 22.69, l_leg_hpx: 20.0, l_leg_hpy: 20.0, l_leg_kny: 20.0, l_leg_aky: 173.43,
                 l_leg_akx: 366.569, r_leg_hpz: 22.698, r_leg_hpx: 20.0, r_leg_hpy: 20.0, r_leg_kny: 20.0,
                 r_leg_aky: 173.461, r_leg_akx: 366.569}
    nac.f: 200.0
    nac.g: 50.0
    nac.prior: load_shared
    nac.kappa: 0.3
    nac.kz: 0.01
    nac.zb: 10.0
    nac.integrator: euler
    nac.groups.left_leg.joints: [l_leg_hpz, l_leg_hpx, l_leg_hpy, l_leg_kny, l_leg_aky, l_leg_akx]
    nac.groups.left_leg.hidden: 8
    nac.groups.right_leg.joints: [r_leg_hpz, r_leg_hpx, r_leg_hpy, r_leg_kny, r_leg_aky, r_leg_akx]
    nac.groups.right_leg.hidden: 8
    nac.groups.left_arm.joints: [l_arm_shy, l_arm_shx, l_arm_ely, l_arm_elx, l_arm_wry, l_arm_wrx]
    nac.groups.left_arm.hidden: 10
    nac.groups.right_arm.joints: [r_arm_shy, r_arm_shx, r_arm_ely, r_arm_elx, r_arm_wry, r_arm_wrx]
    nac.groups.right_arm.hidden: 10
    nac.groups.body.joints: [back_bkz, back_bky, back_bkx, neck_ry]
    nac.groups.body.hidden: 10
    nac.groups.left_arm.f: 5.0
    nac.groups.left_arm.g: 1.0
    nac.groups.right_arm.f: 5.0
    nac.groups.right_arm.g: 1.0
    nac.groups.body.f: 5.0
    nac.groups.body.g: 1.0
