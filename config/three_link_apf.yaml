# Thesis ch. 5: the same circle, via points, start and controller as three_link_linear, with the
# superquadric APF planner between via points; repulsive potentials sit at the singular
# configurations found by the singularity map ((q2, q3) in {0, pi}^2, q1 free), and the via-point IK
# descends the same potential in its null space (src/nd_ik/README.md: design and ablation).
nd_run:
  ros__parameters:
    description: "ch. 5: via-point IK + superquadric APF joint planner + computed torque"
    nodes: [nd_sim_bridge, nd_trajectory, nd_ik, nd_control]
    duration_s: 50.0
nd_sim_bridge:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    robot.fixed_base: true
    # start configuration to full precision: the baseline's failure depends on it (src/nd_ik/README.md)
    robot.initial_positions: {joint1: -0.11698731249486194, joint2: -0.5258583983969117, joint3: 2.1025457108917736}
    physics.time_step_s: 0.001
    physics.gravity_m_s2: [0.0, 0.0, -9.81]
nd_trajectory:
  ros__parameters:
    # the analytic circle (the chapter-5 via points must lie exactly on it); `-p nd_trajectory.source:=dnn`
    # switches to the DNN circle (ch. 4), which moves the baseline's failure event
    source: analytic
    frame_id: base_link
    oscillator.omega_rad_s: 6.283185307179586
    feedback.enabled: true
    tasks: [ee]
    task.ee.curve: circle
    task.ee.center: [1.45, 0.0]        # inner point (1.2, 0): r = a1 + a2 - a3, where the arm (0, 0, pi) is singular
    task.ee.diameter: 0.5
    task.ee.direction: ccw             # x = 1.45 + 0.25 cos(2 pi t), y = 0.25 sin(2 pi t)
    output.ee.coordinates: [x, y]
    via.per_cycle: 20                  # via point k at t = k / 20 s, announced when via point k-1 is reached
nd_ik:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    base_frame: base_link
    tasks: [ee]
    task.ee.kind: frame
    task.ee.frame: ee_link
    task.ee.rows: [x, y]               # the redundant 2 x 3 task: singular only with all links collinear
    solver: via_points
    # chapter 5's planners interpolate linearly between via points (APF: between path points), so the
    # joint reference steps in velocity by design; the limiter only counts (metrics "limits"), the
    # approach still brings the arm to the first via point within the limits
    limits.enforce: false
    via.method: apf
    via.ik: aware
nd_control:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    controller.type: computed_torque
    computed_torque.kp: [2500.0]       # 1/s^2: critically damped at 50 rad/s
    computed_torque.kd: [100.0]        # 1/s
