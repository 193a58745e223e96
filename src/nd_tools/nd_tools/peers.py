"""One scenario split across hosts (``nd run SCENARIO --nodes ...`` on each, one shared ROS_DOMAIN_ID):
how each host's orchestrator learns what the others run, and when they stop.

Every orchestrator of a split run joins the run's domain with one small rclpy node and publishes its
status on the hidden topic ``/_nd_run/status`` (std_msgs/String holding JSON; reliable and
transient-local, so a host that starts late still gets everyone's last word) twice a second: host,
pid, the graph nodes it runs, whether it records, a digest of the run's configuration, its state
(``starting``, ``running``, ``done``, ``failed``), the reason of a failure and, on the bridge's host,
the simulated time. From the other hosts' statuses it decides (``PeerWatch.verdict``):

- a host that reports ``failed`` (one of its nodes died, a lock-step timeout, Ctrl-C) stops this
  host's nodes too, with that host's reason;
- ``done`` (the bridge reached the run's duration) ends this host's part normally;
- a host that goes silent for ``peer_timeout_s`` (killed, crashed, unreachable) stops the run, naming
  its nodes and those of them that already left the ROS graph;
- every node of the scenario that does not run here must be announced by exactly one other host, with
  the same configuration digest, within ``startup_timeout_s``.

Hidden topics are neither recorded nor listed by ``nd topics``.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import socket
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from nd_common.env import DISCOVERY_RANGE_VAR, DOMAIN_ID_VAR, STATIC_PEERS_VAR
from nd_common.fastdds import PROFILE_VARS
from nd_common.private_context import close_private_node

STATUS_TOPIC = "/_nd_run/status"
HEARTBEAT_S = 0.5
EXIT_OK = 0
EXIT_PEER_FAILED = 1
FINAL_STATES = ("done", "failed")


def config_digest(scenario: str, sections: Mapping[str, Any], duration_s: float, mode: str, record: bool) -> str:
    """What every host of one split run must agree on (the nodes' parameters, duration, mode, recording)."""
    text = json.dumps({"scenario": scenario, "sections": sections, "duration_s": float(duration_s), "mode": mode,
                       "record": record}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass
class Peer:
    host: str
    pid: int
    nodes: list[str]
    record: bool
    digest: str
    state: str
    reason: str = ""
    sim_time_s: float | None = None
    last_seen: float = field(default_factory=time.monotonic)

    @property
    def label(self) -> str:
        return f"host {self.host} ({', '.join(self.nodes) or 'no graph nodes'}{', recorder' if self.record else ''})"


class PeerWatch:
    """The orchestrator's own DDS participant in a split run (see the module docstring)."""

    def __init__(self, env: Mapping[str, str], *, scenario: str, local_nodes: Sequence[str], all_nodes: Sequence[str],
                 record_here: bool, needs_recorder: bool, digest: str, peer_timeout_s: float,
                 startup_timeout_s: float) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from std_msgs.msg import String

        # the same DDS settings as the nodes this orchestrator starts
        for var in (DOMAIN_ID_VAR, DISCOVERY_RANGE_VAR, STATIC_PEERS_VAR, *PROFILE_VARS):
            if env.get(var):
                os.environ[var] = env[var]
        self._string = String
        self.scenario = scenario
        self.local_nodes = list(local_nodes)
        self.all_nodes = list(all_nodes)
        self.record_here = record_here
        self.needs_recorder = needs_recorder
        self.digest = digest
        self.peer_timeout_s = peer_timeout_s
        self.startup_timeout_s = startup_timeout_s
        self.host = socket.gethostname()
        self.pid = os.getpid()
        self.state = "starting"
        self.reason = ""
        self.sim_time_s: float | None = None
        self.peers: dict[tuple[str, int], Peer] = {}
        self.started = time.monotonic()
        self._last_sent = 0.0
        self.context = Context()
        rclpy.init(args=[], context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        name = "nd_run_" + re.sub(r"[^A-Za-z0-9_]", "_", f"{self.host}_{self.pid}")
        self.node = rclpy.create_node(name, context=self.context, start_parameter_services=False)
        latched = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        reader = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=64, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._publisher = self.node.create_publisher(String, STATUS_TOPIC, latched)
        self.node.create_subscription(String, STATUS_TOPIC, self._on_status, reader)
        # a low-rate topic: the SingleThreadedExecutor never misses its events (see nd_common.node)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.announce()

    # -- what this host says ----------------------------------------------------------------------
    def announce(self, state: str | None = None, reason: str | None = None) -> None:
        if state is not None:
            self.state = state
        if reason is not None:
            self.reason = reason
        payload = {"host": self.host, "pid": self.pid, "scenario": self.scenario, "nodes": self.local_nodes,
                   "record": self.record_here, "digest": self.digest, "state": self.state, "reason": self.reason,
                   "sim_time_s": self.sim_time_s}
        self._publisher.publish(self._string(data=json.dumps(payload)))
        self._last_sent = time.monotonic()

    def spin(self, timeout_s: float) -> None:
        """Take the other hosts' statuses for up to ``timeout_s``; send this host's heartbeat when due."""
        self.executor.spin_once(timeout_sec=timeout_s)
        if time.monotonic() - self._last_sent >= HEARTBEAT_S:
            self.announce()

    def _on_status(self, msg: Any) -> None:
        try:
            data = json.loads(msg.data)
            key = (str(data["host"]), int(data["pid"]))
        except (ValueError, KeyError, TypeError):
            return
        if key == (self.host, self.pid):
            return
        self.peers[key] = Peer(host=key[0], pid=key[1], nodes=list(data.get("nodes") or []),
                               record=bool(data.get("record")), digest=str(data.get("digest", "")),
                               state=str(data.get("state", "")), reason=str(data.get("reason", "")),
                               sim_time_s=data.get("sim_time_s"))

    # -- what the others said ----------------------------------------------------------------------
    def remote_sim_time_s(self) -> float | None:
        times = [p.sim_time_s for p in self.peers.values() if p.sim_time_s is not None]
        return max(times) if times else None

    def _gone_from_graph(self, nodes: Sequence[str]) -> list[str]:
        present = {name for name, _namespace in self.node.get_node_names_and_namespaces()}
        return [n for n in nodes if n not in present]

    def missing(self) -> list[str]:
        """Nodes of the scenario that neither this host nor a live other host runs."""
        announced = {n for p in self.peers.values() if p.state not in FINAL_STATES for n in p.nodes}
        missing = [n for n in self.all_nodes if n not in self.local_nodes and n not in announced]
        if self.needs_recorder and not self.record_here and not any(p.record for p in self.peers.values()):
            missing.append("the recorder (--record-on)")
        return missing

    def verdict(self) -> tuple[int, str] | None:
        """None while the run goes on; else (exit code, why this host stops)."""
        now = time.monotonic()
        for peer in self.peers.values():
            if peer.digest != self.digest:
                return EXIT_PEER_FAILED, (f"{peer.label} runs another configuration of the scenario (parameters, "
                                          f"-p overrides, duration, mode or recording differ): start every host with "
                                          f"the same command apart from --nodes")
            if peer.state == "failed":
                return EXIT_PEER_FAILED, f"{peer.label} stopped the run: {peer.reason}"
            if peer.state == "done":
                return EXIT_OK, f"run complete on {peer.label}"
        owners: dict[str, list[str]] = {n: ["this host"] for n in self.local_nodes}
        for peer in self.peers.values():
            for n in peer.nodes:
                owners.setdefault(n, []).append(f"host {peer.host} (pid {peer.pid})")
        doubled = {n: hosts for n, hosts in owners.items() if len(hosts) > 1}
        if doubled:
            node, hosts = next(iter(doubled.items()))
            return EXIT_PEER_FAILED, f"{node} runs on more than one host: {', '.join(hosts)}"
        for peer in self.peers.values():
            silent = now - peer.last_seen
            if silent > self.peer_timeout_s:
                gone = self._gone_from_graph(peer.nodes)
                detail = f"; left the ROS graph: {', '.join(gone)}" if gone else ""
                return EXIT_PEER_FAILED, (f"{peer.label} has been silent for {silent:.1f} s (stopped, died or "
                                          f"unreachable){detail}")
        missing = self.missing()
        if not missing:
            if self.state == "starting":
                self.announce("running")
            return None
        waited = now - self.started
        if self.state == "running":
            return EXIT_PEER_FAILED, f"no host runs {', '.join(missing)} any more"
        if waited > self.startup_timeout_s:
            domain = os.environ.get(DOMAIN_ID_VAR, "?")
            return EXIT_PEER_FAILED, (f"waited {waited:.0f} s for the other hosts: nobody runs {', '.join(missing)} "
                                      f"(is `nd run --nodes` started there with ROS_DOMAIN_ID={domain}, and can the "
                                      f"hosts discover each other: --peers HOST,... or --discovery subnet?)")
        return None

    def summary(self) -> list[dict[str, Any]]:
        """The other hosts as last heard of (for metrics.json)."""
        now = time.monotonic()
        return [{"host": p.host, "pid": p.pid, "nodes": p.nodes, "recorder": p.record, "state": p.state,
                 "reason": p.reason, "last_heard_s_ago": round(now - p.last_seen, 3)} for p in self.peers.values()]

    # -- the end ----------------------------------------------------------------------------------
    def finish(self, exit_code: int, message: str) -> None:
        """Tell the other hosts how this host's part ended, and wait (2 s at most) until they have it."""
        from rclpy.duration import Duration

        try:
            self.announce("done" if exit_code == EXIT_OK else "failed", "" if exit_code == EXIT_OK else message)
            self._publisher.wait_for_all_acked(Duration(seconds=2.0))
        except Exception:  # the context may already be gone (a signal during shutdown)
            pass

    def close(self) -> None:
        close_private_node(self.context, self.node, self.executor)
