"""bench/stress_tests.py stopped by SIGTERM (the way a CI timeout or a user's `kill` stops it) leaves nothing
running: not its CPU burners, not the suite, not the processes the suite's tests wait for."""

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from nd_common.liveness import child_argvs
from nd_common.testing import inner_session, process_alive, scaled, survivors, wait_for_pid

ROOT = Path(__file__).resolve().parents[2]
INNER_TEST = textwrap.dedent("""
    import subprocess, sys

    import pytest

    @pytest.mark.ros
    def test_waits_for_a_child():
        code = "import os, sys, time; open(sys.argv[1], 'w').write(str(os.getpid())); time.sleep(120)"
        subprocess.run([sys.executable, "-c", code, {pid_file!r}], check=True)
""")


def test_a_sigtermed_stress_run_stops_its_burners_and_its_suite(tmp_path):
    inner, pid_file = inner_session(tmp_path, INNER_TEST)
    stress = subprocess.Popen([sys.executable, str(ROOT / "bench" / "stress_tests.py"), "--rounds", "1",
                               "--burners", "2", "--out", str(tmp_path / "out"), "--", "-p", "no:cacheprovider",
                               str(inner)], cwd=inner, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    child = wait_for_pid(pid_file, 60)
    spawned = [*child_argvs(stress.pid), child] if child is not None else []
    try:
        assert child is not None, "the inner test never started its child"
        assert len(spawned) == 4, spawned  # two burners, the suite, the test's child
        stress.send_signal(signal.SIGTERM)
        stress.communicate(timeout=scaled(60))
        assert not survivors(spawned, 10), "a process outlived the SIGTERMed stress run"
    finally:
        for pid in [stress.pid, *spawned]:
            if process_alive(pid):
                os.kill(pid, signal.SIGKILL)
