"""PyBullet simulation bridge (Gazebo's role): lock-step or realtime stepping, /clock,
/joint_states, effort commands; the project's robot descriptions."""
