"""PyBullet simulation bridge (Gazebo's role): lock-step or realtime stepping, /clock,
/joint_states, effort commands (the robot descriptions are nd_model's)."""
