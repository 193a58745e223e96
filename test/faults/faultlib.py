"""Helpers of the fault matrix: an `nd run` on its own leased ROS domain, faults injected into its
processes, and the checks every row makes (bounded end, non-zero exit naming the node, no process
left behind, a readable bag holding every message up to the fault)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from nd_common.env import DOMAIN_ID_VAR, DomainLease
from nd_common.testing import process_alive
from nd_tools.bag_reader import BagReader

#: A short scenario run; tests add `--duration`, `--mode` and their overrides.
SCENARIO = "three_link_linear"
#: Short timeouts (the defaults suit a user's run, not a test): a frozen process is noticed after
#: LIVENESS_S, a lock-step answer that never comes after LOCKSTEP_TIMEOUT_S; the status file is fine-grained
#: so that a fault lands near its tick.
FAST_DETECTION = ["-p", "nd_run.liveness_timeout_s:=2.5", "-p", "nd_sim_bridge.lockstep.timeout_s:=4.0",
                  "-p", "nd_sim_bridge.run.status_period_s:=0.05", "-p", "nd_run.node_shutdown_timeout_s:=3.0"]
#: From the fault until every process of the run is gone (detected, stopped, the bag finalised).
STOP_BOUND_S = 30.0
#: From the fault to the end of `nd run` (also metrics.json and the plots, slow on a loaded machine).
END_BOUND_S = 120.0


class FaultRun:
    """`nd run` in a subprocess on a ROS domain of its own (so that runs can go in parallel)."""

    def __init__(self, run_dir: Path, *args: str, domain_id: int | None = None, own_lease: bool = False) -> None:
        """``domain_id``: run there (as a user who sets ROS_DOMAIN_ID); ``own_lease``: let `nd run` lease
        its domain as it does for a user (``domain_id`` is then read from logs/pids.json); else the
        test leases one for the run."""
        self.run_dir = run_dir
        self.lease = None if domain_id is not None or own_lease else DomainLease(label=f"fault test {run_dir.name}")
        self.domain_id = domain_id if domain_id is not None else self.lease.domain_id if self.lease else None
        env = {key: value for key, value in os.environ.items() if key != DOMAIN_ID_VAR}
        if self.domain_id is not None:
            env[DOMAIN_ID_VAR] = str(self.domain_id)
        self.process = subprocess.Popen([sys.executable, "-m", "nd_tools.cli", "run", SCENARIO, "-o", str(run_dir), "-q",
                                         *args], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                        start_new_session=True, env=env)
        self.output = ""
        self.fault_wall: float | None = None
        self.ended_after_s: float | None = None
        self.processes_gone_after_s: float | None = None

    @property
    def logs(self) -> Path:
        return self.run_dir / "logs"

    def status(self) -> dict:
        try:
            return json.loads((self.logs / "bridge_status.json").read_text())
        except (OSError, ValueError):
            return {}

    def wait_for_ticks(self, ticks: int, min_accepted: int = 0, timeout_s: float = 240.0) -> int:
        """Wait until the bridge has stepped ``ticks`` times and accepted ``min_accepted`` commands."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise AssertionError(f"the run ended before tick {ticks}:\n{self.finish()}")
            status = self.status()
            if status.get("ticks", -1) >= ticks and status.get("accepted_commands", 0) >= min_accepted:
                return status["ticks"]
            time.sleep(0.01)
        raise AssertionError(f"the run did not reach tick {ticks} within {timeout_s} s (at {self.status()})")

    def pids(self) -> dict[str, int]:
        """Child name -> PID, from the orchestrator's logs/pids.json."""
        children = json.loads((self.logs / "pids.json").read_text())["children"]
        return {name: entry["pid"] for name, entry in children.items()}

    def run_domain_id(self) -> int:
        return json.loads((self.logs / "pids.json").read_text())["ros_domain_id"]

    def signal(self, name: str, signum: int) -> None:
        pid = self.process.pid if name == "orchestrator" else self.pids()[name]
        self.fault_wall = time.monotonic()
        os.kill(pid, signum)

    def finish(self, timeout_s: float = END_BOUND_S + 120.0) -> str:
        """Wait for the end of the run, noting when its child processes were gone; returns its output
        (also in ``self.output``)."""
        deadline = time.monotonic() + timeout_s
        try:
            while True:
                try:
                    self.output, _ = self.process.communicate(timeout=0.2)
                    break
                except subprocess.TimeoutExpired:
                    if time.monotonic() > deadline:
                        raise
                self._note_processes_gone()
            self._note_processes_gone()
        finally:
            if self.process.poll() is None:
                self.process.kill()
                self.output += self.process.communicate()[0]
            if self.lease is not None:
                self.lease.release()
        if self.fault_wall is not None:
            self.ended_after_s = time.monotonic() - self.fault_wall
        return self.output

    def _note_processes_gone(self) -> None:
        if self.fault_wall is None or self.processes_gone_after_s is not None:
            return
        try:
            pids = self.pids().values()
        except (OSError, ValueError, KeyError):
            return
        if not any(process_alive(pid) for pid in pids):
            self.processes_gone_after_s = time.monotonic() - self.fault_wall

    @property
    def code(self) -> int | None:
        return self.process.returncode

    def stats(self, node: str) -> dict | None:
        try:
            return json.loads((self.logs / f"{node}.stats.json").read_text())
        except (OSError, ValueError):
            return None

    def metrics(self) -> dict:
        return json.loads((self.run_dir / "metrics.json").read_text())


