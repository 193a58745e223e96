"""Base class and process runtime of every nd_* node.

The node classes only wire ROS (parameters, topics, timing); ``run_nodes`` owns
``rclpy.init``/``shutdown``, the executor and the exit code, for one node (a process of the
graph) or for several (the composed graph, one executor).
"""

from __future__ import annotations

import json
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from nd_common.config_records import ConfigRecord
from nd_common.env import ensure_loopback_discovery
from nd_common.errors import ConfigError, NdError
from nd_common.liveness import Heartbeat, die_with_parent
from nd_common.node_config import COMMON_PARAMS, NodeParams, NoParams
from nd_common.params import Schema
from nd_common.qos import DATA_QOS, LATCHED_QOS, PUBLISHED_DATA_QOS
from nd_common.stop_signal import StopFlag, stop_on_signals
from nd_common.tick_times import TickTimes

#: Latched std_msgs/String, one writer per node: the node's fully qualified name, published once the
#: node has created every publisher and each of its required inputs (``subscribe(..., required=True)``)
#: has a matched publisher. A recorder is ready only when every node it expects has said so (a node is
#: in the graph, and looks complete, long before a slow constructor has created its publishers; and a
#: node whose subscriptions have not matched yet would miss the first realtime ticks).
NODE_READY_TOPIC = "/nd/node_ready"
#: A reader of NODE_READY_TOPIC: one sample per node, all on one (keyless) instance, so a depth-1
#: reader would keep only the last.
NODE_READY_READER_QOS = QoSProfile(depth=256, reliability=LATCHED_QOS.reliability, durability=LATCHED_QOS.durability)

#: How often a node takes messages whose executor event was missed (s).
POLL_PERIOD_S = 0.002
#: At most this many messages per drain: a publisher flooding a topic must not keep the executor in
#: one callback (its timers, e.g. the heartbeat and the realtime tick, would never run); the poll
#: timer takes the rest.
MAX_DRAIN = 64

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_CONFIG = 2


class CountedPublisher:
    """A publisher that counts what it sends (recorded count must equal published count)."""

    def __init__(self, node: NdNode, msg_type: type, topic: str, qos: QoSProfile) -> None:
        self._publisher = node.create_publisher(msg_type, topic, qos)
        self._counts = node.published
        self.topic = self._publisher.topic_name

    def publish(self, msg: Any) -> None:
        self._publisher.publish(msg)
        self._counts[self.topic] += 1

    def get_subscription_count(self) -> int:
        return self._publisher.get_subscription_count()


