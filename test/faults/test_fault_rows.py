"""Fault matrix, the other rows: the orchestrator SIGKILLed, a foreign publisher flooding the command
topics, a second graph on the run's ROS domain (a second `nd run` there, and a simulator started by
hand), the disk filling while recording, and a realtime
controller slower than the control period. The runs go three at a time, each on a ROS domain of its
own (the second graph shares its first graph's domain on purpose)."""

from __future__ import annotations

import json
import os
import random
import re
import resource
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from faultlib import (
    FAST_DETECTION,
    FaultRun,
    assert_bag_readable_up_to_the_fault,
    assert_ended_naming,
    assert_recorded_what_was_published,
    report,
    survivors,
)

from nd_common.env import DOMAIN_ID_VAR
from nd_common.params import write_params_file
from nd_tools.bag_reader import BagReader

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FLOOD_SCRIPT = Path(__file__).resolve().parent / "flood.py"
# long enough that the bridge sees who floods (the flooder's node name arrives with its discovery, and a
# loaded machine delays both that and the bridge's graph check: 3 s was too short once in CI)
FLOOD_S, FLOOD_RATE_HZ = 8.0, 10_000.0
LOCKSTEP_DURATION = ("--duration", "2.0")
RNG = random.Random("fault rows")  # the ticks at which the faults are injected


def clean_lockstep(tmp):
    run = FaultRun(tmp / "clean", *LOCKSTEP_DURATION, *FAST_DETECTION)
    run.finish()
    return run


def orchestrator_killed(tmp):
    run = FaultRun(tmp / "run", "--duration", "30", *FAST_DETECTION)
    try:
        tick = run.wait_for_ticks(RNG.randint(50, 300))
        run.signal("orchestrator", signal.SIGKILL)
    finally:
        run.finish()
    return run, tick


def flood(tmp, mode):
    # long enough for the flooder to start on a loaded machine (the bridge stops the run at once)
    run = FaultRun(tmp / "run", "--mode", mode, "--duration", "20.0", *FAST_DETECTION)
    flooder = None
    try:
        # realtime: late enough that the junk stamped 0 is older than realtime.max_command_age_s (stale)
        tick = run.wait_for_ticks(RNG.randint(50, 300) if mode == "lockstep" else RNG.randint(1000, 2000),
                                  min_accepted=50 if mode == "realtime" else 0)
        flooder = subprocess.Popen([sys.executable, str(FLOOD_SCRIPT), str(FLOOD_S), str(FLOOD_RATE_HZ)],
                                   env={**os.environ, DOMAIN_ID_VAR: str(run.domain_id)}, stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True)
        started = flooder.stdout.readline()
        assert started.strip() == "flooding", started
        run.fault_wall = time.monotonic()
    finally:
        run.finish()
        output = flooder.communicate(timeout=120)[0] if flooder is not None else ""
    sent = json.loads(output.strip().splitlines()[-1]) if output.strip() else {}
    return run, tick, sent


def second_nd_run(tmp):
    """A user starts a second `nd run` with ROS_DOMAIN_ID set to the domain of a run that is going."""
    first = FaultRun(tmp / "first", *LOCKSTEP_DURATION, *FAST_DETECTION, own_lease=True)
    second = None
    try:
        first.wait_for_ticks(RNG.randint(50, 300))
        second = FaultRun(tmp / "second", *LOCKSTEP_DURATION, *FAST_DETECTION, domain_id=first.run_domain_id())
        second.fault_wall = time.monotonic()
        second.finish()
    finally:
        first.finish()
    return first, second


def second_bridge(tmp):
    """A second simulator started by hand on the run's domain (no `nd run`, so no lease to refuse it)."""
    run = FaultRun(tmp / "run", "--duration", "30", *FAST_DETECTION)
    bridge = None
    try:
        run.wait_for_ticks(RNG.randint(50, 300))
        params = tmp / "bridge.params.yaml"
        write_params_file({"nd_sim_bridge": {"ros__parameters": {
            "robot.urdf": "three_link/three_link.urdf", "lockstep.startup_timeout_s": 20.0,
            "stats_path": str(tmp / "bridge.stats.json")}}}, params)
        bridge = subprocess.Popen([sys.executable, "-m", "nd_sim_bridge.node", "--ros-args", "--params-file", str(params)],
                                  env={**os.environ, DOMAIN_ID_VAR: str(run.domain_id)}, stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT, text=True)
        run.fault_wall = time.monotonic()
    finally:
        run.finish()
        output = bridge.communicate(timeout=120)[0] if bridge is not None else ""
    return run, bridge.returncode if bridge is not None else None, output


