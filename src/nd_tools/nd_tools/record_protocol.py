"""The recorder's side of the lock-step protocol, ROS-free, with injected time (seconds, monotonic).

- **Ready** (:func:`missing_for_ready`, :class:`ReadyGate`): the recorder says it is ready once every
  expected topic is matched, every expected node is in the graph, has announced on ``/nd/node_ready``
  that its publishers exist (a node is in the graph long before a slow constructor, such as DNN
  training, has created them) and each of its recorded publications is matched; and that stayed so
  for ``settle_s``.
- **Progress** (:class:`ProgressReporter`): the stamp of the latest recorded tick-closing message
  (``/joint_commands``), sent after ``every_n`` new ones or ``period_s`` of wall time, whichever
  comes first, and sent again every ``resend_s`` while nothing new came, so a bridge that missed a
  report is answered (the bridge uses it as backpressure: docs/ARCHITECTURE.md, "Lock-step protocol").
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field


@dataclass(frozen=True)
class GraphView:
    """What the recorder sees of the ROS graph at one moment."""

    matched_topics: frozenset[str]  # recorded topics whose subscription has a matched publisher
    present_nodes: frozenset[str]  # fully qualified node names ("/name", "/ns/name")
    announced_nodes: frozenset[str]  # fully qualified names announced on /nd/node_ready
    publications: Mapping[str, Sequence[str]] = field(default_factory=dict)  # node -> its recorded topics


def qualified(node: str) -> str:
    """``name`` or ``/ns/name`` as a fully qualified node name."""
    namespace, _, name = node.rpartition("/")
    return f"{namespace.rstrip('/')}/{name}"


def missing_for_ready(expected_topics: Collection[str], expected_nodes: Sequence[str], view: GraphView,
                      announce_topic: str) -> list[str]:
    """What keeps the recorder from being ready: unmatched topics, ``node X`` for an expected node not
    in the graph, ``node X (starting ...)`` for one that has not announced on ``announce_topic`` yet."""
    missing = [t for t in expected_topics if t not in view.matched_topics]
    for entry in expected_nodes:
        name = qualified(entry)
        if name not in view.present_nodes:
            missing.append(f"node {entry}")
        elif name not in view.announced_nodes:
            missing.append(f"node {entry} (starting: not announced on {announce_topic} yet)")
        else:
            missing += [t for t in view.publications.get(name, ()) if t not in view.matched_topics]
    return missing


class ReadyGate:
    """Ready once nothing is missing for ``settle_s`` in a row; ready stays ready."""

    def __init__(self, settle_s: float) -> None:
        self.settle_s = settle_s
        self.ready = False
        self.complete_since_s: float | None = None

    def update(self, missing: Sequence[str], now_s: float) -> bool:
        """True exactly once: the moment the recorder becomes ready."""
        if self.ready:
            return False
        if missing:
            self.complete_since_s = None
            return False
        if self.complete_since_s is None:
            self.complete_since_s = now_s
        if now_s - self.complete_since_s >= self.settle_s:
            self.ready = True
            return True
        return False


class ProgressReporter:
    """When to report which progress stamp."""

    def __init__(self, period_s: float, every_n: int, resend_s: float) -> None:
        self.period_s, self.every_n, self.resend_s = period_s, every_n, resend_s
        self.latest_ns: int | None = None
        self.sent_ns: int | None = None
        self.pending = 0  # recorded since the last report
        self.last_sent_s = float("-inf")

    def recorded(self, stamp_ns: int, now_s: float) -> int | None:
        """A tick-closing message was recorded; returns the stamp to report now, or None."""
        self.latest_ns = stamp_ns
        self.pending += 1
        if self.pending >= self.every_n or now_s - self.last_sent_s >= self.period_s:
            return self._send(now_s)
        return None

    def housekeeping(self, now_s: float) -> int | None:
        """The periodic check: report what is pending, or the latest report again after ``resend_s``."""
        since_s = now_s - self.last_sent_s
        if self.pending and since_s >= self.period_s:
            return self._send(now_s)
        if since_s >= self.resend_s:
            return self._send(now_s, again=True)
        return None

    def flush(self, now_s: float) -> int | None:
        """The latest stamp if it was not reported yet (the end of the recording)."""
        return self._send(now_s)

    def _send(self, now_s: float, again: bool = False) -> int | None:
        if self.latest_ns is None or (self.latest_ns == self.sent_ns and not again):
            return None
        self.sent_ns = self.latest_ns
        self.pending = 0
        self.last_sent_s = now_s
        return self.latest_ns
