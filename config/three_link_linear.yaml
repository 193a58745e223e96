# PROPOSAL from the IK work (branch feat/ik), not yet a ROS 2 parameter file: the chapter-5
# baseline scenario's numbers, for the lead to fold into the real per-node parameters.
# Design and measured results: src/nd_ik/README.md ("Scenario design"). Units: m, s, rad, N m.
proposal:
  scenario: three_link_linear
  robot.urdf: nd_sim_bridge/robots/three_link/three_link.urdf
  sim.rate_hz: 1000
  sim.duration_s: 50.0
  # start configuration, to full precision: the baseline's failure depends on it (README); reset the
  # planner with exactly these values (the lock-step state 0), not with a settled measurement
  sim.initial_positions_rad: [-0.11698731249486194, -0.5258583983969117, 2.1025457108917736]
  trajectory.source: analytic            # via points must be the exact circle (a DNN circle moves the event)
  trajectory.frame_id: base_link
  trajectory.task: ee                    # coordinates [x, y]
  trajectory.curve: circle
  trajectory.center_m: [1.45, 0.0]       # inner point (1.2, 0) lies on r = a1 + a2 - a3: singular arm (0, 0, pi)
  trajectory.diameter_m: 0.5
  trajectory.direction: ccw              # x = 1.45 + 0.25 cos(omega t), y = 0.25 sin(omega t); starts at (1.7, 0)
  trajectory.phase_offset_rad: 0.0
  trajectory.omega_rad_s: 6.283185307179586
  trajectory.via_per_cycle: 20           # via point k at t_k = k / 20 s (announced when via k-1 is reached)
  ik.mode: via_points
  ik.task_rows: [x, y]                   # FrameTask("ee", "ee_link", "base_link", ("x", "y")): redundant 2 x 3
  ik.planner: linear                     # ViaPointPlanner(robot, stack, "linear")
  ik.via_ik: pinv                        # Newton q <- q + J^+ e, full steps (singularity-unaware)
  ik.via_ik_tolerance: 1.0e-10
  ik.via_ik_max_iterations: 100
  control.type: computed_torque
  control.kp: 2500.0                     # per joint, 1/s^2 (critically damped at 50 rad/s)
  control.kd: 100.0                      # per joint, 1/s
  # expected (numpy/Pinocchio check, README): max cond(J(q_d)) 2741, max |qdot_d| 47.7 rad/s at t = 1.55 s
