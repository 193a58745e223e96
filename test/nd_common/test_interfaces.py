"""nd_common.interfaces: which interfaces Fast DDS would list, and the wait for one."""

import threading
import time

import pytest

from nd_common.interfaces import NetworkDown, interface_states, running_interfaces, wait_for_running_interface


def add_interface(sys_net, name: str, flags: int, state: str) -> None:
    entry = sys_net / name
    entry.mkdir(parents=True, exist_ok=True)
    (entry / "flags").write_text(f"{flags:#x}\n")
    (entry / "operstate").write_text(state + "\n")


def test_loopback_and_interfaces_not_running_are_left_out(tmp_path):
    add_interface(tmp_path, "lo", 0x9, "unknown")  # IFF_UP | IFF_LOOPBACK
    add_interface(tmp_path, "eth0", 0x1003, "up")
    add_interface(tmp_path, "veth1", 0x1003, "lowerlayerdown")  # up, its peer down
    add_interface(tmp_path, "wlan0", 0x1002, "down")  # administratively down
    add_interface(tmp_path, "dummy0", 0x83, "unknown")  # no carrier notion: running
    assert interface_states(tmp_path) == {"dummy0": "unknown", "eth0": "up", "veth1": "lowerlayerdown",
                                          "wlan0": "down"}
    assert running_interfaces(tmp_path) == ["dummy0", "eth0"]


def test_waits_until_an_interface_runs(tmp_path):
    add_interface(tmp_path, "lo", 0x9, "unknown")
    add_interface(tmp_path, "eth0", 0x1003, "down")
    timer = threading.Timer(0.3, lambda: (tmp_path / "eth0" / "operstate").write_text("up\n"))
    timer.start()
    start = time.monotonic()
    try:
        assert wait_for_running_interface(10.0, poll_s=0.01, sys_net=tmp_path) == ["eth0"]
    finally:
        timer.cancel()
    assert time.monotonic() - start >= 0.25


def test_no_running_interface_is_a_clear_error(tmp_path):
    add_interface(tmp_path, "lo", 0x9, "unknown")
    add_interface(tmp_path, "eth0", 0x1003, "lowerlayerdown")
    with pytest.raises(NetworkDown, match=r"no network interface but loopback is up after 0.1 s \(eth0 lowerlayerdown\)"):
        wait_for_running_interface(0.1, poll_s=0.01, sys_net=tmp_path)
