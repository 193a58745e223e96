"""`nd sweep`: the grid, the finished-run marker, the table; and sweeps of short runs on a LocalCluster
(interrupted and resumed) and on a separately started Dask scheduler with two workers."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nd_common.errors import ConfigError
from nd_tools.sweep import (
    MARKER,
    SweepTable,
    failure_reason,
    grid_points,
    is_finished,
    marker,
    metric_value,
    parse_grid,
    split_values,
)

# -- the grid and the bookkeeping (no ROS) -----------------------------------------------------------


def test_values_split_on_top_level_commas_only():
    assert split_values("100,200, 300") == ["100", "200", "300"]
    assert split_values("[1, 2],[3,4],'a,b'") == ["[1, 2]", "[3,4]", "'a,b'"]


def test_a_bad_grid_names_the_key():
    with pytest.raises(ConfigError, match=r"nd_control\.nac\.f"):
        parse_grid(["nd_control.nac.f:=100,,300"])
    with pytest.raises(ConfigError, match="nac_f"):
        parse_grid(["nac_f:=1,2"])  # no node
    with pytest.raises(ConfigError, match="swept twice"):
        parse_grid(["nd_control.nac.f:=1", "nd_control.nac.f:=2"])


def test_the_grid_is_the_product_and_folders_are_named_by_values():
    points = grid_points(parse_grid(["a.x:=1,2", "b.y:=p,q"]), repeats=2)
    assert len(points) == 8
    assert [p.overrides for p in points[:2]] == [["a.x:=1", "b.y:=p"]] * 2
    assert points[0].name == "a.x=1,b.y=p_r0" and points[1].name == "a.x=1,b.y=p_r1"
    assert len({p.name for p in points}) == 8
    single = grid_points(parse_grid(["n.list:=[1, 2],[3]"]))
    names = [p.name for p in single]
    assert names[0].startswith("n.list=_1_2_~") and names[1].startswith("n.list=_3_~") and "/" not in "".join(names)


def test_a_point_is_finished_only_with_its_own_marker_and_exit_code_0(tmp_path):
    point = grid_points(parse_grid(["a.x:=1"]))[0]
    expected = marker("three_link_linear", point, ["--duration", "0.3"])
    assert not is_finished(tmp_path, expected)
    (tmp_path / MARKER).write_text(json.dumps(expected))
    (tmp_path / "metrics.json").write_text(json.dumps({"exit_code": 3}))
    assert not is_finished(tmp_path, expected)
    (tmp_path / "metrics.json").write_text(json.dumps({"exit_code": 0}))
    assert is_finished(tmp_path, expected)
    other = marker("three_link_linear", point, ["--duration", "1.0"])  # same values, other run options
    assert not is_finished(tmp_path, other)


def test_metrics_are_dotted_paths_and_failures_keep_the_orchestrators_reason(tmp_path):
    metrics = {"tasks": {"ee": {"position_rms_m": 0.002}}, "real_time_factor": 0.3}
    assert metric_value(metrics, "tasks.ee.position_rms_m") == 0.002
    assert metric_value(metrics, "real_time_factor") == 0.3
    assert metric_value(metrics, "tasks.base.position_rms_m") is None
    log = ("pybullet build time\nnd run: node nd_sim_bridge stopped the run (exit code 3); log /x/logs/b.log:\n"
           "[INFO] [1.0] [nd_sim_bridge]: lock-step bridge\n[ERROR] [2.0] [nd_sim_bridge]: lock-step timeout: waited\n")
    assert failure_reason(log) == "node nd_sim_bridge stopped the run (exit code 3): lock-step timeout: waited"
    grid = parse_grid(["a.x:=1,2"])
    table = SweepTable("s", grid, ["real_time_factor"])
    ok, bad = grid_points(grid)
    table.add(ok, {"status": "ok", "exit_code": 0, "wall_s": 1.0, "metrics": metrics})
    table.add(bad, {"status": "failed", "exit_code": 3, "wall_s": 2.0, "reason": "lock-step timeout", "metrics": {}})
    table.write_csv(tmp_path / "r.csv")
    table.write_markdown(tmp_path / "r.md")
    table.plot(tmp_path / "r.png")
    rows = (tmp_path / "r.csv").read_text().splitlines()
    assert rows[1].startswith("a.x=1,1,0,ok,0,") and rows[1].split(",")[-2] == "0.3"
    assert "failed (exit 3): lock-step timeout" in (tmp_path / "r.md").read_text()
    assert (tmp_path / "r.png").stat().st_size > 10_000


def test_keys_given_one_value_are_named_once_and_the_axes_are_the_swept_keys(tmp_path):
    grid = parse_grid(["a.on:=true", "b.gain:=0.4,0.6", "c.bound:=0.03"])
    table = SweepTable("s", grid, ["real_time_factor"])
    assert [k for k, _ in table.swept] == ["b.gain"]
    assert table.fixed == [("a.on", "true"), ("c.bound", "0.03")]
    for point in grid_points(grid):
        table.add(point, {"status": "ok", "exit_code": 0, "wall_s": 1.0, "metrics": {"real_time_factor": 0.5}})
    text = table.write_markdown(tmp_path / "r.md").read_text()
    assert "Every run with `a.on:=true`, `c.bound:=0.03`." in text
    assert "| b.gain | status |" in text and "| a.on" not in text
    assert "a.on" in (table.write_csv(tmp_path / "r.csv")).read_text().splitlines()[0]  # the CSV keeps every key
    only_fixed = SweepTable("s", parse_grid(["a.on:=true"]), ["real_time_factor"])
    assert [k for k, _ in only_fixed.swept] == ["a.on"] and only_fixed.fixed == []


# -- sweeps of real runs --------------------------------------------------------------------------------

# 2 x 2: the two controllers, and a controller that takes 2 s per tick against the bridge's 1 s
# lock-step timeout (test-only delay: those two runs fail at their second tick, however fast the
# machine; a start-up timeout of 0.1 s, used before, was met now and then by a graph already up)
GRID = ["-p", "nd_control.controller.type:=pd,computed_torque", "-p", "nd_control.debug.compute_delay_s:=2.0,0.0"]
RUN = ["--duration", "0.3", "--no-record", "--metric", "node_stats.nd_sim_bridge.ticks",
       "-p", "nd_sim_bridge.lockstep.timeout_s:=1.0"]


def nd_sweep(out: Path, *args: str) -> subprocess.Popen:
    argv = [sys.executable, "-m", "nd_tools.cli", "sweep", "three_link_linear", *args, "-o", str(out)]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)


def finished_runs(out: Path) -> dict[str, float]:
    """Run folder -> mtime of its metrics.json, for the runs that ended with exit code 0."""
    done = {}
    for metrics in (out / "runs").glob("*/metrics.json"):
        try:
            if json.loads(metrics.read_text())["exit_code"] == 0:
                done[metrics.parent.name] = metrics.stat().st_mtime_ns
        except (OSError, ValueError, KeyError):
            continue
    return done


def run_processes_under(folder: Path) -> list[str]:
    """Command lines of live processes that belong to runs under ``folder``."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                continue
            if str(folder) in cmd and "nd_tools.cli sweep" not in cmd:
                found.append(cmd)
    return found


