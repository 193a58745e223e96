"""`nd run` as a user runs it: failures stop the graph cleanly and say what happened."""

import json
import os
import signal
import subprocess
import sys

import pytest

from nd_common.liveness import child_argvs
from nd_common.testing import process_alive, scaled

pytestmark = pytest.mark.ros


def nd_run(*args, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "nd_tools.cli", "run", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True, **kwargs)


def children(pid: int) -> dict[int, str]:
    """Child processes of ``pid`` (Linux /proc), with their command lines."""
    return {child: " ".join(argv) + " " for child, argv in child_argvs(pid).items()}


def test_a_killed_node_stops_the_run_naming_it(tmp_path, wait_for_ticks):
    run_dir = tmp_path / "run"
    process = nd_run("three_link_linear", "--duration", "60", "--no-record", "-o", str(run_dir), "-q")
    wait_for_ticks(run_dir, [process], 200)
    nodes = children(process.pid)
    ik = [pid for pid, cmd in nodes.items() if "nd_ik.node" in cmd]
    assert len(ik) == 1 and len(nodes) == 4, nodes
    os.kill(ik[0], signal.SIGKILL)
    output, _ = process.communicate(timeout=scaled(60))
    assert process.returncode != 0
    assert "node nd_ik stopped the run (killed by SIGKILL)" in output
    assert not any(process_alive(pid) for pid in nodes), "a graph process outlived the run"
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["exit_code"] == process.returncode


def test_without_a_recorder_a_realtime_run_starts_with_its_slowest_node(tmp_path):
    """``--no-record``: the bridge itself waits for every node's ready signal, so a controller that
    starts 5 s late commands the arm from the first ticks (the wall clock does not start without it:
    otherwise every tick before it would be in the safe state, and this 2 s run would end before it)."""
    run_dir = tmp_path / "run"
    process = nd_run("three_link_linear", "--mode", "realtime", "--duration", "2", "--no-record",
                     "-p", "nd_control.debug.start_delay_s:=5.0", "-o", str(run_dir), "-q")
    output, _ = process.communicate(timeout=scaled(120))
    assert process.returncode == 0, output
    stats = json.loads((run_dir / "logs" / "nd_sim_bridge.stats.json").read_text())
    assert stats["ticks"] >= 1000, stats
    assert stats["accepted_commands"] > stats["ticks"] // 2 and stats["safe_state_ticks"] < stats["ticks"] // 10, stats


def test_ctrl_c_stops_every_node_cleanly(tmp_path, wait_for_ticks):
    run_dir = tmp_path / "run"
    process = nd_run("three_link_linear", "--duration", "60", "--no-record", "-o", str(run_dir), "-q")
    wait_for_ticks(run_dir, [process], 100)
    nodes = children(process.pid)
    process.send_signal(signal.SIGINT)
    output, _ = process.communicate(timeout=scaled(60))
    assert process.returncode == 130, output
    assert not any(process_alive(pid) for pid in nodes)
    for node in ("nd_sim_bridge", "nd_trajectory", "nd_ik", "nd_control"):  # each node wrote its stats on the way out
        assert json.loads((run_dir / "logs" / f"{node}.stats.json").read_text())["exit_code"] == 0


def test_a_config_typo_fails_before_anything_starts(tmp_path):
    process = nd_run("three_link_linear", "-p", "nd_control.computed_torque.kpp:=[1.0]", "-o", str(tmp_path / "run"))
    output, _ = process.communicate(timeout=scaled(60))
    assert process.returncode == 2
    assert "nd_control.computed_torque.kpp" in output and "unknown parameter" in output
    assert not (tmp_path / "run").exists()


def test_an_unknown_scenario_lists_the_known_ones(tmp_path):
    process = nd_run("no_such_scenario", "-o", str(tmp_path / "run"))
    output, _ = process.communicate(timeout=scaled(60))
    assert process.returncode == 2 and "three_link_linear" in output
