# PROPOSAL from the IK work (branch feat/ik): the boundary-grazing circle variants (M-ZNN vs pinv vs
# static DLS): CLIK (eq. 2.9) on a circle whose far part lies beyond the reach a1 + a2 + a3 = 2.4 m.
# One scenario per ik.inverse value. Design and measured results: src/nd_ik/README.md.
proposal:
  scenario: three_link_graze_{mzn,pinv,dls,variable_dls}
  robot.urdf: nd_sim_bridge/robots/three_link/three_link.urdf
  sim.rate_hz: 1000
  sim.duration_s: 10.0
  sim.initial_positions_rad: [0.6294807150944388, -1.4564850371093856, 0.8270043220149468]  # EE at (1.95, 0), last link along +x
  trajectory.source: analytic
  trajectory.frame_id: base_link
  trajectory.task: ee
  trajectory.curve: circle
  trajectory.center_m: [2.2, 0.0]         # far point 2.45 m: 5 cm beyond reach; inner point 1.95 m
  trajectory.diameter_m: 0.5
  trajectory.direction: ccw
  trajectory.phase_offset_rad: 3.141592653589793   # start at the inner point, well inside the workspace
  trajectory.omega_rad_s: 6.283185307179586
  ik.mode: clik
  ik.task_rows: [x, y]
  ik.gain_per_s: 20.0
  ik.rate_hz: 1000
  ik.inverse: mzn                          # or pinv | dls | variable_dls
  ik.mzn.gamma: 10.0
  ik.mzn.damping: 0.05                     # lambda; 0.07 halves the velocity overshoot (README)
  ik.mzn.p: 3
  ik.mzn.zeta: 4.0
  ik.dls.damping: 0.05
  ik.variable_dls.max_damping: 0.05
  ik.variable_dls.epsilon: 0.1
  control.type: computed_torque
  control.kp: 2500.0
  control.kd: 100.0
  # expected (README): pinv max |qdot| 2877 rad/s; M-ZNN 7.56 rad/s = 1.50 x the exact 5.03 rad/s of the
  # reachable part; RMS task error on the reachable part (>= 10 cm inside the reach) 0.73 mm
