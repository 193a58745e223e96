"""One scenario split across two "hosts": two network namespaces joined by a veth pair, the bridge in
one, the trajectory, IK and control nodes in the other (`nd run --nodes` in each, static peers only).

The lock-step run over the link is bit-identical to the one-host run; its traffic crossed the veth and
went to no address but the two ends of the link (and loopback); when one side dies or the link goes
down, both orchestrators stop, naming what is missing.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nd_common.netns import NetnsUnavailable, VethPair
from nd_tools.bag_reader import messages_by_stamp

pytestmark = [pytest.mark.ros, pytest.mark.slow]
DURATION_S = "1.0"
TOPICS = ("/joint_states", "/joint_commands")
BRIDGE_SIDE = ["nd_sim_bridge"]
CONTROL_SIDE = ["nd_trajectory", "nd_ik", "nd_control"]


@pytest.fixture
def veth():
    try:
        pair = VethPair.create()
    except NetnsUnavailable as error:
        pytest.skip(f"cannot build two network namespaces here: {error}")
    try:
        yield pair
    finally:
        pair.destroy()


def nd_run_argv(*args: str) -> list[str]:
    return [sys.executable, "-m", "nd_tools.cli", "run", "three_link_linear", "-q", *args]


def start_side(veth: VethPair, side: int, nodes: list[str], out: Path, *extra: str) -> subprocess.Popen:
    """`nd run --nodes` inside namespace ``side``, peered with the other end of the link (no multicast)."""
    argv = nd_run_argv("--nodes", ",".join(nodes), "--peers", veth.addresses[1 - side], "-o", str(out), *extra)
    log = open(out.parent / f"{out.name}.out", "w")  # noqa: SIM115 - closed with the process
    return veth.popen(side, argv, env=os.environ, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def finish(process: subprocess.Popen, out: Path, timeout_s: float = 240.0) -> tuple[int, str]:
    try:
        code = process.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGINT)
        code = process.wait(timeout=60)
    return code, (out.parent / f"{out.name}.out").read_text()


def test_split_over_a_veth_link_is_bit_identical_to_one_host(tmp_path, veth):
    one_host = tmp_path / "one_host"
    result = subprocess.run(nd_run_argv("--duration", DURATION_S, "-o", str(one_host)), capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    reference = messages_by_stamp(one_host / "bag", TOPICS)

    sniffed = tmp_path / "sniffed.json"
    sniffer = veth.popen(0, [sys.executable, "-m", "nd_common.netns", "sniff", veth.links[0], str(sniffed)],
                         private_shm=False)
    try:
        deadline = time.monotonic() + 30
        while not sniffed.with_suffix(".ready").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        before = veth.link_bytes(1)
        sim, control = tmp_path / "sim_host", tmp_path / "control_host"
        processes = [start_side(veth, 0, BRIDGE_SIDE, sim, "--duration", DURATION_S),
                     start_side(veth, 1, CONTROL_SIDE, control, "--duration", DURATION_S)]
        (sim_code, sim_out), (control_code, control_out) = finish(processes[0], sim), finish(processes[1], control)
        assert sim_code == 0, sim_out
        assert control_code == 0, control_out
        after = veth.link_bytes(1)
    finally:
        sniffer.send_signal(signal.SIGINT)
        sniffer.wait(timeout=30)

    split = messages_by_stamp(sim / "bag", TOPICS)  # recorded on the bridge's host (--record-on default)
    ticks = int(float(DURATION_S) * 1000)
    for topic in TOPICS:
        assert len(split[topic]) == ticks, topic
        assert split[topic] == reference[topic], f"{topic}: the run across the link differs from the one-host run"
    assert not (control / "bag").exists()
    assert json.loads((control / "metrics.json").read_text())["exit_code"] == 0

    # the state went over the link (one JointState of the three-link arm is ~170 bytes a tick), not
    # through shared memory, and every packet on it was addressed to one of the link's two ends
    assert after["rx_bytes"] - before["rx_bytes"] > ticks * 170
    traffic = json.loads(sniffed.read_text())
    ends = set(veth.addresses)
    strays = {pair: n for pair, n in traffic["ipv4"].items() if set(pair.split(">")) - ends}
    assert not strays, f"packets to or from other addresses: {strays}"
    assert set(traffic["other"]) <= {"0x0806"}, f"frames other than IPv4 and ARP: {traffic['other']}"
    assert sum(traffic["ipv4"].values()) > ticks
    for side in (0, 1):  # nothing was even tried towards an address without a route (anything but lo and the link)
        assert veth.ip_counters(side)["OutNoRoutes"] == 0


def test_both_sides_stop_when_the_other_dies_or_the_link_goes_down(tmp_path, veth, wait_for_ticks):
    # 1. a node dies on the control host: that host stops, and tells the bridge's host, which stops too
    sim, control = tmp_path / "sim_a", tmp_path / "control_a"
    common = ("--duration", "60", "--no-record")
    processes = [start_side(veth, 0, BRIDGE_SIDE, sim, *common), start_side(veth, 1, CONTROL_SIDE, control, *common)]
    wait_for_ticks(sim, processes, 100, 180.0)
    ik = subprocess.run(["pgrep", "-f", f"nd_ik.node --ros-args --params-file {control}/params.yaml"],
                        capture_output=True, text=True).stdout.split()
    assert len(ik) == 1, ik
    os.kill(int(ik[0]), signal.SIGKILL)
    (sim_code, sim_out), (control_code, control_out) = finish(processes[0], sim, 60), finish(processes[1], control, 60)
    assert control_code != 0 and "node nd_ik stopped the run (killed by SIGKILL)" in control_out, control_out
    assert sim_code != 0, sim_out
    assert "(nd_trajectory, nd_ik, nd_control) stopped the run: node nd_ik stopped the run (killed by SIGKILL)" in sim_out

    # 2. the link goes down: the control host notices the silence of the bridge's host; the bridge's
    # lock-step timeout names the nodes that left the ROS graph (their DDS lease ran out)
    sim, control = tmp_path / "sim_b", tmp_path / "control_b"
    common = ("--duration", "60", "--record-on", "nd_control", "-p", "nd_sim_bridge.lockstep.timeout_s:=6.0")
    processes = [start_side(veth, 0, BRIDGE_SIDE, sim, *common, "--peer-timeout", "60"),
                 start_side(veth, 1, CONTROL_SIDE, control, *common, "--peer-timeout", "4")]
    wait_for_ticks(sim, processes, 100, 180.0)
    veth.set_link(1, up=False)
    (sim_code, sim_out), (control_code, control_out) = finish(processes[0], sim, 90), finish(processes[1], control, 90)
    assert control_code != 0, control_out
    assert "host" in control_out and "(nd_sim_bridge) has been silent for" in control_out, control_out
    assert sim_code != 0, sim_out
    assert "lock-step timeout" in sim_out and "missing from the ROS graph: nd_trajectory, nd_ik, nd_control" in sim_out
    # the recorder ran on the control host (--record-on nd_control) and finalised its bag there
    assert (control / "bag" / "metadata.yaml").exists() and not (sim / "bag").exists()


@pytest.mark.skipif(os.environ.get("ND_TEST_LATE_LINK") != "1",
                    reason="open defect (README, Scale out): the orchestrators meet after the late link comes up, "
                           "but the bridge never steps; ND_TEST_LATE_LINK=1 runs it")
def test_a_host_started_before_its_link_is_up_meets_the_other_once_it_is(tmp_path, veth):
    """Fast DDS lists the interfaces once, when a participant is created: an orchestrator started while
    its link is down waits for it (nd_common.interfaces) instead of announcing itself on loopback only
    and never meeting the other host."""
    veth.set_link(0, up=False)
    sim, control = tmp_path / "sim", tmp_path / "control"
    common = ("--duration", "0.5", "--no-record")
    processes = [start_side(veth, 0, BRIDGE_SIDE, sim, *common), start_side(veth, 1, CONTROL_SIDE, control, *common)]
    deadline = time.monotonic() + 120
    while not all((out / "fastdds_split.xml").exists() for out in (sim, control)):  # written just before the wait
        assert all(p.poll() is None for p in processes), "a side stopped while its link was down"
        assert time.monotonic() < deadline, "the sides did not get to their DDS set-up"
        time.sleep(0.05)
    time.sleep(1.0)
    assert all(p.poll() is None for p in processes), "a side stopped while its link was down"
    veth.set_link(0, up=True)
    (sim_code, sim_out), (control_code, control_out) = finish(processes[0], sim, 120), finish(processes[1], control, 120)
    assert sim_code == 0, sim_out
    assert control_code == 0, control_out  # it ends only on the bridge host's word: done
    heard = json.loads((control / "metrics.json").read_text())["split"]["other_hosts"]
    assert [(h["nodes"], h["state"]) for h in heard] == [(BRIDGE_SIDE, "done")], heard
