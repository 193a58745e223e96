"""bench/stress_tests.py stopped by SIGTERM (the way a CI timeout or a user's `kill` stops it) leaves nothing
running: not its CPU burners, not the suite, not the processes the suite's tests wait for."""

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from nd_common.testing import process_alive, scaled

ROOT = Path(__file__).resolve().parents[2]
INNER_TEST = textwrap.dedent("""
    import subprocess, sys

    import pytest

    @pytest.mark.ros
    def test_waits_for_a_child():
        code = "import os, sys, time; open(sys.argv[1], 'w').write(str(os.getpid())); time.sleep(120)"
        subprocess.run([sys.executable, "-c", code, {pid_file!r}], check=True)
""")
INNER_CONFTEST = "from nd_common.testing import interrupt_on_sigterm\n\n\ndef pytest_configure(config):\n" \
                 "    interrupt_on_sigterm()\n"


def children(pid: int) -> list[int]:
    return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


def test_a_sigtermed_stress_run_stops_its_burners_and_its_suite(tmp_path):
    pid_file = tmp_path / "child.pid"
    inner = tmp_path / "inner"
    inner.mkdir()
    (inner / "test_inner.py").write_text(INNER_TEST.format(pid_file=str(pid_file)))
    (inner / "conftest.py").write_text(INNER_CONFTEST)
    stress = subprocess.Popen([sys.executable, str(ROOT / "bench" / "stress_tests.py"), "--rounds", "1",
                               "--burners", "2", "--out", str(tmp_path / "out"), "--", "-p", "no:cacheprovider",
                               str(inner)], cwd=inner, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + scaled(60)
    while not (pid_file.exists() and pid_file.read_text()) and time.monotonic() < deadline:
        time.sleep(0.1)
    spawned = [*children(stress.pid), int(pid_file.read_text())] if pid_file.exists() else []
    try:
        assert pid_file.exists(), "the inner test never started its child"
        assert len(spawned) == 4, spawned  # two burners, the suite, the test's child
        stress.send_signal(signal.SIGTERM)
        stress.communicate(timeout=scaled(60))
        deadline = time.monotonic() + scaled(10)
        while any(process_alive(pid) for pid in spawned) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [pid for pid in spawned if process_alive(pid)], "a process outlived the SIGTERMed stress run"
    finally:
        for pid in [stress.pid, *spawned]:
            if process_alive(pid):
                os.kill(pid, signal.SIGKILL)