def report(row: str, run: FaultRun, **extra) -> None:
    """Append the row's measured outcome to $ND_FAULT_REPORT (JSON lines; the README's reliability table)."""
    path = os.environ.get("ND_FAULT_REPORT")
    if not path:
        return
    message = run.output.split("nd run: ", 1)[-1].splitlines()[0] if "nd run: " in run.output else ""
    try:
        recording = run.metrics().get("recording", {})
    except (OSError, ValueError):
        recording = {}
    entry = {"row": row, "exit_code": run.code, "ended_after_fault_s": run.ended_after_s,
             "processes_gone_after_fault_s": run.processes_gone_after_s, "message": message,
             "bag_finished": recording.get("finished_cleanly"), "messages": recording.get("messages"),
             "lost": recording.get("lost"), "published_minus_recorded": recording.get("published_minus_recorded"),
             **extra}
    with open(path, "a") as handle:
        handle.write(json.dumps(entry) + "\n")


def survivors(run: FaultRun, wait_s: float = 10.0) -> dict[int, str]:
    """Processes of the run still alive after ``wait_s``: its recorded children, and any process whose
    command line names the run folder (the nodes' --params-file)."""
    recorded = set(run.pids().values())
    deadline = time.monotonic() + wait_s
    while True:
        alive = {}
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit():
                continue
            pid = int(entry.name)
            try:
                cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
                state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
            except (OSError, IndexError):
                continue
            if state != "Z" and (pid in recorded or str(run.run_dir) in cmdline):
                alive[pid] = cmdline
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.2)


def assert_ended_naming(run: FaultRun, node: str, *phrases: str) -> None:
    """The run ended non-zero, within the bound, with a message naming ``node`` (and ``phrases``)."""
    assert run.code not in (None, 0), f"exit code {run.code}:\n{run.output}"
    assert run.ended_after_s is not None and run.ended_after_s < END_BOUND_S, run.ended_after_s
    assert run.processes_gone_after_s is not None and run.processes_gone_after_s < STOP_BOUND_S, \
        run.processes_gone_after_s
    message = run.output.split("nd run: ", 1)[-1]
    assert f"{node}" in message, f"the message does not name {node}:\n{run.output}"
    for phrase in phrases:
        assert phrase in run.output, f"{phrase!r} not in:\n{run.output}"
    assert not survivors(run), "a process of the run outlived it"


def joint_state_stamps(bag: Path) -> Counter[int]:
    return Counter(m.publish_time_ns for m in BagReader(bag).messages(topics=["/joint_states"]))


def assert_bag_readable_up_to_the_fault(run: FaultRun, fault_tick: int | None = None, tick_ns: int = 1_000_000,
                                        contiguous: bool = True) -> list[int]:
    """`nd info` reads the bag (finished, or recovered up to its last complete chunk), and its
    /joint_states start at the first tick and (``contiguous``) hold every tick up to the fault, or
    to the last one recorded before it: nothing lost before the fault. Realtime has no backpressure:
    a recorder starved of CPU can miss states there, so realtime rows pass ``contiguous=False``.
    Returns the recorded stamps."""
    bag = run.run_dir / "bag"
    info = subprocess.run([sys.executable, "-m", "nd_tools.cli", "info", str(bag)], capture_output=True, text=True,
                          timeout=120)
    assert info.returncode == 0, info.stdout + info.stderr
    stamps = sorted(joint_state_stamps(bag))
    assert stamps, "no /joint_states in the bag"
    # the first state: tick 0 (lock-step), tick 1 (realtime publishes after its first step)
    assert stamps[0] <= tick_ns, f"the recording starts at {stamps[0]} ns"
    before = [s for s in stamps if fault_tick is None or s <= fault_tick * tick_ns]
    assert not contiguous or before == [stamps[0] + k * tick_ns for k in range(len(before))], \
        f"the recorded /joint_states have gaps before the fault (tick {fault_tick}): {len(before)} stamps up to {before[-1]}"
    return stamps


def assert_recorded_what_was_published(run: FaultRun) -> None:
    """Every node that finished writes what it published; the recorder holds all of it, none lost.
    (A SIGKILLed node writes no counts: what it published is recorded but not counted, hence <= 0.)"""
    recording = run.metrics()["recording"]
    assert recording["finished_cleanly"], recording
    missing = {t: n for t, n in recording.get("published_minus_recorded", {}).items() if n > 0}
    assert missing == {} and recording.get("lost") == 0, recording
