"""The test harness itself (nd_common.testing)."""

import pytest
from sensor_msgs.msg import JointState

from nd_common.qos import DATA_QOS
from nd_common.testing import RosHarness

pytestmark = pytest.mark.ros


def test_a_closed_harness_leaves_no_publisher_in_the_graph():
    """A harness of an earlier test must not stay in the session's graph: the bridge of a later test
    would count its command publisher as a second graph's (two publishers named nd_test_harness)."""
    closed = RosHarness()
    closed.node.create_publisher(JointState, "/nd_test/closed", DATA_QOS)
    closed.spin_for(0.3)
    closed.close()
    live = RosHarness()
    live.node.create_publisher(JointState, "/nd_test/live", DATA_QOS)
    observer = RosHarness()
    try:
        # discovery of the participants in this process is done once the live publisher is seen
        assert observer.spin_until(lambda: observer.node.count_publishers("/nd_test/live") == 1, 10)
        observer.spin_for(0.5)
        assert observer.node.count_publishers("/nd_test/closed") == 0
    finally:
        observer.close()
        live.close()
