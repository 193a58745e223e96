"""QoS profiles of the interface contract (DESIGN.md section 2)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Data topics: reliable, keep-last 10, volatile.
DATA_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: /clock as published by the bridge. rclpy's TimeSource subscribes best-effort depth 1,
#: which matches a reliable writer; the nodes that *trigger* on /clock subscribe reliably
#: so that a lock-step tick is never dropped.
CLOCK_QOS = DATA_QOS

#: Slow state that late joiners need (support foot, recorder readiness).
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