class NdNode(Node):
    """An rclpy node with a validated parameter snapshot, counted publishers and an exit code."""

    def __init__(self, node_name: str, config: type[ConfigRecord] = NoParams, **kwargs: Any) -> None:
        """``config``: the node's configuration record type; its parameters and the common ones are
        declared and validated once, here, and read as records (``self.config``, ``self.node_config``)."""
        super().__init__(node_name, **kwargs)
        self.schema = Schema(node_name, [*COMMON_PARAMS, *config.params()])
        snapshot = self.schema.declare(self)
        self.node_config = NodeParams.from_snapshot(snapshot)
        self.config: Any = config.from_snapshot(snapshot)
        self.lockstep = self.node_config.mode == "lockstep"
        self.published: Counter[str] = Counter()
        self.finished = False
        self.exit_code = EXIT_OK
        self._tick_times = TickTimes()
        self._drained: list[tuple[Any, Callable[[Any], None]]] = []
        self._poll_timer = None
        self.drained_messages = 0  # messages taken by the drain / poll, not by their own executor event
        self._ready_pub: CountedPublisher | None = None
        self._required_inputs: list[Any] = []  # subscriptions that must have a publisher before "ready"
        self._ready_wait_started_s: float | None = None
        self.heartbeat = Heartbeat(self.node_config.heartbeat_path, self.node_config.heartbeat_period_s)
        if self.heartbeat.path is not None:  # fires once the executor spins, i.e. after the constructor
            # wall time: a node on sim time waits, with the clock stopped, for its lock-step inputs
            self.create_timer(self.node_config.heartbeat_period_s, self.heartbeat.touch,
                              clock=RosClock(clock_type=ClockType.STEADY_TIME))
        if self.node_config.debug.start_delay_s > 0:
            time.sleep(self.node_config.debug.start_delay_s)

    @property
    def announced(self) -> bool:
        return self._ready_pub is not None

    def unmatched_inputs(self) -> list[str]:
        """The required inputs that have no matched publisher yet."""
        return [sub.topic_name for sub in self._required_inputs if sub.get_publisher_count() == 0]

    def announce_when_inputs_matched(self, now_s: float) -> bool:
        """Announce ready once every required input has a publisher, or once ``ready.inputs_timeout_s``
        has passed since the first call (warning which inputs are still unmatched); True once announced."""
        if self.announced:
            return True
        if self._ready_wait_started_s is None:
            self._ready_wait_started_s = now_s
        unmatched = self.unmatched_inputs()
        if unmatched:
            if now_s - self._ready_wait_started_s < self.node_config.ready_inputs_timeout_s:
                return False
            self.get_logger().warning(f"ready without a publisher on {', '.join(unmatched)} after "
                                      f"{self.node_config.ready_inputs_timeout_s:g} s")
        self.announce_ready()
        return True

    def announce_ready(self) -> None:
        """Say on NODE_READY_TOPIC that every publisher of this node exists (once the node is constructed
        and its required inputs matched: :meth:`announce_when_inputs_matched`)."""
        if self._ready_pub is None:
            self._ready_pub = self.counted_publisher(String, NODE_READY_TOPIC, LATCHED_QOS)
            self._ready_pub.publish(String(data=self.get_fully_qualified_name()))

    @contextmanager
    def timed(self) -> Iterator[None]:
        """Times one tick's work (the per-node cost in the stats file); a computed tick is progress
        (heartbeat) even when it keeps the executor's timers from running."""
        start = time.perf_counter()
        try:
            if self.node_config.debug.compute_delay_s > 0:
                time.sleep(self.node_config.debug.compute_delay_s)
            yield
        finally:
            self._tick_times.add(time.perf_counter() - start)
            self.heartbeat.beat()

    def timing(self) -> dict[str, Any]:
        """Compute time per tick: the run's mean / percentiles and per-window percentiles (bounded memory)."""
        return self._tick_times.summary()

    def subscribe(self, msg_type: type, topic: str, callback: Callable[[Any], None], qos: QoSProfile = DATA_QOS,
                  required: bool = False):
        """A subscription whose queue is drained after every callback and polled every
        POLL_PERIOD_S: under load the Jazzy EventsExecutor misses "new message" events and leaves
        messages in the reader's queue, which would stall a lock-step tick until the bridge re-sends.
        ``required``: the node is not ready (NODE_READY_TOPIC) before this input has a publisher."""

        def drained(msg: Any) -> None:
            callback(msg)
            self._drain(subscription, callback)

        subscription = self.create_subscription(msg_type, topic, drained, qos)
        self._drained.append((subscription, callback))
        if required:
            self._required_inputs.append(subscription)
        if self._poll_timer is None:
            self._poll_timer = self.create_timer(POLL_PERIOD_S, self._poll)
        return subscription

    def _drain(self, subscription, callback: Callable[[Any], None]) -> None:
        for _ in range(MAX_DRAIN):
            if self.finished:
                return
            taken = subscription.handle.take_message(subscription.msg_type, subscription.raw)
            if taken is None:
                return
            self.drained_messages += 1
            callback(taken[0])

    def _poll(self) -> None:
        for subscription, callback in self._drained:
            self._drain(subscription, callback)

    def counted_publisher(self, msg_type: type, topic: str, qos: QoSProfile = PUBLISHED_DATA_QOS) -> CountedPublisher:
        return CountedPublisher(self, msg_type, topic, qos)

    def finish(self, exit_code: int = EXIT_OK, reason: str = "") -> None:
        """Ask the runtime to stop this process after the current callback."""
        if reason:
            log = self.get_logger().error if exit_code else self.get_logger().info
            log(reason)
        self.finished = True
        self.exit_code = max(self.exit_code, exit_code)

    def on_shutdown(self) -> None:
        """Release resources (close files, disconnect the simulator); called once."""

    def statistics(self) -> dict[str, Any]:
        """Node-specific figures for the stats file; subclasses extend it."""
        return {}

    def write_stats(self) -> None:
        path = self.node_config.stats_path
        if not path:
            return
        payload = {"node": self.get_name(), "exit_code": self.exit_code, "published": dict(self.published),
                   "drained_messages": self.drained_messages, **self.timing(), **self.statistics()}
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            Path(path).write_text(json.dumps(payload, indent=2, default=float))
        except OSError as error:  # e.g. the disk is full: say so, finish the shutdown anyway
            print(f"[{self.get_name()}] cannot write the statistics to {path}: {error.strerror}", file=sys.stderr,
                  flush=True)


