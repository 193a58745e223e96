"""A node says it is ready (/nd/node_ready) only once each of its required inputs has a publisher, so a
realtime run never starts before the graph can hear it (nd_common.node)."""

import time

import pytest

pytestmark = pytest.mark.ros


def _spin_until(executor, condition, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        executor.spin_once(timeout_sec=0.02)
    return condition()


@pytest.fixture
def context():
    import rclpy

    context = rclpy.Context()
    rclpy.init(args=["test"], context=context)
    yield context
    rclpy.try_shutdown(context=context)


def test_ready_waits_for_a_publisher_on_every_required_input(context):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64

    from nd_common.node import NdNode

    node = NdNode("ready_probe", context=context)
    node.subscribe(Float64, "/ready_probe/required", lambda _msg: None, required=True)
    node.subscribe(Float64, "/ready_probe/optional", lambda _msg: None)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        assert not _spin_until(executor, lambda: node.announce_when_inputs_matched(time.monotonic()), 1.0)
        assert node.unmatched_inputs() == ["/ready_probe/required"] and not node.announced
        other = Node("ready_probe_source", context=context)
        other.create_publisher(Float64, "/ready_probe/required", 10)
        executor.add_node(other)
        assert _spin_until(executor, lambda: node.announce_when_inputs_matched(time.monotonic()), 10.0)
        assert node.announced and node.unmatched_inputs() == []
    finally:
        executor.shutdown()
        node.destroy_node()


def test_ready_after_the_timeout_without_a_publisher(context):
    from std_msgs.msg import Float64

    from nd_common.node import NdNode

    node = NdNode("ready_probe_timeout", context=context)
    node.subscribe(Float64, "/ready_probe/nobody", lambda _msg: None, required=True)
    timeout_s = node.node_config.ready_inputs_timeout_s
    try:
        assert not node.announce_when_inputs_matched(100.0)
        assert not node.announce_when_inputs_matched(100.0 + timeout_s - 0.1)
        assert node.announce_when_inputs_matched(100.0 + timeout_s)  # a partial graph is not stuck
        assert node.announced
    finally:
        node.destroy_node()
