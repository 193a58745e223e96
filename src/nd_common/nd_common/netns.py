"""Two network namespaces joined by a veth pair: two "hosts" on one machine, for the split-graph
test and benchmark (``nd run --nodes`` in each).

Each namespace has only its loopback interface and one end of the veth link, with an address of a
private /30 that exists only inside the two namespaces (IPv6 off, no default route), so whatever a
process in them sends goes to loopback or to the other namespace and nowhere else. Needs root
(``ip netns``); ``VethPair.create`` raises ``NetnsUnavailable`` with the reason where it cannot.

``create`` returns once both ends are operationally up (the kernel sets that state asynchronously:
measured here up to 1.7 s after ``ip link set up``): Fast DDS lists the interfaces once, when a
participant is created, and skips those not running, so a participant started earlier announces
only loopback and never meets the other side (``nd_common.interfaces``).

``python -m nd_common.netns sniff IFACE OUT.json`` counts the frames on one interface by IPv4
source > destination (and other ethertypes) until SIGINT/SIGTERM, to check where traffic went.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any


class NetnsUnavailable(RuntimeError):
    """This machine (or user) cannot create network namespaces and veth links."""


def _ip(*args: str) -> None:
    result = subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20)
    if result.returncode != 0:
        raise NetnsUnavailable(f"`ip {' '.join(args)}` failed: {result.stderr.strip() or result.returncode}")


@dataclass
class VethPair:
    """Namespaces ``names[0]`` / ``names[1]``, veth ends ``links[i]`` with ``addresses[i]`` (/30)."""

    names: tuple[str, str]
    links: tuple[str, str]
    addresses: tuple[str, str]

    @classmethod
    def create(cls, tag: str | None = None, subnet: str = "10.203.15", up_timeout_s: float = 30.0) -> VethPair:
        if shutil.which("ip") is None:
            raise NetnsUnavailable("the `ip` command (iproute2) is not installed")
        if os.geteuid() != 0:
            raise NetnsUnavailable("creating network namespaces needs root")
        tag = tag or str(os.getpid())
        pair = cls(names=(f"nd{tag}a", f"nd{tag}b"), links=(f"nd{tag}va"[:15], f"nd{tag}vb"[:15]),
                   addresses=(f"{subnet}.1", f"{subnet}.2"))
        try:
            for name in pair.names:
                _ip("netns", "add", name)
                # no IPv6 on the link (no router solicitations or other link-local chatter)
                for key in ("all", "default"):
                    pair.sysctl(name, f"net/ipv6/conf/{key}/disable_ipv6", "1")
            # created directly inside the namespaces: the host's own network never sees the link
            _ip("link", "add", pair.links[0], "netns", pair.names[0], "type", "veth",
                "peer", "name", pair.links[1], "netns", pair.names[1])
            for name, link, address in zip(pair.names, pair.links, pair.addresses, strict=True):
                _ip("-n", name, "addr", "add", f"{address}/30", "dev", link)
                _ip("-n", name, "link", "set", "lo", "up")
                _ip("-n", name, "link", "set", link, "up")
            pair.wait_until_up(up_timeout_s)
        except (NetnsUnavailable, OSError, subprocess.SubprocessError) as error:
            pair.destroy()
            raise NetnsUnavailable(str(error)) from error
        return pair

    def operstate(self, side: int) -> str:
        """The kernel's operational state of this side's veth end (``up`` once both ends are up)."""
        out = subprocess.run(["ip", "-n", self.names[side], "-j", "link", "show", self.links[side]],
                             capture_output=True, text=True, timeout=20, check=True).stdout
        return str(json.loads(out)[0].get("operstate", "")).lower()

    def wait_until_up(self, timeout_s: float) -> None:
        """Wait until both ends are operationally up (see the module docstring); NetnsUnavailable after
        ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while (states := [self.operstate(side) for side in (0, 1)]) != ["up", "up"]:
            if time.monotonic() > deadline:
                raise NetnsUnavailable(f"the veth link is not up {timeout_s:g} s after creating it: {states}")
            time.sleep(0.01)

    def set_link(self, side: int, up: bool) -> None:
        _ip("-n", self.names[side], "link", "set", self.links[side], "up" if up else "down")
        if up:
            self.wait_until_up(30.0)

    @staticmethod
    def sysctl(namespace: str, key: str, value: str) -> None:
        result = subprocess.run(["ip", "netns", "exec", namespace, "sh", "-c", f"echo {value} > /proc/sys/{key}"],
                                capture_output=True, text=True, timeout=20)
        if result.returncode != 0:
            raise NetnsUnavailable(f"cannot set {key} in {namespace}: {result.stderr.strip()}")

    def destroy(self) -> None:
        """Delete both namespaces (the veth pair goes with them); never raises."""
        for name in self.names:
            subprocess.run(["ip", "netns", "del", name], capture_output=True, timeout=20, check=False)

    def __enter__(self) -> VethPair:
        return self

    def __exit__(self, *exc: object) -> None:
        self.destroy()

    # -- using it ---------------------------------------------------------------------------------
    def command(self, side: int, argv: Sequence[str], private_shm: bool = True) -> list[str]:
        """``argv`` inside namespace ``side``. With ``private_shm`` it also gets a /dev/shm of its own
        (``ip netns exec`` runs it in a mount namespace of its own; the tmpfs is gone with it), as on a
        separate machine: /dev/shm is not part of a network namespace, and Fast DDS's shared-memory
        transport would otherwise meet the other side's ports there."""
        if not private_shm:
            return ["ip", "netns", "exec", self.names[side], *argv]
        script = 'mount -t tmpfs -o size=512m,mode=1777 nd_shm /dev/shm && exec "$@"'
        return ["ip", "netns", "exec", self.names[side], "sh", "-c", script, "sh", *argv]

    def popen(self, side: int, argv: Sequence[str], env: Mapping[str, str] | None = None, private_shm: bool = True,
              **kwargs: Any) -> subprocess.Popen[bytes]:
        return subprocess.Popen(self.command(side, argv, private_shm), env=None if env is None else dict(env), **kwargs)

    def link_bytes(self, side: int) -> dict[str, int]:
        """rx/tx bytes and packets of this side's veth end."""
        out = subprocess.run(["ip", "-n", self.names[side], "-j", "-s", "link", "show", self.links[side]],
                             capture_output=True, text=True, timeout=20, check=True).stdout
        stats = json.loads(out)[0]["stats64"]
        return {"rx_bytes": stats["rx"]["bytes"], "tx_bytes": stats["tx"]["bytes"],
                "rx_packets": stats["rx"]["packets"], "tx_packets": stats["tx"]["packets"]}

    def ip_counters(self, side: int) -> dict[str, int]:
        """The namespace's IP counters (/proc/net/snmp ``Ip:``); ``OutNoRoutes`` counts packets addressed to
        anywhere but loopback and the link (they have no route there)."""
        out = subprocess.run(["ip", "netns", "exec", self.names[side], "cat", "/proc/net/snmp"],
                             capture_output=True, text=True, timeout=20, check=True).stdout
        rows = [line.split()[1:] for line in out.splitlines() if line.startswith("Ip:")]
        return dict(zip(rows[0], map(int, rows[1]), strict=True))


def sniff(interface: str, out_path: Path) -> None:
    """Count frames on ``interface`` until SIGINT/SIGTERM; write {"ipv4": {"src>dst": n}, "other": {...}}."""
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.append(True))
    sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    sock.bind((interface, 0))
    sock.settimeout(0.2)
    ipv4: Counter[str] = Counter()
    other: Counter[str] = Counter()
    Path(out_path).with_suffix(".ready").write_text("ready")
    while not stop:
        try:
            frame = sock.recv(65535)
        except TimeoutError:
            continue
        except InterruptedError:
            continue
        (ethertype,) = struct.unpack("!H", frame[12:14])
        if ethertype == 0x0800 and len(frame) >= 34:
            ipv4[f"{socket.inet_ntoa(frame[26:30])}>{socket.inet_ntoa(frame[30:34])}"] += 1
        else:
            other[f"0x{ethertype:04x}"] += 1
    Path(out_path).write_text(json.dumps({"ipv4": ipv4, "other": other}, indent=1))


def main(argv: Sequence[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 3 or args[0] != "sniff":
        sys.exit("usage: python -m nd_common.netns sniff IFACE OUT.json")
    sniff(args[1], Path(args[2]))


if __name__ == "__main__":
    main()
