"""Process liveness (ROS-free): heartbeat files the nodes touch, and what a supervisor reads.

A node touches its heartbeat file from a timer of its executor and after every tick it computes,
so the file's modification time says when the process last made progress. A process that is
frozen (SIGSTOP, a deadlock, a callback that never returns) stops touching it; a node that is
merely waiting for its inputs (lock-step) keeps touching it from its timer. A node that begins its
shutdown writes STOPPING into the file: finalising a bag is progress a timer cannot show.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import time
from pathlib import Path

STOPPING = "stopping"
PR_SET_PDEATHSIG = 1  # linux/prctl.h
#: The signal a child receives when the orchestrator dies (a node finishes its shutdown on it).
PARENT_DEATH_SIGNAL = signal.SIGTERM
#: Set by the orchestrator in each child's environment: the PID the child must not outlive.
PARENT_PID_VAR = "ND_PARENT_PID"


def die_with_parent() -> None:
    """Called at the start of a node process: receive PARENT_DEATH_SIGNAL when the orchestrator named by
    PARENT_PID_VAR dies (and exit at once if it is gone already). No-op without the variable or prctl."""
    value = os.environ.get(PARENT_PID_VAR)
    if not value or not sys.platform.startswith("linux"):
        return
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(PR_SET_PDEATHSIG, int(PARENT_DEATH_SIGNAL), 0, 0, 0)
    if os.getppid() != int(value):  # the parent died before prctl took effect
        os.kill(os.getpid(), PARENT_DEATH_SIGNAL)


#: /proc/<pid>/stat state letters worth naming in a message.
PROCESS_STATES = {"T": "stopped (SIGSTOP?)", "t": "stopped by a debugger", "Z": "a zombie", "D": "in uninterruptible I/O"}


class Heartbeat:
    """Touches ``path`` at most every ``period_s`` of wall time (``beat``); no-op without a path."""

    def __init__(self, path: str | Path | None, period_s: float) -> None:
        self.path = Path(path) if path else None
        self.period_s = period_s
        self._last = -float("inf")

    def beat(self) -> None:
        """Touch the file unless that was done less than ``period_s`` ago (cheap to call every tick)."""
        if time.monotonic() - self._last >= self.period_s:
            self.touch()

    def touch(self) -> None:
        if self.path is None:
            return
        self._last = time.monotonic()
        try:
            if self.path.exists():
                os.utime(self.path)
            else:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self.path.touch()
        except OSError:
            pass  # a full disk must not stop the node; the supervisor sees a stale file


    def stopping(self) -> None:
        """Say that the process is shutting down (its timers stop; it is not frozen)."""
        if self.path is None:
            return
        with contextlib.suppress(OSError):
            self.path.write_text(STOPPING)


def is_stopping(path: Path) -> bool:
    try:
        return path.read_text().strip() == STOPPING
    except OSError:
        return False


def heartbeat_age_s(path: Path, now_s: float | None = None) -> float | None:
    """Seconds since ``path`` was last touched (wall clock), None before its first beat."""
    try:
        mtime = path.stat().st_mtime
    except OSError:
        return None
    return (time.time() if now_s is None else now_s) - mtime


def process_state(pid: int) -> str | None:
    """The state letter of ``pid`` from /proc (R, S, T, Z...), None if it is gone or not Linux."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return None


def describe_process_state(pid: int) -> str:
    state = process_state(pid)
    if state is None:
        return "gone"
    return PROCESS_STATES.get(state, f"state {state}")


def child_argvs(pid: int) -> dict[int, list[str]]:
    """The direct children of ``pid`` (Linux /proc) with their argument vectors."""
    found: dict[int, list[str]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            if int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                argv = (entry / "cmdline").read_bytes().rstrip(b"\0").split(b"\0")
                found[int(entry.name)] = [a.decode(errors="replace") for a in argv]
        except (OSError, IndexError, ValueError):
            continue
    return found
