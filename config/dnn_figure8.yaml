# Thesis ch. 4.3.2: the figure-eight x = 0.5 cos(theta), y = -0.5 sin(2 theta) on the cycle phase.
# The thesis's 0.8 rad/s RNN against 0.5/1 rad/s targets cannot both hold: the period is the
# oscillator's (here pi rad/s, one figure-eight per 2 s). Thesis network sizes: shaping 15 hidden,
# feedback 15 + 8 hidden; the feedback net reads position and velocity and ends in the relay's own
# f*, which keeps the switch at the crossing sharp (see src/nd_trajectory/README.md).
nd_run:
  ros__parameters:
    description: "DNN figure-eight: shaping FFNN (15 hidden) + feedback FFNN (15+8 hidden)"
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
    feedback.hidden: [15, 8]
    feedback.activation: "tanh,logsig"
    tasks: [ee]
    task.ee.curve: figure_eight
    task.ee.center: [0.0, 0.0]
    task.ee.amplitude: [0.5, 0.5]
    task.ee.hidden: [15]
    output.ee.coordinates: [x, y]
