"""Who else publishes the bridge's topics (ROS-free): a second graph or a foreign publisher on the
run's ROS domain must stop the run, never mix two robots or two controllers silently.

The bridge lists each topic's publishers by node name (rclpy ``get_publishers_info_by_topic``) and
passes them here. Its own state topics (/clock, /joint_states, ...) must have exactly one publisher,
itself. The command topics may be published only by nodes of this graph, each at most once (a
second graph has nodes of the same names).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence

#: What rmw reports for a publisher whose node's discovery info has not arrived yet.
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"


def node_label(name: str, namespace: str) -> str:
    """The fully qualified node name, ``/ns/name``."""
    return f"{namespace.rstrip('/')}/{name}"


def second_state_publishers(publishers: Mapping[str, Sequence[str]]) -> str | None:
    """A message if a state topic (this bridge's own) has another publisher besides the bridge."""
    for topic, nodes in publishers.items():
        if len(nodes) > 1:
            return (f"{len(nodes)} publishers of {topic} on this ROS domain (nodes {', '.join(sorted(nodes))}; this "
                    f"bridge is one of them): a second graph or player is running on the run's ROS_DOMAIN_ID")
    return None


def foreign_command_publishers(publishers: Mapping[str, Sequence[str]], graph_nodes: Iterable[str]) -> dict[str, list[str]]:
    """Per command topic, the publishers that are not this graph's: nodes outside ``graph_nodes``
    (fully qualified or bare names; empty = any name) and graph node names seen more than once.
    Publishers whose node is not known yet are skipped (checked again later)."""
    allowed = set()
    for node in graph_nodes:
        if node:
            allowed.add(node if node.startswith("/") else f"/{node}")
    foreign: dict[str, list[str]] = {}
    for topic, nodes in publishers.items():
        counts = Counter(n for n in nodes if not n.endswith(UNKNOWN_NODE))
        bad = [f"{n} (not in this graph)" for n in sorted(counts) if allowed and n not in allowed]
        bad += [f"{n} ({c} publishers of that name: a second graph?)" for n, c in sorted(counts.items())
                if c > 1 and (not allowed or n in allowed)]
        if bad:
            foreign[topic] = bad
    return foreign


def describe_foreign(foreign: Mapping[str, Sequence[str]], graph_nodes: Iterable[str]) -> str:
    """``"node /nd_flood publishes /joint_commands, ..."`` for a message."""
    parts = [f"{', '.join(nodes)} on {topic}" for topic, nodes in foreign.items()]
    graph = ", ".join(n for n in graph_nodes if n) or "?"
    return f"a publisher other than this graph's ({graph}) is on the command topic: {'; '.join(parts)}"
