"""Replay tests of single nodes (the way users test ROS nodes without launch_testing).

A node under test runs as its own process with the parameters of the recorded run; the harness
publishes the recording's inputs of that node (the recorded serialized bytes) one lock-step stamp
at a time, collects the node's outputs, and compares them with the recorded outputs, field by field.
The bridge is the one node that drives time itself: the harness answers each state it publishes
with the recorded command for that stamp.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rclpy.serialization import deserialize_message

from nd_common.errors import NdError
from nd_common.params import flatten
from nd_common.qos import CLOCK_QOS, DATA_QOS
from nd_common.testing import RosHarness, scaled, start_node, stop_process
from nd_tools import msgdefs
from nd_tools.bag_reader import BagReader
from nd_tools.scenario import NODE_MODULES, config_record, node_schema

#: What each graph node consumes and produces on one lock-step tick.
NODE_IO: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "nd_sim_bridge": (("/joint_commands",), ("/joint_states",)),
    "nd_trajectory": (("/clock",), ("/nd_trajectory/reference",)),
    "nd_ik": (("/nd_trajectory/reference", "/joint_states"), ("/nd_ik/joint_reference",)),
    "nd_control": (("/joint_states", "/nd_ik/joint_reference"), ("/joint_commands",)),
}


class ReplayError(NdError):
    """The fixture does not hold what a replay needs, or the node did not answer."""


def stamp_of(topic: str, msg: Any) -> int:
    stamp = msg.clock if topic == "/clock" else msg.header.stamp
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def numeric(msg: Any) -> np.ndarray:
    """Every number of a message (nested messages and sequences flattened, strings skipped)."""
    values: list[float] = []

    def walk(value: Any) -> None:
        if isinstance(value, (bool, int, float)):
            values.append(float(value))
        elif isinstance(value, str):
            return
        elif hasattr(value, "get_fields_and_field_types"):
            for name in value.get_fields_and_field_types():
                walk(getattr(value, name))
        elif hasattr(value, "__len__"):
            for item in value:
                walk(item)

    walk(msg)
    return np.array(values)


def names_of(msg: Any) -> tuple[str, ...]:
    for attribute in ("name", "joint_names"):
        if hasattr(msg, attribute):
            return tuple(getattr(msg, attribute))
    return ()


@dataclass
class TopicComparison:
    topic: str
    compared: int = 0
    exact: int = 0
    max_abs_difference: float = 0.0
    missing: list[int] = field(default_factory=list)


@dataclass
class ReplayResult:
    node: str
    ticks: int
    comparisons: dict[str, TopicComparison]

    def assert_matches(self, tolerance: float) -> None:
        for comparison in self.comparisons.values():
            if comparison.missing:
                raise AssertionError(f"{self.node}: no {comparison.topic} for stamps {comparison.missing[:5]}")
            if comparison.compared != self.ticks:
                raise AssertionError(f"{self.node}: compared {comparison.compared} of {self.ticks} ticks")
            if comparison.max_abs_difference > tolerance:
                raise AssertionError(f"{self.node}: {comparison.topic} differs by {comparison.max_abs_difference:.3g}"
                                     f" > {tolerance:g}")


def load_fixture(fixture: Path, topics: tuple[str, ...]) -> dict[str, dict[int, bytes]]:
    """Recorded serialized messages of ``topics`` by stamp (a re-sent stamp is kept once)."""
    by_topic: dict[str, dict[int, bytes]] = {t: {} for t in topics}
    for message in BagReader(fixture / "bag").messages(topics=list(topics)):
        msg = deserialize_message(message.data, msgdefs.message_class(message.type))
        by_topic[message.topic].setdefault(stamp_of(message.topic, msg), message.data)
    for topic, messages in by_topic.items():
        if not messages:
            raise ReplayError("the fixture has no messages on a topic the node needs", topic=topic, fixture=str(fixture))
    return by_topic


def node_params(fixture: Path, node: str, work_dir: Path, ticks: int) -> dict[str, Any]:
    document = yaml.safe_load((fixture / "params.yaml").read_text())
    params = dict(document[node]["ros__parameters"])
    params["stats_path"] = str(work_dir / f"{node}.stats.json")
    if node == "nd_sim_bridge":
        bridge = config_record(node, node_schema(node).validate(flatten(params)))
        dt = bridge.physics.time_step_s * bridge.control_period_steps
        params.update({"run.duration_s": ticks * dt, "run.status_path": "", "lockstep.wait_for_recorder": False,
                       "lockstep.recorder_window_steps": 0})
    return {node: {"ros__parameters": params}}


class _Collector:
    def __init__(self, topic: str, type_name: str) -> None:
        self.topic, self.cls = topic, msgdefs.message_class(type_name)
        self.by_stamp: dict[int, bytes] = {}
        self.received = 0  # messages, re-sent ones included
        self.latest_stamp = -1

    def __call__(self, data: bytes) -> None:
        self.received += 1
        self.latest_stamp = stamp_of(self.topic, deserialize_message(data, self.cls))
        self.by_stamp.setdefault(self.latest_stamp, data)


def replay_node(node: str, fixture: Path, work_dir: Path, ticks: int, timeout_s: float = 20.0) -> ReplayResult:
    """Run ``node`` on the fixture's recorded inputs for ``ticks`` stamps and compare its outputs
    (``timeout_s`` per stamp, scaled with the machine's load)."""
    timeout_s = scaled(timeout_s)
    inputs, outputs = NODE_IO[node]
    recorded = load_fixture(fixture, inputs + outputs)
    types = {name: info.type for name, info in BagReader(fixture / "bag").info.topics.items()}
    stamps = sorted(recorded[outputs[0]])[:ticks]
    if len(stamps) < ticks:
        raise ReplayError("the fixture is shorter than the replay", ticks=ticks, recorded=len(stamps))
    work_dir.mkdir(parents=True, exist_ok=True)
    harness = RosHarness()
    process = None
    try:
        collectors = {t: _Collector(t, types[t]) for t in outputs}
        for topic, collector in collectors.items():
            harness.node.create_subscription(msgdefs.message_class(types[topic]), topic, collector, DATA_QOS, raw=True)
        publishers = {t: harness.node.create_publisher(msgdefs.message_class(types[t]), t,
                                                       CLOCK_QOS if t == "/clock" else DATA_QOS) for t in inputs}
        process = start_node(NODE_MODULES[node], node_params(fixture, node, work_dir, ticks), work_dir, node)
        try:
            if node == "nd_sim_bridge":
                _drive_bridge(harness, process, publishers["/joint_commands"], recorded["/joint_commands"],
                              collectors["/joint_states"], timeout_s)
            else:
                _drive(harness, process, publishers, recorded, collectors[outputs[0]], stamps, timeout_s)
        except ReplayError as error:
            raise ReplayError(error.message, **error.context, log=_log_tail(work_dir / f"{node}.log")) from None
    finally:
        if process is not None:
            stop_process(process)
        harness.close()
    comparisons = {t: _compare(t, types[t], recorded[t], collectors[t].by_stamp, stamps) for t in outputs}
    return ReplayResult(node, len(stamps), comparisons)


def _log_tail(path: Path, lines: int = 12) -> str:
    return "\n".join(path.read_text(errors="replace").splitlines()[-lines:]) if path.is_file() else ""


def _wait_for_subscribers(harness: RosHarness, publishers: Mapping[str, Any], process, timeout_s: float) -> None:
    if not harness.spin_until(lambda: all(p.get_subscription_count() > 0 for p in publishers.values())
                              or process.poll() is not None, timeout_s):
        raise ReplayError("the node under test never subscribed to its inputs", topics=list(publishers))


def _drive(harness: RosHarness, process, publishers: Mapping[str, Any], recorded: Mapping[str, dict[int, bytes]],
           collector: _Collector, stamps: list[int], timeout_s: float) -> None:
    _wait_for_subscribers(harness, publishers, process, timeout_s)
    for stamp in stamps:
        deadline = time.monotonic() + timeout_s
        while stamp not in collector.by_stamp:
            if process.poll() is not None:
                raise ReplayError("the node under test exited", exit_code=process.poll(), stamp=stamp)
            if time.monotonic() > deadline:
                raise ReplayError("the node did not answer a stamp", stamp=stamp)
            for topic, publisher in publishers.items():  # (again, after 0.2 s: a resend, as the bridge does)
                if stamp in recorded[topic]:
                    publisher.publish(recorded[topic][stamp])
            harness.spin_until(lambda s=stamp: s in collector.by_stamp, 0.2)


def _drive_bridge(harness: RosHarness, process, publisher, commands: Mapping[int, bytes], states: _Collector,
                  timeout_s: float) -> None:
    """Answer every state the bridge publishes (a re-sent one too: the first answer may have gone out before
    the bridge's subscription matched) with the recorded command of its stamp, until the bridge finishes."""
    answered_receipts = 0
    deadline = time.monotonic() + timeout_s * 5
    while process.poll() is None and time.monotonic() < deadline:
        harness.spin_until(lambda n=answered_receipts: states.received > n, 0.05)
        if states.received > answered_receipts:
            answered_receipts = states.received
            if states.latest_stamp in commands:
                publisher.publish(commands[states.latest_stamp])
    if process.poll() is None:
        raise ReplayError("the bridge did not finish its replay", states_received=states.received)
    if process.returncode != 0:
        raise ReplayError("the bridge stopped with an error", exit_code=process.returncode,
                          states_received=states.received)


def _compare(topic: str, type_name: str, recorded: Mapping[int, bytes], replayed: Mapping[int, bytes],
             stamps: list[int]) -> TopicComparison:
    cls = msgdefs.message_class(type_name)
    result = TopicComparison(topic)
    for stamp in stamps:
        if stamp not in replayed:
            result.missing.append(stamp)
            continue
        result.compared += 1
        if replayed[stamp] == recorded[stamp]:
            result.exact += 1
            continue
        a, b = deserialize_message(recorded[stamp], cls), deserialize_message(replayed[stamp], cls)
        if names_of(a) != names_of(b):
            raise ReplayError("names differ", topic=topic, stamp=stamp, recorded=names_of(a), replayed=names_of(b))
        va, vb = numeric(a), numeric(b)
        if va.shape != vb.shape:
            raise ReplayError("message shapes differ", topic=topic, stamp=stamp)
        result.max_abs_difference = max(result.max_abs_difference, float(np.max(np.abs(va - vb), initial=0.0)))
    return result
