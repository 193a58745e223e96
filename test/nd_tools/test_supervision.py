"""The orchestrator's verdicts on its children, without starting them (ROS-free)."""

import json
import os
import time

from nd_common.liveness import Heartbeat
from nd_tools.orchestrator import Orchestrator, RunOptions


class FakeProcess:
    def __init__(self, name, pid, code=None):
        self.name, self.pid, self.code = name, pid, code
        self.log_path = "log"

    def poll(self):
        return self.code

    def tail(self):
        return ""


def orchestrator(tmp_path, *overrides):
    run = Orchestrator(RunOptions("three_link_linear", duration_s=2.0, output_dir=tmp_path / "run",
                                  overrides=list(overrides)))
    run.logs_dir.mkdir(parents=True)
    return run


def test_a_bridge_that_exits_0_before_the_duration_did_not_complete_the_run(tmp_path):
    run = orchestrator(tmp_path)
    (run.logs_dir / "nd_sim_bridge.stats.json").write_text(json.dumps({"sim_time_s": 0.4}))
    assert run._bridge_ended_early() == "at t = 0.400 s of 2 s"
    (run.logs_dir / "nd_sim_bridge.stats.json").write_text(json.dumps({"sim_time_s": 2.0}))
    assert run._bridge_ended_early() is None


def test_the_process_silent_longest_is_named_and_a_stopping_one_gets_its_shutdown_time(tmp_path):
    run = orchestrator(tmp_path, "nd_run.liveness_timeout_s:=1.0", "nd_run.node_shutdown_timeout_s:=5.0")
    run.processes = [FakeProcess("nd_recorder", os.getpid()), FakeProcess("nd_ik", os.getpid())]
    now = time.time()
    for node, age_s in (("nd_recorder", 2.0), ("nd_ik", 3.0)):
        path = run._heartbeat_path(node)
        Heartbeat(path, 1.0).touch()
        os.utime(path, (now - age_s, now - age_s))
    message = run._frozen()
    assert message.startswith("node nd_ik is not responding: no heartbeat for 3.0 s") and "nd_recorder silent" in message
    for node in ("nd_recorder", "nd_ik"):  # both shutting down: allowed liveness + shutdown time
        path = run._heartbeat_path(node)
        Heartbeat(path, 1.0).stopping()
        os.utime(path, (now - 3.0, now - 3.0))
    assert run._frozen() is None
    assert run._stopped_early() == "node nd_recorder stopped before the end of the run (it was shutting down already)"
