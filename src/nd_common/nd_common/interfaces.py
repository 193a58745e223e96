"""Is this host's network up? Asked before a split graph's DDS participants are created.

Fast DDS lists the host's interfaces once, when a participant is created, and keeps only those the
kernel reports running (``IFF_RUNNING``: operational state ``up`` or ``unknown``). A participant
created before the link to the other hosts is up (an orchestrator started at boot, a veth pair
brought up a moment earlier) announces only 127.0.0.1, so the other hosts' replies never reach it:
the two sides never discover each other, however long they wait. ``wait_for_running_interface``
waits until a non-loopback interface runs, and says which, or fails naming the interfaces' states.
"""

from __future__ import annotations

import time
from pathlib import Path

from nd_common.errors import NdError

SYS_NET = Path("/sys/class/net")
#: Linux ``IFF_UP`` and ``IFF_LOOPBACK`` bits of /sys/class/net/<name>/flags
IFF_UP = 0x1
IFF_LOOPBACK = 0x8
#: operational states the kernel reports as running (``netif_oper_up``)
RUNNING_STATES = ("up", "unknown")


class NetworkDown(NdError):
    """No network interface but loopback is running: a participant created now reaches no other host."""


def interface_states(sys_net: Path = SYS_NET) -> dict[str, str]:
    """Every non-loopback interface and its operational state (``down`` when administratively down)."""
    states: dict[str, str] = {}
    for entry in sorted(sys_net.iterdir()) if sys_net.is_dir() else ():
        try:
            flags = int((entry / "flags").read_text().strip(), 16)
            state = (entry / "operstate").read_text().strip().lower()
        except (OSError, ValueError):
            continue
        if flags & IFF_LOOPBACK:
            continue
        states[entry.name] = state if flags & IFF_UP else "down"
    return states


def running_interfaces(sys_net: Path = SYS_NET) -> list[str]:
    """The non-loopback interfaces Fast DDS would list now."""
    return [name for name, state in interface_states(sys_net).items() if state in RUNNING_STATES]


def wait_for_running_interface(timeout_s: float, poll_s: float = 0.05, sys_net: Path = SYS_NET) -> list[str]:
    """The running non-loopback interfaces, once there is one; NetworkDown after ``timeout_s``."""
    deadline = time.monotonic() + timeout_s
    while not (running := running_interfaces(sys_net)):
        if time.monotonic() >= deadline:
            states = ", ".join(f"{name} {state}" for name, state in interface_states(sys_net).items())
            raise NetworkDown(f"no network interface but loopback is up after {timeout_s:g} s "
                              f"({states or 'no other interface'}): DDS would announce this host on 127.0.0.1 "
                              f"only and never meet the other hosts; bring the link up, then start nd run")
        time.sleep(poll_s)
    return running
