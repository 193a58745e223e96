"""The orchestrator's children die with it (each sets PR_SET_PDEATHSIG at start), and a frozen child can
still be stopped."""

import os
import signal
import subprocess
import sys
import time

from nd_common.liveness import process_state
from nd_tools.child_process import ManagedProcess

PARENT = """
import sys, time
from pathlib import Path
from nd_tools.child_process import ManagedProcess
sleeper = "from nd_common.liveness import die_with_parent; die_with_parent(); import time; time.sleep(60)"
child = ManagedProcess("sleeper", [sys.executable, "-c", sleeper], Path(sys.argv[1]), {})
print(child.pid, flush=True)
time.sleep(60)
"""


def gone(pid: int, within_s: float) -> bool:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        if process_state(pid) in (None, "Z"):
            return True
        time.sleep(0.02)
    return False


def test_a_child_does_not_outlive_its_killed_parent(tmp_path):
    parent = subprocess.Popen([sys.executable, "-c", PARENT, str(tmp_path / "child.log")], stdout=subprocess.PIPE,
                              text=True)
    child_pid = int(parent.stdout.readline())
    assert process_state(child_pid) not in (None, "Z")
    parent.kill()
    parent.wait()
    assert gone(child_pid, 10.0), "the child outlived its SIGKILLed parent"


def test_a_frozen_child_is_continued_and_stopped(tmp_path):
    child = ManagedProcess("frozen", [sys.executable, "-c", "import time; time.sleep(60)"], tmp_path / "c.log",
                           dict(os.environ))
    os.kill(child.pid, signal.SIGSTOP)
    deadline = time.monotonic() + 5.0
    while process_state(child.pid) != "T" and time.monotonic() < deadline:
        time.sleep(0.01)
    assert process_state(child.pid) == "T"
    started = time.monotonic()
    code = child.stop(grace_s=5.0)
    # it acted on the polite signal at once (a stopped process would wait out the 5 s grace, then SIGTERM, SIGKILL)
    assert code != -signal.SIGKILL and time.monotonic() - started < 4.0, code
