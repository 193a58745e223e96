"""The robots: URDF descriptions (three-link arm, Atlas and its generator), the Pinocchio RobotModel,
model perturbation in memory. ROS-free; nd_sim_bridge, nd_ik and nd_control build on it."""
