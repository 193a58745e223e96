# Atlas (thesis 8.5.1), COM z sinusoid, with the thesis's model-free neuro-adaptive controller: atlas_com
# without the gravity prior. It stands through both periods but tracks the COM to about 1.5 / 0.1 / 1.0 cm
# (x / y / z RMS) and the torso to about 2 deg: the networks learn the legs' load only up to the
# e-modification's leakage (see README).
nd_run:
  ros__parameters:
    description: "Atlas COM z sinusoid, two 12 s periods; model-free NAC (no gravity prior)"
    nodes: [nd_sim_bridge, nd_trajectory, nd_ik, nd_control]
    duration_s: 29.5
nd_sim_bridge:
  ros__parameters:
    robot.urdf: atlas/atlas.urdf
    robot.fixed_base: false
    # the left sole 1 cm above the ground, level (the pelvis pitched -7.75 deg); harness: held, lowered
    # 1 cm from 0.2 s to 1.2 s (onto the feet), then it pays out: its force limit falls from 1200 N (the
    # robot weighs 892 N) to 0 over 1.5-4.5 s, so the feet take the weight gradually; released at 4.5 s
    robot.base_position_m: [-0.05824022107818529, -0.13470331975688032, 0.8477197415159736]
    robot.base_orientation_xyzw: [-1.0880686067401196e-05, -0.06762839851152701, 5.759152654581321e-06, 0.9977105790574784]
    # start: the IK solution for COM (0.043, -0.135, 0.80) in the left foot frame nearest an arms-down
    # posture (arm joints with lower limit 0 start inside)
    robot.initial_positions: {back_bkz: -1e-05, back_bky: 0.135358, back_bkx: 2.1e-05, l_arm_shy: 0.000253,
                              l_arm_shx: -1.301174, l_arm_ely: 0.300007, l_arm_elx: 0.499374, l_arm_wry: 0.200002,
                              l_arm_wrx: -9.9e-05, neck_ry: -7.6e-05, r_arm_shy: 0.000253, r_arm_shx: 1.301174,
                              r_arm_ely: 0.300007, r_arm_elx: -0.499374, r_arm_wry: 0.200002, r_arm_wrx: 9.9e-05,
                              l_leg_hpz: -0.008164, l_leg_hpx: 0.059801, l_leg_hpy: -0.420172, l_leg_kny: 1.051974,
                              l_leg_aky: -0.496198, l_leg_akx: -0.060333, r_leg_hpz: 0.008244, r_leg_hpx: -0.060532,
                              r_leg_hpy: -0.419997, r_leg_kny: 1.051657, r_leg_aky: -0.496049, r_leg_akx: 0.061112}
    physics.time_step_s: 0.001
    world.ground_plane: true
    world.ground_friction: 1.0
    contacts.links: [l_foot, r_foot]
    harness.enabled: true
    harness.lower_start_s: 0.2
    harness.lower_duration_s: 1.0
    harness.lower_by_m: 0.010
    harness.release_time_s: 4.5
    harness.unload_duration_s: 3.0
    harness.max_force_n: 1200.0
nd_trajectory:
  ros__parameters:
    # one oscillator (omega = pi/6: 12 s period) drives every task (thesis 8.5.1); tasks in the left foot frame
    # (URDF axes, y to the left: the right foot is at y = -0.27, the COM at y = -0.135)
    source: dnn
    frame_id: l_foot
    support_foot: l_foot
    hold_until_s: 5.5                  # stand still until 1 s after the release
    oscillator.omega_rad_s: 0.5235987755982988
    feedback.enabled: true
    feedback.hidden: [10]
    tasks: [com, torso, swing_foot]
    task.com.curve: sinusoid
    task.com.mean: [0.043, -0.135, 0.7]
    task.com.amplitude: [0.0, 0.0, 0.1]  # z = 0.7 + 0.1 cos(theta): starts at the top, 0.8 m
    task.com.hidden: [3]                 # thesis: 3 hidden neurons
    output.com.coordinates: [x, y, z]
    task.torso.curve: constant
    task.torso.value: [0.0, 0.0, 0.0]
    output.torso.coordinates: [roll, pitch, yaw]
    task.swing_foot.curve: constant
    task.swing_foot.value: [0.0, -0.27, 0.0, 0.0, 0.0, 0.0]
    output.swing_foot.coordinates: [x, y, z, roll, pitch, yaw]
nd_ik:
  ros__parameters:
    robot.urdf: atlas/atlas.urdf
    robot.floating_base: true
    task_set: humanoid                 # COM (3) + torso rpy (3) + swing foot pose (6) = 12 rows x 28 joints
    humanoid.support_foot: left
    solver: clik
    rate_divisor: 5                    # IK at 200 Hz (a 12 x 28 M-ZNN CLIK step costs ~2 ms in Python); the joint
                                       # reference is extrapolated exactly at constant acceleration in between
    clik.gain_per_s: [20.0]
    clik.posture_gain_per_s: 1.0       # null-space pull to the start posture (weighted: legs 1, back 4, arms/neck 100)
    inverse.kind: mzn
    inverse.mzn.gamma: 10.0
    inverse.mzn.damping: 0.01          # the thesis's lambda
nd_control:
  ros__parameters:
    robot.urdf: atlas/atlas.urdf
    robot.floating_base: true
    controller.type: nac
    # gains per joint, keyed by joint name: K_p 1000, K_d 50, capped by each joint's effective inertia at
    # 1 ms (K_d dt / I <= 0.5, K_p <= (0.5/dt)^2 I): wrists, elbows, neck and ankles get less damping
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
    pd.gravity_model: load_shared      # double support: the weight shared between the feet
    pd.load_ramp_s: 0.3
    # NAC: K_v = K_d and Lambda = K_p / K_d per joint (the same PD part); five networks (table 8.1)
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
    nac.prior: none                    # the thesis's model-free controller
    # e-modification: at 0.01 (the arm's value) the weights act like a stiff integral term and the
    # ankles rock until the robot falls (t ~ 14 s); 0.1 stands, 0.3 tracks best
    nac.kappa: 0.1                     # 0.3 leaks too much without a prior (COM x 3.9 cm)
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
    # light joints (wrists, elbows, neck) have Lambda = K_p/K_d up to 500: at the legs' rates their networks
    # chatter at the torque limits, so the arms and the body learn 40x slower
    nac.groups.left_arm.f: 5.0
    nac.groups.left_arm.g: 1.0
    nac.groups.right_arm.f: 5.0
    nac.groups.right_arm.g: 1.0
    nac.groups.body.f: 5.0
    nac.groups.body.g: 1.0
    # the legs learn the robot's weight themselves: 5x the default rates (3000 / 300 chatters and falls)
    nac.groups.left_leg.f: 1000.0
    nac.groups.left_leg.g: 100.0
    nac.groups.right_leg.f: 1000.0
    nac.groups.right_leg.g: 100.0
