"""Replay a recording onto the ROS graph: the recorded SERIALIZED bytes, republished unchanged at
the recorded timing (log time, scaled by ``rate``), each topic with the QoS its publishers offered
(``ros_qos.offer_for_playback``). With ``clock_hz`` > 0 a ``/clock`` is published from the bag's
time (sim time for our recordings: log time minus ``nd.log_time_offset_ns``), and the recorded
``/clock`` topic is not replayed."""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from nd_tools import msgdefs
from nd_tools.bag_reader import BagReader
from nd_tools.ros_qos import offer_for_playback
from nd_tools.ros_session import CommandError, RosSession

CLOCK_TOPIC = "/clock"
#: the replay's writer history (samples) at least: a reliable keep-last writer drops the samples a slow or
#: just-matched reader has not acknowledged once its history is full, and a replay at --rate 2 of a 1 kHz
#: topic writes 2000 per second (the recorded depth, 10 for most topics, lost ~30 at the start under load)
MIN_PLAYBACK_DEPTH = 1000


def play_bag(session: RosSession, bag: str | Path, topics: Iterable[str] | None = None, rate: float = 1.0,
             clock_hz: float = 0.0, delay_s: float = 0.5, wait_for_subscribers_s: float = 0.0,
             linger_s: float = 0.5) -> Counter[str]:
    """Publish the bag's messages; returns the count published per topic."""
    from rclpy.qos import QoSProfile
    from rosgraph_msgs.msg import Clock

    if rate <= 0:
        raise CommandError("--rate must be positive", rate=rate)
    reader = BagReader(bag)
    info = reader.info
    chosen = list(topics) if topics else sorted(info.topics)
    unknown = [t for t in chosen if t not in info.topics]
    if unknown:
        raise CommandError("topics not in the recording", missing=unknown, recorded=sorted(info.topics))
    if clock_hz > 0:
        chosen = [t for t in chosen if t != CLOCK_TOPIC]
    node = session.node
    publishers: dict[str, Any] = {}
    for topic in chosen:
        topic_info = info.topics[topic]
        qos = offer_for_playback(topic_info.offered_qos_profiles)
        qos.depth = max(qos.depth, MIN_PLAYBACK_DEPTH)  # depth is no compatibility policy: the match is unchanged
        publishers[topic] = node.create_publisher(msgdefs.message_class(topic_info.type), topic, qos)
    clock_pub = node.create_publisher(Clock, CLOCK_TOPIC, QoSProfile(depth=10)) if clock_hz > 0 else None
    offset = int(info.custom_data.get("nd.log_time_offset_ns", "0") or 0)
    if wait_for_subscribers_s > 0:
        end = time.monotonic() + wait_for_subscribers_s
        while any(p.get_subscription_count() < 1 for p in publishers.values()) and time.monotonic() < end:
            session.spin_once(0.02)
    session.spin_for(delay_s)  # after the wait: the readers' side of the match completes too

    counts: Counter[str] = Counter()
    first_log: int | None = None
    start_wall = time.perf_counter()
    next_clock = start_wall

    def publish_clock(now_wall: float) -> None:
        nonlocal next_clock
        if clock_pub is None or first_log is None:
            return
        bag_time = first_log + int((now_wall - start_wall) * rate * 1e9)
        sec, nanosec = divmod(max(0, bag_time - offset), 1_000_000_000)
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = sec, nanosec
        clock_pub.publish(msg)
        next_clock = now_wall + 1.0 / clock_hz

    for message in reader.messages(chosen, log_time_order=True):
        if first_log is None:
            first_log = message.log_time_ns
            start_wall = time.perf_counter()
            next_clock = start_wall
        target = start_wall + (message.log_time_ns - first_log) / (rate * 1e9)
        while True:
            now = time.perf_counter()
            if clock_pub is not None and now >= next_clock:
                publish_clock(now)
            if now >= target:
                break
            wait = min(target, next_clock if clock_pub is not None else target) - now
            if wait > 0.002:
                time.sleep(wait - 0.001)
        publishers[message.topic].publish(message.data)
        counts[message.topic] += 1
    end = time.monotonic() + linger_s
    while time.monotonic() < end:
        if clock_pub is not None and time.perf_counter() >= next_clock:
            publish_clock(time.perf_counter())
        session.spin_once(0.01)
    return counts
