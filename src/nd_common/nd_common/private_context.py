"""Leaving the graph from an rclpy context of one's own (a tool's or a test's node beside rclpy's default
context): only a destroyed context takes its DDS participant, with every publisher it had, out of the
graph; a context that is merely shut down stays in it."""

from __future__ import annotations

from typing import Any


def close_private_node(context: Any, node: Any, executor: Any) -> None:
    """Shut down ``executor`` and destroy ``node``, then (even if that fails) shut down and destroy
    ``context``, the node's own rclpy context (rclpy objects; this module imports no ROS)."""
    try:
        executor.shutdown()
        node.destroy_node()
    finally:
        context.try_shutdown()  # what rclpy.try_shutdown(context=context) does
        context.destroy()
