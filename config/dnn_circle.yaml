# Thesis ch. 4.3.1: a DNN with intelligent feedback draws a circle of diameter 0.5 m at pi rad/s.
# The trajectory node runs alone: the bridge only publishes /clock (no robot) and steps in
# lock-step with the reference (figs. 4.5-4.7 come from the recording).
nd_run:
  ros__parameters:
    description: "DNN circle (d 0.5 m, pi rad/s): oscillator + shaping FFNN (3 hidden) + feedback FFNN (10 hidden)"
    nodes: [nd_sim_bridge, nd_trajectory]
    duration_s: 20.0
nd_sim_bridge:
  ros__parameters:
    robot.urdf: ""
    lockstep.answer_topic: /nd_trajectory/reference
    lockstep.answer_type: trajectory_msgs/MultiDOFJointTrajectory
nd_trajectory:
  ros__parameters:
    source: dnn
    frame_id: base_link
    oscillator.omega_rad_s: 3.141592653589793
    feedback.enabled: true
    feedback.hidden: [10]
    tasks: [ee]
    task.ee.curve: circle
    task.ee.center: [0.0, 0.0]
    task.ee.diameter: 0.5
    task.ee.hidden: [3]
    output.ee.coordinates: [x, y]
