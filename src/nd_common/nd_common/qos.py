"""QoS profiles of the interface contract (docs/ARCHITECTURE.md, Topics)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Data topics: reliable, keep-last 10, volatile.
DATA_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: What the nodes *publish* data with: DATA_QOS, but transient-local. A reader that matches a writer
#: late (discovery is not symmetric: the recorder may see a writer before the writer sees the
#: recorder, and under load that gap can exceed any settle time) and asks for transient-local (the
#: recorder does when every writer offers it) still receives the writer's last ``depth`` messages;
#: the nodes' own volatile readers get no history, so lock-step is unchanged.
#: The writer keeps 100 samples, not 10: a reliable writer drops a sample its readers have not
#: acknowledged once ``depth`` newer ones exist, and the recorder may be up to the bridge's recorder
#: window behind (16 ticks composed), with re-sent states adding answers to a tick; with 10, a
#: 10-step Atlas walk on a loaded machine lost 1 of 240 000 /joint_commands.
PUBLISHED_WRITER_DEPTH = 100
PUBLISHED_DATA_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=PUBLISHED_WRITER_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: /clock as subscribed by the nodes (the bridge publishes it with PUBLISHED_DATA_QOS). rclpy's
#: TimeSource subscribes best-effort depth 1, which matches a reliable writer; the nodes that
#: *trigger* on /clock subscribe reliably so that a lock-step tick is never dropped.
CLOCK_QOS = DATA_QOS

#: Slow state that late joiners need (support foot, recorder readiness).
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