def disk_full(tmp):
    """The recorder may write 200 kB more than its bag holds when the fault comes (RLIMIT_FSIZE: writes
    beyond it fail with EFBIG, as on a full disk)."""
    run = FaultRun(tmp / "run", "--duration", "5.0", *FAST_DETECTION)
    try:
        tick = run.wait_for_ticks(RNG.randint(100, 400))
        mcap = next((run.run_dir / "bag").glob("*.mcap"))
        limit = mcap.stat().st_size + 200_000
        resource.prlimit(run.pids()["nd_recorder"], resource.RLIMIT_FSIZE, (limit, limit))
        run.fault_wall = time.monotonic()
    finally:
        run.finish()
    return run, tick


def slow_controller(tmp):
    """Realtime with a controller that needs 150 ms per tick (1 ms period; command timeout 100 ms). 6 s, like
    the other realtime rows: in a 2 s run the IK once answered no state at all (its inputs had not both
    matched yet), so no command ever came and no miss could be counted (misses count from the first one)."""
    run = FaultRun(tmp / "run", "--mode", "realtime", "--duration", "6.0", *FAST_DETECTION,
                   "-p", "nd_control.debug.compute_delay_s:=0.15")
    run.finish()
    return run


JOBS = {"clean_lockstep": clean_lockstep, "orchestrator_killed": orchestrator_killed,
        "flood_lockstep": lambda tmp: flood(tmp, "lockstep"), "flood_realtime": lambda tmp: flood(tmp, "realtime"),
        "second_nd_run": second_nd_run, "second_bridge": second_bridge, "disk_full": disk_full,
        "slow_controller": slow_controller}


#: The jobs each test reads (only the selected tests' jobs run).
NEEDS = {"test_the_orchestrator_killed_leaves_no_process_and_a_finished_bag": ["orchestrator_killed"],
         "test_a_foreign_flood_of_junk_commands_is_never_applied_and_stops_the_run_naming_it":
             ["clean_lockstep", "flood_lockstep", "flood_realtime"],
         "test_a_second_nd_run_on_the_domain_of_a_run_is_refused": ["second_nd_run"],
         "test_a_second_simulator_on_the_domain_stops_the_run_not_mixed": ["second_bridge"],
         "test_a_full_disk_stops_the_run_with_a_clear_error_and_a_readable_bag": ["disk_full"],
         "test_a_realtime_controller_slower_than_the_period_means_safe_state_and_counted_misses": ["slow_controller"]}


@pytest.fixture(scope="module")
def outcomes(request, tmp_path_factory):
    """Runs the jobs of this module's selected tests, three at a time."""
    wanted = {job for item in request.session.items if item.module is request.module
              for job in NEEDS.get(item.originalname, [])}
    with ThreadPoolExecutor(3) as pool:
        return {name: pool.submit(job, tmp_path_factory.mktemp(name)) for name, job in JOBS.items() if name in wanted}


def test_the_orchestrator_killed_leaves_no_process_and_a_finished_bag(outcomes):
    run, tick = outcomes["orchestrator_killed"].result()
    report("orchestrator_killed", run, fault_tick=tick, survivors=len(survivors(run, wait_s=30.0)))
    assert run.code == -signal.SIGKILL
    assert not survivors(run, wait_s=30.0), "a child outlived its orchestrator"
    # the recorder got SIGTERM from the kernel (PR_SET_PDEATHSIG) and finalised its bag
    assert BagReader(run.run_dir / "bag").info.finished_cleanly
    assert_bag_readable_up_to_the_fault(run, tick)


def joint_states_by_stamp(run: FaultRun) -> dict[int, bytes]:
    return {m.publish_time_ns: m.data for m in BagReader(run.run_dir / "bag").messages(topics=["/joint_states"])}


