"""A stop signal ends a node process between callbacks (nd_common.node.run_nodes)."""

import json
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.ros

# A node whose first timer callback signals its own process in the middle of the callback, then
# publishes: the callback must run to its end and the publish must be counted.
NODE_SCRIPT = textwrap.dedent("""
    import os, signal, sys
    from std_msgs.msg import String
    from nd_common.node import NdNode, run_nodes

    SIGNAL = getattr(signal, sys.argv[1])

    class SelfStopping(NdNode):
        def __init__(self):
            super().__init__("nd_test_self_stopping")
            self.pub = self.counted_publisher(String, "/nd_test/self_stopping")
            self.callback_completed = False
            self.timer = self.create_timer(0.05, self.tick)

        def tick(self):
            self.timer.cancel()
            os.kill(os.getpid(), SIGNAL)
            total = sum(range(100_000))  # bytecodes after the signal, where KeyboardInterrupt used to land
            self.pub.publish(String(data=str(total)))
            self.callback_completed = True

        def statistics(self):
            return {"callback_completed": self.callback_completed}

    sys.exit(run_nodes([SelfStopping], [sys.argv[0], "--ros-args", "-p", f"stats_path:={sys.argv[2]}"]))
""")


@pytest.mark.parametrize("signal_name", ["SIGINT", "SIGTERM"])
def test_a_stop_signal_in_a_callback_lets_it_finish_and_count_its_publish(tmp_path, signal_name):
    stats_path = tmp_path / "stats.json"
    result = subprocess.run([sys.executable, "-c", NODE_SCRIPT, signal_name, str(stats_path)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    stats = json.loads(stats_path.read_text())
    assert stats["callback_completed"] is True
    assert stats["published"]["/nd_test/self_stopping"] == 1
