"""Lock-step bookkeeping shared by the nodes (ROS-free).

Each node answers stamp k once all of its inputs for stamp k are present. A stamp that was
already answered is answered again from the cache (the bridge re-sends a state when a
message was lost, e.g. while subscriptions were still matching), so a resend never
advances a node's internal state twice: runs stay deterministic.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any


class StampJoin:
    """Joins named input streams on their stamp (integer ns)."""

    def __init__(self, inputs: Sequence[str], max_pending: int = 256) -> None:
        self.inputs = tuple(inputs)
        self.max_pending = max_pending
        self.last_done: int | None = None
        self._pending: dict[int, dict[str, Any]] = {}

    def offer(self, name: str, stamp_ns: int, value: Any) -> str:
        """Record one input. Returns ``"ready"`` when every input of ``stamp_ns`` is present and
        the stamp is new, ``"repeat"`` when the stamp was answered already, ``"wait"`` otherwise."""
        if name not in self.inputs:
            raise KeyError(name)
        if self.last_done is not None and stamp_ns <= self.last_done:
            return "repeat" if stamp_ns == self.last_done else "wait"
        slot = self._pending.setdefault(stamp_ns, {})
        slot[name] = value
        if len(self._pending) > self.max_pending:
            del self._pending[min(self._pending)]
        return "ready" if len(slot) == len(self.inputs) else "wait"

    def take(self, stamp_ns: int) -> dict[str, Any]:
        """Inputs of ``stamp_ns``; marks it answered and drops older pending stamps."""
        slot = self._pending.pop(stamp_ns)
        self.last_done = stamp_ns
        for stamp in [s for s in self._pending if s < stamp_ns]:
            del self._pending[stamp]
        return slot


class ReplyCache:
    """The stamped messages a node sent for its last answered stamp, to send again on a repeat.

    Only messages with a ``header`` are re-sent: they are the lock-step answer, and the recorder
    and the analysis drop a repeated stamp. An unstamped diagnostic (std_msgs/Float64 ...) is timed by
    the recorder at the /clock current when it is published; re-sent after the bridge has stepped on,
    it would become a wrong sample of the next tick, so it is sent once.
    """

    def __init__(self) -> None:
        self.stamp_ns: int | None = None
        self._sends: list[tuple[Callable[[Any], None], Any]] = []

    def start(self, stamp_ns: int) -> None:
        self.stamp_ns = stamp_ns
        self._sends = []

    def send(self, publish: Callable[[Any], None], msg: Any) -> None:
        if hasattr(msg, "header"):
            self._sends.append((publish, msg))
        publish(msg)

    def replay(self) -> int:
        for publish, msg in self._sends:
            publish(msg)
        return len(self._sends)


class LockstepInputs:
    """A node's lock-step inputs: joins them by stamp, calls ``on_ready(inputs)`` once per new stamp
    (the callback answers through ``cache``), and answers a repeated stamp again from the cache."""

    def __init__(self, inputs: Sequence[str], on_ready: Callable[[dict[str, Any]], None]) -> None:
        self.join = StampJoin(inputs)
        self.cache = ReplyCache()
        self._on_ready = on_ready

    def offer(self, name: str, stamp_ns: int, value: Any) -> None:
        verdict = self.join.offer(name, stamp_ns, value)
        if verdict == "repeat":
            self.cache.replay()
        elif verdict == "ready":
            self._on_ready(self.join.take(stamp_ns))