@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_a_foreign_flood_of_junk_commands_is_never_applied_and_stops_the_run_naming_it(outcomes, mode):
    run, tick, sent = outcomes[f"flood_{mode}"].result()
    bridge_stats = run.stats("nd_sim_bridge") or {}
    report(f"flood_{mode}", run, fault_tick=tick, flood=sent, rejected=bridge_stats.get("rejected_commands"),
           ignored=bridge_stats.get("ignored_commands"), stopped_at_tick=bridge_stats.get("ticks"))
    assert sent["total"] > 0, sent
    assert_ended_naming(run, "nd_fault_flood", "is on the command topic")
    bridge, control = run.stats("nd_sim_bridge"), run.stats("nd_control")
    # 0 applied: the bridge accepted only what the graph's controller sent; the junk it took is counted by reason
    assert bridge["accepted_commands"] <= control["published"]["/joint_commands"]
    assert bridge["rejected_commands_total"] + bridge["ignored_commands_total"] > 0, bridge
    assert set(bridge["rejected_commands"]) <= {"non_finite", "out_of_range", "wrong_length", "unknown_joint"}
    assert set(bridge["ignored_commands"]) <= {"stale_stamp", "future_stamp"}
    assert_bag_readable_up_to_the_fault(run, tick, contiguous=mode == "lockstep")
    if mode == "lockstep":  # the states up to the stop are bit-identical to a clean run's
        clean = joint_states_by_stamp(outcomes["clean_lockstep"].result())
        flooded = joint_states_by_stamp(run)
        common = sorted(set(clean) & set(flooded))
        assert len(common) > tick and all(clean[stamp] == flooded[stamp] for stamp in common)


def test_a_second_nd_run_on_the_domain_of_a_run_is_refused(outcomes):
    first, second = outcomes["second_nd_run"].result()
    report("second_nd_run_first", first)
    report("second_nd_run_second", second)
    assert second.code == 1 and "is the domain of another run" in second.output, second.output
    assert second.ended_after_s < 30.0 and not (second.run_dir / "logs").exists()  # refused before starting anything
    assert first.code == 0, first.output  # the first run never saw a second robot
    assert_recorded_what_was_published(first)


def test_a_second_simulator_on_the_domain_stops_the_run_not_mixed(outcomes):
    run, bridge_code, bridge_output = outcomes["second_bridge"].result()
    report("second_bridge", run, second_bridge_exit_code=bridge_code)
    assert_ended_naming(run, "nd_sim_bridge", "a second graph or player is running")
    # the second simulator publishes both; which of the two the bridge counts first depends on discovery
    # order (a stress round, two CPU burners beside it, saw /joint_states first)
    assert re.search(r"\d+ publishers of /(clock|joint_states) on this ROS domain", run.output), run.output
    assert bridge_code not in (None, 0), bridge_output  # the second simulator refuses too (or finds no graph)
    assert_bag_readable_up_to_the_fault(run)


def test_a_full_disk_stops_the_run_with_a_clear_error_and_a_readable_bag(outcomes):
    run, tick = outcomes["disk_full"].result()
    assert_ended_naming(run, "nd_recorder", "cannot write the bag: File too large")
    assert not run.metrics()["recording"]["finished_cleanly"]
    # a contiguous prefix of the run from tick 0: every chunk closed before the fault (the open one,
    # at most max_chunk_interval_s of wall time, is what a full disk costs)
    stamps = assert_bag_readable_up_to_the_fault(run)
    report("disk_full", run, fault_tick=tick, recovered_joint_states=len(stamps))


def test_a_realtime_controller_slower_than_the_period_means_safe_state_and_counted_misses(outcomes):
    run = outcomes["slow_controller"].result()
    bridge_stats = run.stats("nd_sim_bridge") or {}
    report("slow_controller", run, **{k: bridge_stats.get(k) for k in ("ticks", "deadline_misses", "safe_state_ticks",
                                                                       "accepted_commands", "ignored_commands")})
    assert run.code == 0, run.output  # never a crash
    metrics = run.metrics()
    assert metrics["deadline_misses"] > 0 and metrics["safe_state_ticks"] > 0, metrics
    # its commands came (accepted, or ignored when stale on arrival: never applied late)
    assert metrics["ignored_commands"] + run.stats("nd_sim_bridge")["accepted_commands"] > 0, metrics
    assert not survivors(run)