def make_executor():
    """The EventsExecutor: about 6x faster per lock-step hop than SingleThreadedExecutor.

    Its blocking ``spin()`` does not deliver messages from other processes in the Jazzy
    wheels, so ``run_nodes`` drives it with ``spin_once``.
    """
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def run_nodes(factories: Sequence[Callable[[], NdNode]], args: Sequence[str] | None = None) -> int:
    """Create the nodes, spin them on one executor until one finishes or a signal arrives,
    write their statistics, and return the process exit code."""
    ensure_loopback_discovery()
    die_with_parent()  # never outlive the orchestrator (nd_tools.child_process)
    rclpy.init(args=list(args) if args is not None else sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list[NdNode] = []
    exit_code = EXIT_OK
    stop = StopFlag()
    try:
        for factory in factories:  # a stop signal here interrupts the construction (KeyboardInterrupt)
            nodes.append(factory())
        executor = make_executor()
        # from the first callback on, SIGINT/SIGTERM only set a flag that the loop checks between
        # callbacks: a stop never lands between a publish and its count
        with stop_on_signals(stop):
            for node in nodes:
                executor.add_node(node)
            waiting = list(nodes)  # until each has said it is ready (its required inputs matched)
            while rclpy.ok() and not stop.requested and not any(node.finished for node in nodes):
                if waiting:
                    now_s = time.monotonic()
                    waiting = [node for node in waiting if not node.announce_when_inputs_matched(now_s)]
                executor.spin_once(timeout_sec=0.01 if waiting else 0.05)
    except NdError as error:
        failed = factories[len(nodes)] if len(nodes) < len(factories) else None
        name = getattr(failed, "node_name", None) or (nodes[-1].get_name() if nodes else "node")
        print(f"[{name}] error: {error}", file=sys.stderr, flush=True)
        exit_code = EXIT_CONFIG if isinstance(error, ConfigError) else EXIT_FAILURE
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            exit_code = finish_node(node, exit_code)
        rclpy.try_shutdown()
    return exit_code


def finish_node(node: NdNode, exit_code: int, error_label: str = "shutdown error",
                before_destroy: Callable[[], None] | None = None) -> int:
    """The end of a node's process: its own exit code folded in, ``on_shutdown`` (a failure there is
    reported and makes the exit code non-zero), its statistics written, the node destroyed."""
    node.heartbeat.stopping()  # a supervisor allows a stopping process its shutdown time
    exit_code = max(exit_code, node.exit_code)
    try:
        node.on_shutdown()
    except Exception as error:
        print(f"[{node.get_name()}] {error_label}: {error}", file=sys.stderr, flush=True)
        exit_code = max(exit_code, EXIT_FAILURE)
    node.write_stats()
    if before_destroy is not None:
        before_destroy()
    node.destroy_node()
    return exit_code


def main_for(node_class: Callable[[], NdNode]) -> None:
    """Entry point body for a one-node process."""
    sys.exit(run_nodes([node_class]))
