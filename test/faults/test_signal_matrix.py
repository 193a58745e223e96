"""Fault matrix, signals: SIGKILL, SIGTERM and SIGSTOP (frozen, not dead) of each node and of the
recorder, at a seeded random tick, lock-step and realtime. Every row: the run ends within a bound,
non-zero, with a message naming the process; no process outlives the run; the bag is readable and,
in lock-step, holds every /joint_states tick up to the fault (and, when the recorder was not the one
hit, every message each node published; realtime has no backpressure, so a recorder starved of CPU
may miss messages there: those rows check that the bag is readable from the first tick).

`make test` runs a representative subset (QUICK); `make faults` (ND_FAULT_MATRIX=full) runs all 30
rows plus the rows that check the bridge's own lock-step diagnosis with the liveness check off.
The runs of a module go three at a time, each on a ROS domain of its own.
"""

from __future__ import annotations

import os
import random
import signal
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import pytest
from faultlib import (
    FAST_DETECTION,
    FaultRun,
    assert_bag_readable_up_to_the_fault,
    assert_ended_naming,
    assert_recorded_what_was_published,
    report,
)

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PROCESSES = ("nd_sim_bridge", "nd_trajectory", "nd_ik", "nd_control", "nd_recorder")
SIGNALS = ("SIGKILL", "SIGTERM", "SIGSTOP")
MODES = ("lockstep", "realtime")
FULL = os.environ.get("ND_FAULT_MATRIX") == "full"
PARALLEL_RUNS = 3


@dataclass(frozen=True)
class Row:
    mode: str
    process: str
    signal: str
    liveness: bool = True  # False: the orchestrator's heartbeat check is off; the bridge must name the node

    @property
    def id(self) -> str:
        return f"{self.mode}-{self.process}-{self.signal}{'' if self.liveness else '-bridge_diagnosis'}"


ROWS = [Row(m, p, s) for m in MODES for p in PROCESSES for s in SIGNALS] + [
    Row("lockstep", "nd_control", "SIGSTOP", liveness=False),
    Row("lockstep", "nd_recorder", "SIGSTOP", liveness=False),
]
QUICK = {Row("lockstep", "nd_ik", "SIGSTOP"), Row("realtime", "nd_control", "SIGSTOP"),
         Row("lockstep", "nd_recorder", "SIGKILL"), Row("realtime", "nd_sim_bridge", "SIGTERM"),
         Row("lockstep", "nd_control", "SIGSTOP", liveness=False)}


@dataclass
class Outcome:
    run: FaultRun
    fault_tick: int


def fault_tick(row: Row) -> int:
    """A seeded random tick early in the run (a string seed is hashed with SHA-512: reproducible)."""
    low, high = (50, 400) if row.mode == "lockstep" else (300, 1200)
    return random.Random(row.id).randint(low, high)


def execute(row: Row, tmp_path_factory) -> Outcome:
    overrides = list(FAST_DETECTION)
    if not row.liveness:
        overrides += ["-p", "nd_run.liveness_timeout_s:=0"]
    duration = "2.0" if row.mode == "lockstep" else "6.0"  # realtime: the graph starts its commands late
    run = FaultRun(tmp_path_factory.mktemp(row.id) / "run", "--duration", duration, "--mode", row.mode, *overrides)
    try:
        tick = run.wait_for_ticks(fault_tick(row), min_accepted=50 if row.mode == "realtime" else 0)
        run.signal(row.process, getattr(signal, row.signal))
    finally:
        run.finish()
    return Outcome(run, tick)


@pytest.fixture(scope="module")
def outcomes(request, tmp_path_factory):
    """Runs the selected rows of this module, PARALLEL_RUNS at a time."""
    selected = [item.callspec.params["row"] for item in request.session.items
                if item.module is request.module and hasattr(item, "callspec") and "row" in item.callspec.params]
    selected = [r for r in selected if FULL or r in QUICK]
    with ThreadPoolExecutor(PARALLEL_RUNS) as pool:
        futures = {row: pool.submit(execute, row, tmp_path_factory) for row in selected}
    return {row: future for row, future in futures.items()}


@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_a_signalled_process_stops_the_run_naming_it(row, outcomes):
    if not FULL and row not in QUICK:
        pytest.skip("full fault matrix: make faults")
    outcome = outcomes[row].result()
    run = outcome.run
    report(row.id, run, fault_tick=outcome.fault_tick)
    if row.signal == "SIGKILL":
        phrases = ["killed by SIGKILL"]
    elif row.signal == "SIGTERM":
        phrases = ["stopped the run"]
    elif row.liveness:
        phrases = ["is not responding", "stopped (SIGSTOP?)"]
    elif row.process == "nd_recorder":
        phrases = ["lock-step timeout", "the recorder's progress"]
    else:
        phrases = ["lock-step timeout", "an answer on /joint_commands from"]
    assert_ended_naming(run, row.process, *phrases)
    lockstep = row.mode == "lockstep"
    assert_bag_readable_up_to_the_fault(run, outcome.fault_tick, contiguous=lockstep)
    finished = run.metrics()["recording"]["finished_cleanly"]
    if row.process != "nd_recorder":
        if lockstep:
            assert_recorded_what_was_published(run)
        assert finished
    elif row.signal == "SIGKILL":
        assert not finished
    else:  # SIGTERM finalises the bag; a frozen recorder is continued, then stopped, and finalises it too
        assert finished
