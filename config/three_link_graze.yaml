# Issue 5: a circle whose far part lies beyond reach (centre 2.2 m, diameter 0.5 m: the far point is
# 2.45 m, 5 cm past a1 + a2 + a3 = 2.4 m). CLIK (eq. 2.9) with the M-ZNN stays bounded at the
# boundary; `-p nd_ik.inverse.kind:=pinv` (or dls, variable_dls) gives the baselines: pinv blows up.
nd_run:
  ros__parameters:
    description: "boundary-grazing circle: M-ZNN CLIK (pinv / dls baselines by -p nd_ik.inverse.kind)"
    nodes: [nd_sim_bridge, nd_trajectory, nd_ik, nd_control]
    duration_s: 10.0
nd_sim_bridge:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    robot.fixed_base: true
    # start: the EE at (1.95, 0)
    robot.initial_positions: {joint1: 0.6294807150944388, joint2: -1.4564850371093856, joint3: 0.8270043220149468}
    physics.time_step_s: 0.001
nd_trajectory:
  ros__parameters:
    source: analytic
    frame_id: base_link
    oscillator.omega_rad_s: 6.283185307179586
    tasks: [ee]
    task.ee.curve: circle
    task.ee.center: [2.2, 0.0]
    task.ee.diameter: 0.5
    task.ee.direction: ccw
    task.ee.phase_offset_rad: 3.141592653589793   # start at the inner point (1.95, 0), well inside the workspace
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
    inverse.mzn.gamma: 10.0
    inverse.mzn.damping: 0.05
    inverse.dls.damping: 0.05
    inverse.variable_dls.max_damping: 0.05
nd_control:
  ros__parameters:
    robot.urdf: three_link/three_link.urdf
    controller.type: computed_torque
    computed_torque.kp: [2500.0]
    computed_torque.kd: [100.0]
