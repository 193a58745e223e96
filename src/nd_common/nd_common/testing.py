"""Test harness for ROS 2 nodes without launch_testing (used by the project's pytest suite).

``RosHarness`` is an rclpy node in the test process, spun on demand; ``start_node`` runs a node
under test as its own process with a parameter file. Both use the process environment, which the
suite's conftest sets to loopback discovery and a leased, private ROS_DOMAIN_ID.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from nd_common.params import write_params_file
from nd_common.private_context import close_private_node

TIME_SCALE_VAR = "ND_TEST_TIME_SCALE"
MAX_TIME_SCALE = 10.0


def time_scale() -> float:
    """How much longer than on an idle machine the tests' waits may take: ND_TEST_TIME_SCALE if set,
    else the measured load (1-minute load average per CPU), at least 1 and at most MAX_TIME_SCALE."""
    forced = os.environ.get(TIME_SCALE_VAR)
    if forced:
        return max(1.0, float(forced))
    try:
        load = os.getloadavg()[0] / (os.cpu_count() or 1)
    except OSError:
        return 1.0
    return min(MAX_TIME_SCALE, max(1.0, load))


def scaled(seconds: float) -> float:
    """A test timeout for the machine as loaded now (see time_scale)."""
    return seconds * time_scale()


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, exited but not yet reaped, counts as gone)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


#: The conftest of a pytest session a test starts and then stops by SIGTERM (as the suite's own conftest does).
SIGTERM_CONFTEST = "from nd_common.testing import interrupt_on_sigterm\n\n\ndef pytest_configure(config):\n" \
                   "    interrupt_on_sigterm()\n"


def inner_session(tmp_path: Path, test_template: str) -> tuple[Path, Path]:
    """A pytest session folder under ``tmp_path`` (its test: ``test_template`` formatted with ``pid_file``, the
    path its child process writes its pid to; its conftest: ``SIGTERM_CONFTEST``): (folder, pid file)."""
    pid_file = tmp_path / "child.pid"
    inner = tmp_path / "inner"
    inner.mkdir()
    (inner / "test_inner.py").write_text(test_template.format(pid_file=str(pid_file)))
    (inner / "conftest.py").write_text(SIGTERM_CONFTEST)
    return inner, pid_file


def wait_for_pid(pid_file: Path, timeout_s: float) -> int | None:
    """The pid written to ``pid_file`` within ``timeout_s`` (scaled by the load), None if none was."""
    deadline = time.monotonic() + scaled(timeout_s)
    while True:
        text = pid_file.read_text() if pid_file.exists() else ""
        if text or time.monotonic() >= deadline:
            return int(text) if text else None
        time.sleep(0.1)


def survivors(pids: Iterable[int], timeout_s: float) -> list[int]:
    """The processes of ``pids`` still running after waiting up to ``timeout_s`` (scaled) for them to go."""
    pids = list(pids)
    deadline = time.monotonic() + scaled(timeout_s)
    while any(process_alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return [pid for pid in pids if process_alive(pid)]


def interrupt_on_sigterm() -> None:
    """Make SIGTERM end a test session as Ctrl-C does (KeyboardInterrupt): pytest tears its fixtures
    down and ``subprocess.run`` kills the ``nd run`` it waits for (whose nodes then go with it), so a
    stopped suite (a stress run, CI's timeout) leaves no graph running. Call from the main thread."""

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    signal.signal(signal.SIGTERM, interrupt)


class RosHarness:
    """An rclpy node in the test process, spun on demand (EventsExecutor, spin_once loop)."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.experimental.events_executor import EventsExecutor

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("nd_test_harness", context=self.context)
        self.executor = EventsExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate: Callable[[], object], timeout_s: float = 10.0) -> bool:
        """Spin until ``predicate()`` holds or ``timeout_s`` (scaled with the machine's load) passes."""
        deadline = time.monotonic() + scaled(timeout_s)
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return bool(predicate())

    def spin_for(self, seconds: float) -> None:
        self.spin_until(lambda: False, seconds)

    def close(self) -> None:
        """Destroy the node, its executor and its context: only a destroyed context takes the DDS
        participant, with every publisher it had, out of the graph (a shut-down one stays in it, and the
        bridge of the next test would see this harness's /joint_commands publisher as a second graph's)."""
        close_private_node(self.context, self.node, self.executor)


def start_node(module: str, params: dict[str, Any], tmp_path: Path, name: str) -> subprocess.Popen[bytes]:
    """Start ``python -m module`` with a parameter file; output goes to tmp_path/<name>.log."""
    params_path = tmp_path / f"{name}.params.yaml"
    write_params_file(params, params_path)
    log = open(tmp_path / f"{name}.log", "wb")  # noqa: SIM115
    return subprocess.Popen([sys.executable, "-m", module, "--ros-args", "--params-file", str(params_path)],
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop_process(process: subprocess.Popen[bytes], timeout_s: float = 10.0) -> int:
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            return process.wait(timeout=scaled(timeout_s))
        except subprocess.TimeoutExpired:
            process.kill()
    return process.wait()
