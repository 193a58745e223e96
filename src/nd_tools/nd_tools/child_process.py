"""The orchestrator's child processes: started so that they die with it, stopped even when frozen.

Each child runs in its own session (a terminal's Ctrl-C reaches only the orchestrator) and asks
the kernel for SIGTERM when its parent dies (``prctl(PR_SET_PDEATHSIG)``, Linux): an orchestrator
killed with SIGKILL leaves no node behind, and the recorder still finalises its bag on SIGTERM. The
child does it itself at start (``nd_common.liveness.die_with_parent``, from PARENT_PID_VAR): a ``preexec_fn`` is not safe
in an orchestrator that already runs DDS threads (a split graph's peer watch).
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
from pathlib import Path

from nd_common.liveness import PARENT_PID_VAR


def describe_exit(code: int) -> str:
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


class ManagedProcess:
    """A child process with its log file; stopped politely, then firmly (a stopped one is continued
    first, so that it can act on the signal)."""

    def __init__(self, name: str, argv: list[str], log_path: Path, env: dict[str, str]) -> None:
        self.name = name
        self.log_path = log_path
        self._log = open(log_path, "wb")  # noqa: SIM115 - closed in stop()
        self.process = subprocess.Popen(argv, stdout=self._log, stderr=subprocess.STDOUT,
                                        env={**env, PARENT_PID_VAR: str(os.getpid())}, start_new_session=True)

    @property
    def pid(self) -> int:
        return self.process.pid

    def poll(self) -> int | None:
        return self.process.poll()

    def resume(self) -> None:
        """SIGCONT: a frozen (SIGSTOPped) process runs again."""
        if self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                self.process.send_signal(signal.SIGCONT)

    def stop(self, grace_s: float) -> int:
        for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
            if self.process.poll() is not None:
                break
            try:
                self.process.send_signal(signal.SIGCONT)  # a frozen (SIGSTOPped) process acts on nothing else
                self.process.send_signal(sig)
            except ProcessLookupError:
                break
            try:
                self.process.wait(timeout=wait_s)
            except subprocess.TimeoutExpired:
                continue
        code = self.process.wait()
        self._log.close()
        return code

    def tail(self, lines: int = 8) -> str:
        try:
            text = self.log_path.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join(text[-lines:])
