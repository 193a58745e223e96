# PROPOSAL from the IK work (branch feat/ik), not yet a ROS 2 parameter file: the chapter-5 APF
# scenario = three_link_linear with the superquadric APF planner. Same circle, via points, start and
# controller. Design and measured results: src/nd_ik/README.md. Units: m, s, rad, N m.
proposal:
  scenario: three_link_apf
  robot.urdf: nd_sim_bridge/robots/three_link/three_link.urdf
  sim.rate_hz: 1000
  sim.duration_s: 50.0
  sim.initial_positions_rad: [-0.11698731249486194, -0.5258583983969117, 2.1025457108917736]
  trajectory.source: analytic
  trajectory.frame_id: base_link
  trajectory.task: ee
  trajectory.curve: circle
  trajectory.center_m: [1.45, 0.0]
  trajectory.diameter_m: 0.5
  trajectory.direction: ccw
  trajectory.phase_offset_rad: 0.0
  trajectory.omega_rad_s: 6.283185307179586
  trajectory.via_per_cycle: 20
  ik.mode: via_points
  ik.task_rows: [x, y]
  ik.planner: apf                        # ViaPointPlanner(robot, stack, "apf")
  ik.via_ik: aware                       # damped Newton inside the free space + null-space repulsion
  ik.singularities: map                  # singularity_map(robot, stack): (q2, q3) in {0, pi}^2, q1 free
  ik.apf.buffer_width_rad: 0.3           # w_i of eq. 5.4 on q2, q3 (q1: inf)
  ik.apf.gain: 1.0e-3                    # A of eq. 5.7
  ik.apf.alpha: 4.0                      # alpha of eq. 5.6-5.7
  ik.apf.beta_n: 1.0                     # beta_n of eq. 5.6
  ik.apf.kappa: 1.0                      # eq. 5.9
  ik.apf.eta: 0.5                        # q <- q - eta grad U
  ik.apf.max_step_rad: 0.02
  ik.apf.tolerance_rad: 1.0e-4           # ||q - q_f|| < eps (flow chart 5.1)
  ik.via_ik_damping: 0.01
  ik.via_ik_null_gain: 100.0
  control.type: computed_torque
  control.kp: 2500.0
  control.kd: 100.0
  # expected (README): max cond(J(q_d)) 7.5, max |qdot_d| 3.8 rad/s, every via point reached