def read_rows(out: Path) -> list[dict[str, str]]:
    import csv

    with open(out / "results.csv") as handle:
        return list(csv.DictReader(handle))


@pytest.mark.ros
@pytest.mark.slow
def test_a_2x2_sweep_on_a_local_cluster_resumes_after_an_interrupt(tmp_path):
    out = tmp_path / "sweep"
    first = nd_sweep(out, *GRID, *RUN, "--jobs", "2")
    deadline = time.monotonic() + 240
    while not finished_runs(out):
        assert first.poll() is None, first.stdout.read()
        assert time.monotonic() < deadline, "no run finished"
        time.sleep(0.2)
    before = finished_runs(out)
    first.send_signal(signal.SIGINT)  # to the sweep alone: it must stop its runs itself
    output, _ = first.communicate(timeout=120)
    done_then = finished_runs(out)
    assert first.returncode == 130, output
    time.sleep(1.0)
    assert not run_processes_under(out), "a run outlived the interrupted sweep"
    assert (out / "results.md").exists()
    assert len(done_then) < 2 or set(done_then) >= set(before)

    second = nd_sweep(out, *GRID, *RUN, "--jobs", "2")
    output, _ = second.communicate(timeout=300)
    assert second.returncode == 1, output  # the two 2-s-per-tick controllers fail, by design
    assert f"{len(done_then)} finished earlier, skipped" in output
    after = finished_runs(out)
    for name, mtime in done_then.items():
        assert after[name] == mtime, f"{name} was run again"
    rows = {(r["nd_control.controller.type"], r["nd_control.debug.compute_delay_s"]): r for r in read_rows(out)}
    assert len(rows) == 4
    for controller in ("pd", "computed_torque"):
        good, bad = rows[(controller, "0.0")], rows[(controller, "2.0")]
        assert good["status"] == "ok" and int(good["node_stats.nd_sim_bridge.ticks"]) == 300
        assert bad["status"] == "failed" and bad["exit_code"] == "3" and "lock-step timeout" in bad["reason"]
    assert {rows[k]["resumed"] for k in rows if rows[k]["run"] in done_then} <= {"True"}
    assert (out / "comparison.png").stat().st_size > 10_000
    results_md = (out / "results.md").read_text()
    assert "| pd | 0.0 | ok" in results_md and "Every run with `nd_sim_bridge.lockstep.timeout_s:=1.0`." in results_md


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.mark.ros
@pytest.mark.slow
def test_a_sweep_on_a_separate_scheduler_with_two_workers(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    dask = [sys.executable, "-m", "dask"]
    logs = [open(tmp_path / f"{name}.log", "w") for name in ("scheduler", "worker1", "worker2")]  # noqa: SIM115
    processes = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                                   "--no-dashboard", "--idle-timeout", "300"], stdout=logs[0], stderr=subprocess.STDOUT,
                                  start_new_session=True)]
    try:
        for log in logs[1:]:
            processes.append(subprocess.Popen([*dask, "worker", address, "--nthreads", "1", "--host", "127.0.0.1",
                                               "--no-dashboard", "--death-timeout", "60"], stdout=log,
                                              stderr=subprocess.STDOUT, start_new_session=True))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=90)
        out = tmp_path / "sweep"
        sweep = nd_sweep(out, "-p", "nd_control.controller.type:=pd,computed_torque", *RUN, "--scheduler", address)
        output, _ = sweep.communicate(timeout=300)
        assert sweep.returncode == 0, output
        rows = read_rows(out)
        assert [r["status"] for r in rows] == ["ok", "ok"]
        workers = {json.loads((out / "runs" / r["run"] / "sweep_result.json").read_text())["worker"] for r in rows}
        assert len(workers) == 2 and all(w.startswith("tcp://127.0.0.1:") for w in workers), workers
        metrics = [json.loads((out / "runs" / r["run"] / "metrics.json").read_text()) for r in rows]
        assert metrics[0]["ros_domain_id"] != metrics[1]["ros_domain_id"]  # each run leased its own
    finally:
        for process in reversed(processes):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        for process in processes:
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=10)
        for log in logs:
            log.close()
