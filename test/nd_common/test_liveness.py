import os
import signal
import subprocess
import sys
import time

from nd_common.liveness import Heartbeat, describe_process_state, heartbeat_age_s


def test_a_heartbeat_file_ages_until_touched(tmp_path):
    path = tmp_path / "logs" / "node.heartbeat"
    beat = Heartbeat(path, period_s=10.0)
    assert heartbeat_age_s(path) is None  # before the first beat: not judged
    beat.beat()
    os.utime(path, (time.time() - 5.0, time.time() - 5.0))
    beat.beat()  # rate-limited: not touched again within period_s
    assert heartbeat_age_s(path) > 4.0
    beat.touch()
    assert heartbeat_age_s(path) < 1.0


def test_a_stopped_process_is_named_as_such():
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        os.kill(child.pid, signal.SIGSTOP)
        deadline = time.monotonic() + 5.0
        while describe_process_state(child.pid) != "stopped (SIGSTOP?)" and time.monotonic() < deadline:
            time.sleep(0.01)
        assert describe_process_state(child.pid) == "stopped (SIGSTOP?)"
    finally:
        child.kill()
        child.wait()
    assert describe_process_state(child.pid) == "gone"
