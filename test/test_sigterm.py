"""A test session stopped by SIGTERM (a stress run stopped, a CI timeout) leaves no child process behind:
the suite's conftest turns SIGTERM into a KeyboardInterrupt, so ``subprocess.run`` kills the child it
waits for (as it does for an ``nd run``)."""

import os
import signal
import subprocess
import sys
import textwrap

from nd_common.testing import inner_session, process_alive, scaled, survivors, wait_for_pid

INNER_TEST = textwrap.dedent("""
    import subprocess, sys

    def test_waits_for_a_child(tmp_path):
        code = "import os, sys, time; open(sys.argv[1], 'w').write(str(os.getpid())); time.sleep(120)"
        subprocess.run([sys.executable, "-c", code, {pid_file!r}], check=True)
""")


def test_a_sigtermed_session_leaves_no_child_running(tmp_path):
    inner, pid_file = inner_session(tmp_path, INNER_TEST)
    session = subprocess.Popen([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly",
                                str(inner)], cwd=inner, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    child = wait_for_pid(pid_file, 60)
    assert child is not None, "the inner test never started its child"
    session.send_signal(signal.SIGTERM)
    session.communicate(timeout=scaled(30))
    try:
        assert not survivors([child], 10), "the child outlived the SIGTERMed session"
    finally:
        if process_alive(child):
            os.kill(child, signal.SIGKILL)
