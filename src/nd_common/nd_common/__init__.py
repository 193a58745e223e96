"""Shared ROS 2 plumbing for the nd_* nodes: QoS, parameter schemas, stamps, lock-step joins, node runtime."""
