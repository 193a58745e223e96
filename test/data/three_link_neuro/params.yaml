"nd_run":
  "ros__parameters":
    "description": "ch. 7: DNN circle -> M-ZNN CLIK -> neuro-adaptive control"
    "nodes":
    - "nd_sim_bridge"
    - "nd_trajectory"
    - "nd_ik"
    - "nd_control"
    "duration_s": 50.0
    "compression": "zstd"
"nd_ik":
  "ros__parameters":
    "robot.urdf": "three_link/three_link.urdf"
    "base_frame": "base_link"
    "tasks":
    - "ee"
    "task.ee.kind": "frame"
    "task.ee.frame": "ee_link"
    "task.ee.rows":
    - "x"
    - "y"
    "solver": "clik"
    "clik.gain_per_s":
    - 20.0
    "inverse.kind": "mzn"
    "inverse.mzn.gamma": 10.0
    "inverse.mzn.damping": 0.05
    "mode": "lockstep"
    "use_sim_time": true
"nd_trajectory":
  "ros__parameters":
    "source": "dnn"
    "frame_id": "base_link"
    "oscillator.omega_rad_s": 6.283185307179586
    "feedback.enabled": true
    "feedback.hidden":
    - 10
    "tasks":
    - "ee"
    "task.ee.curve": "circle"
    "task.ee.center":
    - 1.45
    - 0.0
    "task.ee.diameter": 0.5
    "task.ee.direction": "ccw"
    "task.ee.hidden":
    - 10
    "output.ee.coordinates":
    - "x"
    - "y"
    "mode": "lockstep"
    "use_sim_time": true
"nd_control":
  "ros__parameters":
    "robot.urdf": "three_link/three_link.urdf"
    "controller.type": "nac"
    "nac.kv":
    - 50.0
    "nac.lambda":
    - 5.0
    "nac.f": 200.0
    "nac.g": 50.0
    "nac.kappa": 0.01
    "nac.kz": 0.01
    "nac.zb": 10.0
    "nac.hidden": 10
    "nac.integrator": "heun"
    "mode": "lockstep"
    "use_sim_time": true
"nd_sim_bridge":
  "ros__parameters":
    "robot.urdf": "three_link/three_link.urdf"
    "robot.fixed_base": true
    "robot.initial_joint_names":
    - "joint1"
    - "joint2"
    - "joint3"
    "robot.initial_positions":
    - -0.11698731249486194
    - -0.5258583983969117
    - 2.1025457108917736
    "physics.time_step_s": 0.001
    "mode": "lockstep"
    "run.duration_s": 0.4
    "run.gui": false
    "lockstep.wait_for_recorder": true
    "lockstep.recorder_window_steps": 4
