"""rclpy QoS <-> the rosbag2 QoS records of ``nd_tools.bag_format``, and the subscription QoS
that matches a set of publishers (rosbag2's ``Rosbag2QoS::adapt_request_to_offers``)."""

from __future__ import annotations

from collections.abc import Sequence

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from nd_tools.bag_format import INFINITE_NS, QosProfile


def _ns(duration: Duration) -> int:
    return min(int(duration.nanoseconds), INFINITE_NS)


def record_from_rclpy(profile: QoSProfile) -> QosProfile:
    """The rosbag2 record of an offered (publisher) QoS as the graph reports it."""
    return QosProfile(
        history=HistoryPolicy(profile.history).name.lower(),
        depth=int(profile.depth),
        reliability=ReliabilityPolicy(profile.reliability).name.lower(),
        durability=DurabilityPolicy(profile.durability).name.lower(),
        deadline_ns=_ns(profile.deadline),
        lifespan_ns=_ns(profile.lifespan),
        liveliness=LivelinessPolicy(profile.liveliness).name.lower(),
        liveliness_lease_duration_ns=_ns(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


def request_for_offers(offers: Sequence[QosProfile], depth: int, keep_all: bool = False) -> QoSProfile:
    """Subscription QoS compatible with every offer: reliable / transient-local only when every
    publisher offers it (as rosbag2 does); keep-last ``depth``, or keep-all (a reader that never
    overwrites what it has not handed to the application: a slow reader then shows up as DDS
    "message lost" events instead of silent overwrites)."""
    reliable = bool(offers) and all(o.reliability == "reliable" for o in offers)
    latched = bool(offers) and all(o.durability == "transient_local" for o in offers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def offer_for_playback(offers: Sequence[QosProfile], default_depth: int = 10) -> QoSProfile:
    """Publisher QoS for replaying a topic: the recorded offer when all recorded publishers agree on
    the policies that affect compatibility (rosbag2's ``adapt_offer_to_recorded_offers``), else
    rosbag2's default (reliable, volatile, keep-last)."""
    if not offers:
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=default_depth)
    first = offers[0]
    same = all((o.reliability, o.durability, o.deadline_ns, o.liveliness, o.liveliness_lease_duration_ns)
               == (first.reliability, first.durability, first.deadline_ns, first.liveliness,
                   first.liveliness_lease_duration_ns) for o in offers)
    if not same:
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=default_depth)
    depth = first.depth if first.history == "keep_last" and first.depth > 0 else default_depth
    reliability = {"reliable": ReliabilityPolicy.RELIABLE, "best_effort": ReliabilityPolicy.BEST_EFFORT}.get(
        first.reliability, ReliabilityPolicy.RELIABLE)
    durability = {"transient_local": DurabilityPolicy.TRANSIENT_LOCAL, "volatile": DurabilityPolicy.VOLATILE}.get(
        first.durability, DurabilityPolicy.VOLATILE)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability, durability=durability)
