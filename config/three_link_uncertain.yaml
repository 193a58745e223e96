# Model uncertainty (issue 6): three_link_neuro on an arm that differs from every node's model: link
# masses +30 %, a 1 kg payload at the tip, joint friction 0.5 N m s/rad + 1 N m. NAC needs no model;
# compare `-p nd_control.controller.type:=computed_torque` (the nominal model) and `:=pd`.
#
# Thesis ch. 7.4: the full neuro-dynamic pipeline on the three-link arm: the DNN with intelligent
# feedback draws the circle (diameter 0.5 m, 2 pi rad/s), the M-ZNN tracks the Jacobian's DLS
# inverse inside closed-loop IK (eq. 2.9, 6.19), and the neuro-adaptive controller (eq. 7.11-7.26)
# tracks the joints, on the PyBullet arm. Same robot, circle and start as the chapter-5 scenarios.
nd_run:
  ros__parameters:
    description: "ch. 7 under model uncertainty: the simulated arm +30 % mass, 1 kg tip payload, joint friction"
    nodes: [nd_sim_bridge, nd_trajectory, nd_ik, nd_control]
    duration_s: 50.0
nd_sim_bridge:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    robot.fixed_base: true
    robot.initial_positions: {joint1: -0.11698731249486194, joint2: -0.5258583983969117, joint3: 2.1025457108917736}
    # start on the reference (issue 6): the arm moves with the IK's first joint-velocity reference
    # (the DLS inverse at q0 times the circle's start velocity); from rest the NAC's start transient
    # costs it tens of seconds of learning
    robot.initial_velocities: {joint1: 0.79576011, joint2: 0.31299958, joint3: -0.06013496}
    physics.time_step_s: 0.001
    plant.mass_scale: 1.3
    plant.payload_kg: 1.0
    plant.payload_link: ee_link
    plant.viscous_friction_n_m_s: 0.5
    plant.coulomb_friction_n_m: 1.0
nd_trajectory:
  ros__parameters:
    source: dnn
    frame_id: base_link
    oscillator.omega_rad_s: 6.283185307179586
    feedback.enabled: true
    feedback.hidden: [10]
    tasks: [ee]
    task.ee.curve: circle
    task.ee.center: [1.45, 0.0]
    task.ee.diameter: 0.5
    task.ee.direction: ccw
    task.ee.hidden: [10]
    output.ee.coordinates: [x, y]
nd_ik:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    base_frame: base_link
    tasks: [ee]
    task.ee.kind: frame
    task.ee.frame: ee_link
    task.ee.rows: [x, y]
    solver: clik
    clik.gain_per_s: [20.0]
    inverse.kind: mzn
    inverse.mzn.gamma: 10.0            # 1/s; the thesis's 2.1 with lambda 0.01 is too stiff for a 1 ms RK4 step
    inverse.mzn.damping: 0.05          # lambda
nd_control:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    controller.type: nac
    computed_torque.kp: [100.0]        # for the computed-torque comparison (critically damped at 10 rad/s)
    computed_torque.kd: [20.0]
    pd.kp: [250.0]                     # PD with the NAC's K_v and Lambda: K_p = K_v Lambda, K_d = K_v
    pd.kd: [50.0]
    nac.kv: [50.0]
    nac.lambda: [5.0]
    nac.f: 300.0                       # output-layer rate: 200 gave 8.95e-4 rad, 300 7.77e-4 (0 clamps), 500 7.50e-4 (104 clamped ticks)
    nac.g: 50.0
    nac.kappa: 0.01
    nac.kz: 0.01
    nac.zb: 10.0
    nac.hidden: 10
    nac.integrator: heun
