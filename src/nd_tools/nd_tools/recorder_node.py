"""``nd_recorder``: records the topics of a run, raw (serialized CDR, never re-serialized), into a
rosbag2 bag (``nd_tools.bag_writer``).

Topic selection: an explicit ``topics`` list and/or a ``regex`` (``re.search``, as rosbag2's
``--regex``), or every discovered topic when both are empty; ``exclude_regex`` removes topics;
``expected_topics`` are always recorded; ``expected_nodes`` names nodes whose every publication must be
matched before ready. Hidden topics (a ``/_`` segment) and the recorder's own
``ready_topic`` / ``progress_topic`` are skipped. Topics are re-discovered periodically, so late
publishers are recorded too; a topic is subscribed once it has a publisher, with the QoS that
matches every publisher (reliable / transient-local only if all offer it) and a keep-all reader queue.

Lock-step protocol with the orchestrator and the bridge:

- ``ready_topic`` (std_msgs/Bool, reliable + transient-local depth 1): published once every
  ``expected_topics`` entry has a subscription with at least one matched publisher, and every
  ``expected_nodes`` entry has announced on ``/nd/node_ready`` that its publishers exist (a node is
  in the graph long before a slow constructor, e.g. DNN training, has created them) and each of its
  publications is matched; plus ``ready_settle_s``. The bridge waits for it before its first step.
  The nodes publish data transient-local and the recorder asks for it, so a message sent before the
  *writer's* side of a match completed (discovery is not symmetric) is still delivered.
- ``progress_topic`` (rosgraph_msgs/Clock, reliable, transient-local keep-last 1): the header stamp
  of the latest ``progress_stamp_topic`` message received (``/joint_commands``, the last message of
  a lock-step tick), at most every ``progress_period_s`` of wall time or every ``progress_every_n``
  of those messages, again every ``progress_resend_s`` while nothing new came (so a bridge waiting
  on a report it missed is answered), and once more at the end. The bridge uses it as backpressure.

Times written to the bag: with a ``/clock`` topic recorded ("sim" clock), log time = a fixed
epoch offset (the wall-clock time the recorder started, ns) + the message's own header stamp for
types that start with a std_msgs/Header (or the clock value for /clock); the unstamped types (the
std_msgs/Float64 diagnostics, markers), and stamped messages whose stamp is a wall-clock time
(``/rosout`` of a node without sim time; a stamp of 3 years or more), get the sim time of the /clock that was the latest one
*published* when they were published (matched by the DDS source timestamps, so it does not depend
on the order in which the recorder happens to take messages of different topics). Publish time =
the header stamp where the type has one, else the log time. Without /clock ("wall" clock): log
time = the DDS receive time. The offset is stored in the bag's ``custom_data``
(``nd.log_time_offset_ns``), so sim time = log time - offset.

Data path: the subscriptions belong to a second node that no executor runs; the recorder takes
their messages itself (``take_all``), with their DDS message info, and waits for more in an rcl
wait set on them. (The Jazzy EventsExecutor cannot pass message info to a callback, and under load it misses
"new message" events, which left messages in a reader's queue.) The node itself runs on an
EventsExecutor for its timers and publishers.

On SIGINT/SIGTERM (or when the ROS context shuts down, or after ``duration_s``) the recorder keeps
taking messages until the graph is quiet for ``drain_quiet_s``, then finalises the bag (summary,
indexes, metadata.yaml) and writes its statistics (``recorded``, ``lost``) to ``stats_path`` and
stdout. After a SIGKILL the file is readable up to its last closed chunk (see ``bag_writer``). When
the bag cannot be written (disk full, file size limit) the recorder says so, stops, and exits with
an error: the file is readable up to its last complete chunk.
"""

from __future__ import annotations

import bisect
import faulthandler
import re
import signal
import struct
import sys
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import rclpy
from rclpy.event_handler import QoSSubscriptionEventType, SubscriptionEventCallbacks, UnsupportedEventTypeError
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, String

from nd_common.config_records import ConfigRecord, setting
from nd_common.env import ensure_loopback_discovery
from nd_common.errors import ConfigError, NdError
from nd_common.fastdds import use_project_profile
from nd_common.liveness import die_with_parent
from nd_common.node import (
    EXIT_CONFIG,
    EXIT_FAILURE,
    EXIT_OK,
    NODE_READY_READER_QOS,
    NODE_READY_TOPIC,
    NdNode,
    finish_node,
)
from nd_common.qos import LATCHED_QOS
from nd_common.stop_signal import StopFlag, stop_on_signals
from nd_tools import msgdefs
from nd_tools.bag_format import DEFAULT_CHUNK_SIZE_BYTES, BagError, stamp_ns_from_cdr
from nd_tools.bag_writer import BagSummary, BagWriteError, BagWriter
from nd_tools.record_protocol import GraphView, ProgressReporter, ReadyGate, missing_for_ready, qualified
from nd_tools.ros_qos import record_from_rclpy, request_for_offers

CLOCK_TOPIC = "/clock"
#: Published by every node; recorded, but not waited for.
_GRAPH_TOPICS = frozenset({"/rosout", "/parameter_events"})
NODE_NAME = "nd_recorder"

def _names_a_folder(value: str) -> str | None:
    return None if value else "must name the bag folder to create"


@dataclass(frozen=True)
class RecorderConfig(ConfigRecord):
    """The recorder node's configuration (``nd record``; ``nd run`` sets it)."""

    output_dir: str = setting("", "the bag folder to create (must not exist, or be empty)", check=_names_a_folder,
                              required=True)
    topics: tuple[str, ...] = setting([], "topics to record; empty together with an empty regex = every discovered "
                                      "topic", kind="str[]")
    regex: str = setting("", "also record topics matching this regular expression (re.search)")
    exclude_regex: str = setting("", "do not record topics matching this regular expression (re.search)")
    expected_topics: tuple[str, ...] = setting([], "topics that must have a matched publisher before ready is "
                                               "published; always recorded", kind="str[]")
    expected_nodes: tuple[str, ...] = setting([], "nodes whose every recorded publication must have a matched "
                                              "publisher before ready is published (node name, or /namespace/name)",
                                              kind="str[]")
    compression: str = setting("none", "MCAP chunk compression", choices=("none", "zstd"))
    chunk_size_bytes: int = setting(DEFAULT_CHUNK_SIZE_BYTES, "close an MCAP chunk when it reaches this size", minimum=1)
    max_chunk_interval_s: float = setting(1.0, "close an MCAP chunk at least this often (wall time): what a SIGKILL "
                                          "can lose", minimum=0.01)
    ready_topic: str = setting("/nd_record/ready", "std_msgs/Bool latched: the recorder matched every expected topic")
    progress_topic: str = setting("/nd_record/progress", "rosgraph_msgs/Clock: stamp of the latest "
                                  "progress_stamp_topic message recorded")
    progress_stamp_topic: str = setting("/joint_commands", "the topic whose header stamps the progress reports")
    progress_period_s: float = setting(0.02, "publish progress at most this often (wall time)", minimum=0.0)
    progress_every_n: int = setting(1, "... or after this many progress_stamp_topic messages (keep it below the "
                                    "bridge's recorder window)", minimum=1)
    progress_resend_s: float = setting(0.25, "publish the latest progress again after this long without a new one "
                                       "(wall time)", minimum=0.01)
    ready_settle_s: float = setting(0.3, "wait after matching the expected topics before publishing ready", minimum=0.0)
    discovery_period_s: float = setting(0.5, "re-discover topics this often once ready (wall time)", minimum=0.01)
    queue_depth: int = setting(0, "reader history depth of every subscription; 0 = keep all (never overwrite a "
                               "message not yet recorded: a recorder that falls behind shows as DDS lost messages, "
                               "never silently)", minimum=0)
    include_hidden_topics: bool = setting(False, "also record hidden topics (a segment starting with '_')")
    duration_s: float = setting(0.0, "stop by itself after this many wall seconds once ready (0: run until stopped)",
                                minimum=0.0)
    drain_quiet_s: float = setting(0.2, "at shutdown, keep taking messages until none arrived for this long", minimum=0.0)
    drain_max_s: float = setting(2.0, "... but no longer than this", minimum=0.0)
    batch_s: float = setting(0.001, "after a wake-up, wait this long for more messages before taking them (fewer "
                             "wake-ups; keep it well below the bridge's recorder window)", minimum=0.0)
    pending_timeout_s: float = setting(1.0, "an unstamped message waits at most this long (wall time) for the /clock "
                                       "that tells its sim time", minimum=0.0)


_CLOCK_CDR = struct.Struct("<BBBBiI")
#: A header stamp at or above this (about 3 years) is a wall-clock time, not a simulation time.
ABSOLUTE_STAMP_NS = 10**17


def _ignore(_msg: Any) -> None:
    """Callback of the data subscriptions, which no executor runs (take_all takes their data)."""


@dataclass
class _Entry:
    topic: str
    subscription: Any
    handler: Any
    lost_event: Any


def _hidden(topic: str) -> bool:
    return any(part.startswith("_") for part in topic.split("/") if part)


class RecorderNode(NdNode):
    """Subscribes raw to the selected topics and writes every message to a BagWriter."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, RecorderConfig, **kwargs)
        p: RecorderConfig = self.config
        try:
            self._regex = re.compile(p.regex) if p.regex else None
            self._exclude = re.compile(p.exclude_regex) if p.exclude_regex else None
        except re.error as error:
            raise ConfigError(f"{NODE_NAME}.regex", f"not a regular expression: {error}") from error
        self._explicit = set(p.topics)
        self._expected = list(dict.fromkeys(p.expected_topics))
        for topic in self._expected:
            if self._exclude is not None and self._exclude.search(topic):
                raise ConfigError(f"{NODE_NAME}.expected_topics", f"{topic} is excluded by exclude_regex")
        self._own_topics = {p.ready_topic, p.progress_topic}
        self.log_time_offset_ns = time.time_ns()
        self.writer = BagWriter(Path(p.output_dir), compression=p.compression,
                                chunk_size_bytes=p.chunk_size_bytes, max_chunk_interval_s=p.max_chunk_interval_s,
                                custom_data={"nd.log_time_offset_ns": str(self.log_time_offset_ns),
                                             "nd.recorder": "nd_tools.recorder_node"})
        self._sim_clock = False
        self.received: Counter[str] = Counter()
        self.lost: Counter[str] = Counter()
        self._recorded_subs: dict[str, Any] = {}
        self._entries: list[_Entry] = []
        self._wait_set: Any = None
        self.last_spin = 0.0
        self._wait_set_size = 0
        self._pending: list[tuple[int, float, int, bytes, int, int | None]] = []
        self._clock_source_ns: list[int] = []
        self._clock_stamp_ns: list[int] = []
        self._data_node = Node(f"{NODE_NAME}_data", context=self.context, start_parameter_services=False,
                               enable_rosout=False)
        self._skipped: set[str] = set()
        self._last_message_wall = time.monotonic()
        self.progress = ProgressReporter(p.progress_period_s, p.progress_every_n, p.progress_resend_s)
        self.summary: BagSummary | None = None
        self.ready_gate = ReadyGate(p.ready_settle_s)
        self._last_waiting_log = time.monotonic()
        self._started_wall = time.monotonic()
        self._ready_wall: float | None = None
        self._ready_cpu: float | None = None
        self._ready_pub = self.create_publisher(Bool, p.ready_topic, LATCHED_QOS)
        self._progress_pub = self.create_publisher(Clock, p.progress_topic, LATCHED_QOS)
        self.announced_nodes: set[str] = set()
        self.create_subscription(String, NODE_READY_TOPIC, self._on_node_ready, NODE_READY_READER_QOS)
        self._discovery_timer = self.create_timer(0.05, self._discover_and_check)
        self._slow_timer = self.create_timer(0.1, self._housekeeping)
        self._discover_and_check()

    # -- topic discovery ------------------------------------------------------------------------

    def wants(self, topic: str) -> bool:
        if topic in self._own_topics:
            return False
        if topic in self._expected:
            return True
        if self._exclude is not None and self._exclude.search(topic):
            return False
        if _hidden(topic) and not self.config.include_hidden_topics and topic not in self._explicit:
            return False
        if not self._explicit and self._regex is None:
            return True
        return topic in self._explicit or (self._regex is not None and self._regex.search(topic) is not None)

    def _discover_and_check(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded_subs or topic in self._skipped or not self.wants(topic):
                continue
            if len(types) != 1:
                self.get_logger().warning(f"not recording {topic}: it has several types {types}")
                self._skipped.add(topic)
                continue
            self._subscribe(topic, types[0])
        if not self.ready:
            self._check_ready()

    def _subscribe(self, topic: str, type_name: str) -> None:
        publishers = self.get_publishers_info_by_topic(topic)
        if not publishers:
            return  # known from a subscriber only; subscribe once somebody offers it
        offers = [record_from_rclpy(i.qos_profile) for i in publishers]
        try:
            msg_class = msgdefs.message_class(type_name)
            channel_id = self.writer.add_topic(topic, type_name, offers)
        except BagError as error:
            self.get_logger().warning(f"not recording {topic}: {error}")
            self._skipped.add(topic)
            return
        qos = request_for_offers(offers, self.config.queue_depth, keep_all=self.config.queue_depth == 0)
        if topic == CLOCK_TOPIC:
            self._sim_clock = True
        # The data node is in no executor: only take_all() takes its messages (with their info).
        sub = self._data_node.create_subscription(msg_class, topic, _ignore, qos, raw=True,
                                                  event_callbacks=SubscriptionEventCallbacks(use_default_callbacks=False))
        lost_event = None
        try:
            with sub.handle:
                lost_event = _rclpy.EventHandle(sub.handle, QoSSubscriptionEventType.RCL_SUBSCRIPTION_MESSAGE_LOST)
        except UnsupportedEventTypeError:
            self.get_logger().warning(f"the RMW does not report lost messages on {topic}")
        self._recorded_subs[topic] = sub
        self._entries.append(_Entry(topic, sub, self._make_handler(topic, channel_id, msgdefs.has_leading_stamp(type_name)),
                                    lost_event))
        self.get_logger().debug(f"recording {topic} [{type_name}]")

    def _make_handler(self, topic: str, channel_id: int, stamped: bool):
        write = self.writer.write
        received = self.received
        pending = self._pending
        offset = self.log_time_offset_ns
        is_clock = topic == CLOCK_TOPIC
        is_progress = topic == self.config.progress_stamp_topic

        def on_message(data: bytes, info: dict) -> None:
            count = received[topic] + 1
            received[topic] = count
            sequence = info.get("publication_sequence_number") or count
            if not self._sim_clock:
                now = info.get("received_timestamp") or time.time_ns()
                write(channel_id, data, now, stamp_ns_from_cdr(data) if stamped else now, sequence)
            elif stamped and (stamp := stamp_ns_from_cdr(data)) < ABSOLUTE_STAMP_NS:
                if is_clock:
                    self._clock_source_ns.append(info.get("source_timestamp") or time.time_ns())
                    self._clock_stamp_ns.append(stamp)
                write(channel_id, data, offset + stamp, stamp, sequence)
                if is_progress:
                    self._send_progress(self.progress.recorded(stamp, time.monotonic()))
            else:
                # unstamped, or stamped with a wall-clock time (e.g. /rosout of a node without use_sim_time):
                # timed by the /clock that was current when it was published (see resolve_pending)
                pending.append((info.get("source_timestamp") or time.time_ns(), time.monotonic(), channel_id, data,
                                sequence, stamp_ns_from_cdr(data) if stamped else None))

        return on_message

    def wait_for_data(self, timeout_s: float) -> None:
        """Block until a data subscription has a message, or ``timeout_s``."""
        if not self._entries:
            time.sleep(timeout_s)
            return
        if self._wait_set is None or self._wait_set_size != len(self._entries):
            self._wait_set = _rclpy.WaitSet(len(self._entries), 0, 0, 0, 0, 0, self.context.handle)
            self._wait_set_size = len(self._entries)
        wait_set = self._wait_set
        wait_set.clear_entities()
        for entry in self._entries:  # subscriptions are only destroyed after the loop has ended
            wait_set.add_subscription(entry.subscription.handle)
        wait_set.wait(int(timeout_s * 1e9))

    def take_all(self) -> int:
        """Take every message the subscriptions hold (in topic order) and record it."""
        taken = 0
        for entry in self._entries:
            sub = entry.subscription
            while True:
                try:
                    with sub.handle:
                        result = sub.handle.take_message(sub.msg_type, True)
                except Exception:  # the subscription is being destroyed at shutdown
                    break
                if result is None:
                    break
                entry.handler(result[0], result[1] or {})
                taken += 1
                self.heartbeat.beat()  # recording is progress, even when a busy graph keeps the timers waiting
        if taken:
            self._last_message_wall = time.monotonic()
        if self._pending:
            self.resolve_pending()
        return taken

    def resolve_pending(self, force: bool = False) -> None:
        """Write the unstamped messages whose /clock is known: a message published at source time s
        belongs to the latest /clock published at or before s. It is known once a later /clock was
        taken (one writer's messages arrive in order), after ``pending_timeout_s``, or at shutdown."""
        if not self._pending:
            return
        clocks = self._clock_source_ns
        latest = clocks[-1] if clocks else None
        now = time.monotonic()
        timeout = self.config.pending_timeout_s
        keep = []
        for item in self._pending:
            source_ns, taken_at, channel_id, data, sequence, publish_ns = item
            if force or (latest is not None and source_ns < latest) or now - taken_at >= timeout:
                index = bisect.bisect_right(clocks, source_ns) - 1
                sim_ns = self._clock_stamp_ns[index] if index >= 0 else 0
                self.writer.write(channel_id, data, self.log_time_offset_ns + sim_ns, publish_ns, sequence)
            else:
                keep.append(item)
        self._pending[:] = keep
        if len(clocks) > 20000:  # nothing pending is that old
            del clocks[:10000]
            del self._clock_stamp_ns[:10000]

    def poll_lost(self) -> None:
        for entry in self._entries:
            if entry.lost_event is None:
                continue
            try:
                with entry.lost_event:
                    status = entry.lost_event.take_event()
            except Exception:
                continue
            self._on_lost(entry.topic, status)

    def _on_lost(self, topic: str, info: Any) -> None:
        change = int(getattr(info, "total_count_change", 0) or 0)
        if change:
            self.lost[topic] += change
            self.get_logger().warning(f"DDS reports {change} message(s) lost on {topic}")

    # -- ready / progress -----------------------------------------------------------------------

    def _on_node_ready(self, msg: String) -> None:
        self.announced_nodes.add(msg.data)

    def _matched(self, topic: str) -> bool:
        sub = self._recorded_subs.get(topic)
        return sub is not None and sub.get_publisher_count() >= 1

    def graph_view(self) -> GraphView:
        """The matched topics and, with ``expected_nodes``, the nodes present and announced and the
        recorded publications of the expected ones, as the ready check needs them."""
        matched = frozenset(t for t in self._recorded_subs if self._matched(t))
        if not self.config.expected_nodes:
            return GraphView(matched, frozenset(), frozenset())
        present = frozenset(f"{ns.rstrip('/')}/{name}" for name, ns in self.get_node_names_and_namespaces())
        publications: dict[str, list[str]] = {}
        for entry in self.config.expected_nodes:
            name = qualified(entry)
            if name in present and name in self.announced_nodes:
                namespace, _, bare = name.rpartition("/")
                publications[name] = [t for t, _types in self.get_publisher_names_and_types_by_node(bare, namespace or "/")
                                      if t not in _GRAPH_TOPICS and self.wants(t)]
        return GraphView(matched, present, frozenset(self.announced_nodes), publications)

    def unmatched_expected(self) -> list[str]:
        """Expected topics (and topics of expected nodes) not matched yet, and expected nodes not
        in the graph or not announced yet."""
        return missing_for_ready(self._expected, self.config.expected_nodes, self.graph_view(), NODE_READY_TOPIC)

    @property
    def ready(self) -> bool:
        return self.ready_gate.ready

    def _check_ready(self) -> None:
        now = time.monotonic()
        missing = self.unmatched_expected()
        if missing and now - self._last_waiting_log >= 5.0:
            self._last_waiting_log = now
            self.get_logger().info(f"waiting for publishers of: {', '.join(missing)}")
        if self.ready_gate.update(missing, now):
            self._ready_wall = now
            self._ready_cpu = time.process_time()
            self._ready_pub.publish(Bool(data=True))
            self._discovery_timer.cancel()
            self._discovery_timer = self.create_timer(self.config.discovery_period_s, self._discover_and_check)
            self.get_logger().info(f"ready: recording {len(self._recorded_subs)} topics into {self.writer.bag_dir}")

    def _send_progress(self, stamp_ns: int | None) -> None:
        """Report a recorded progress stamp (None: nothing to report now)."""
        if stamp_ns is None:
            return
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        # rosgraph_msgs/Clock serialized by hand (CDR little endian: header, int32 sec, uint32 nanosec):
        # half the CPU of publishing a message object
        self._progress_pub.publish(_CLOCK_CDR.pack(0, 1, 0, 0, sec, nanosec))

    def _housekeeping(self) -> None:
        self.poll_lost()
        self.resolve_pending()
        self.writer.flush_if_due()
        self._send_progress(self.progress.housekeeping(time.monotonic()))
        duration = self.config.duration_s
        if duration > 0 and self._ready_wall is not None and time.monotonic() - self._ready_wall >= duration:
            self.finish(EXIT_OK, f"recorded for {duration:g} s")

    @property
    def quiet_for_s(self) -> float:
        return time.monotonic() - self._last_message_wall

    # -- shutdown -------------------------------------------------------------------------------

    def on_shutdown(self) -> None:
        if self.summary is None and not self.writer.closed:
            self.resolve_pending(force=True)
            self.poll_lost()
            self.summary = self.writer.close()
        self._data_node.destroy_node()

    def statistics(self) -> dict[str, Any]:
        recorded = self.writer.counts()
        elapsed = time.monotonic() - self._started_wall
        return {
            "bag_path": str(self.writer.bag_dir),
            "mcap_path": str(self.writer.mcap_path),
            "recorded": recorded,
            "lost": {topic: int(self.lost.get(topic, 0)) for topic in recorded},
            "lost_total": int(sum(self.lost.values())),
            "message_count": int(sum(recorded.values())),
            "clock": "sim" if self._sim_clock else "wall",
            "log_time_offset_ns": self.log_time_offset_ns,
            "finished_cleanly": self.writer.finished,
            "ready_after_s": None if self._ready_wall is None else self._ready_wall - self._started_wall,
            "wall_time_s": elapsed,
            "cpu_time_s": time.process_time(),
            "cpu_time_since_ready_s": None if self._ready_cpu is None else time.process_time() - self._ready_cpu,
        }

    def report_lines(self) -> list[str]:
        stats = self.statistics()
        lines = [f"recorded {stats['message_count']} messages on {len(stats['recorded'])} topics into "
                 f"{stats['bag_path']} (lost: {stats['lost_total']})"]
        width = max((len(t) for t in stats["recorded"]), default=5)
        for topic, count in sorted(stats["recorded"].items()):
            lines.append(f"  {topic:<{width}}  {count:>8}  lost {stats['lost'][topic]}")
        return lines


# ---------------------------------------------------------------------------------------------
# Process runtime


def overrides_from_mapping(values: Mapping[str, Any]) -> list[Parameter]:
    """rclpy parameter overrides from plain values (lists are string arrays, as every list
    parameter of the recorder is)."""
    result = []
    for name, value in values.items():
        if isinstance(value, (list, tuple)):
            result.append(Parameter(name, Parameter.Type.STRING_ARRAY, [str(v) for v in value]))
        else:
            result.append(Parameter(name, value=value))
    return result


def run_recorder(args: Sequence[str] | None = None, overrides: Mapping[str, Any] | None = None,
                 install_signal_handlers: bool = True, quiet: bool = False) -> int:
    """Run one recorder until SIGINT/SIGTERM, ``duration_s`` or the end of the ROS context; finalise
    the bag, write the statistics, print the counts. Returns the process exit code."""
    ensure_loopback_discovery()
    die_with_parent()  # never outlive the orchestrator (nd_tools.child_process)
    use_project_profile()
    stop = StopFlag()
    if install_signal_handlers:
        faulthandler.register(signal.SIGUSR1)  # `kill -USR1 <pid>` prints where a stuck recorder is
    context = rclpy.Context()
    rclpy.init(args=list(args) if args is not None else sys.argv, context=context,
               signal_handler_options=SignalHandlerOptions.NO)
    with stop_on_signals(stop, install=install_signal_handlers):
        return _record(context, stop, overrides, quiet)


def _record(context: Any, stop: StopFlag, overrides: Mapping[str, Any] | None, quiet: bool) -> int:
    """The recorder's life inside run_recorder: create, spin until a stop, drain, finalise."""
    node: RecorderNode | None = None
    exit_code = EXIT_OK
    failure = ""  # printed last, after the counts: the line a supervisor shows from the log's tail
    try:
        node = RecorderNode(context=context, parameter_overrides=overrides_from_mapping(overrides or {}))
        executor = EventsExecutor(context=context)
        executor.add_node(node)
        while context.ok() and not node.finished and not stop.requested:
            _step(executor, node)
        _drain(executor, node, context)
        node._send_progress(node.progress.flush(time.monotonic()))
    except BagWriteError as error:
        failure = (f"[{NODE_NAME}] error: {error}: recording stopped; the bag holds every message up to its last "
                   f"complete chunk (`nd info` recovers them)")
        if node is not None:
            node.writer.abandon()
        exit_code = EXIT_FAILURE
    except NdError as error:
        print(f"[{NODE_NAME}] error: {error}", file=sys.stderr, flush=True)
        exit_code = EXIT_CONFIG if isinstance(error, ConfigError) else EXIT_FAILURE
    except KeyboardInterrupt:
        pass
    finally:
        if node is not None:
            report = None if quiet else (lambda: print("\n".join(node.report_lines()), flush=True))
            exit_code = finish_node(node, exit_code, "error while finalising the bag", report)
        rclpy.try_shutdown(context=context)
        if failure:
            print(failure, file=sys.stderr, flush=True)
    return exit_code


def _step(executor: Any, node: RecorderNode) -> None:
    """Take the data, then serve the node's timers (discovery, progress, housekeeping). With nothing
    to take, block in an rcl wait set on the data subscriptions (at most 10 ms, so the timers stay
    on time): no CPU while the graph is idle, an immediate wake-up when a message arrives."""
    if not node.take_all():
        node.wait_for_data(0.01)
        time.sleep(node.config.batch_s)  # let the rest of the tick arrive: one wake-up per tick, not per message
    now = time.monotonic()
    if now - node.last_spin >= 0.005:  # the node's timers run every 50 ms or slower
        node.last_spin = now
        executor.spin_once(timeout_sec=0.0)


def _drain(executor: Any, node: RecorderNode, context: rclpy.Context) -> None:
    """Take what is still queued after a stop request, until quiet (bounded)."""
    quiet_s = node.config.drain_quiet_s
    deadline = time.monotonic() + node.config.drain_max_s
    while context.ok() and node.quiet_for_s < quiet_s and time.monotonic() < deadline:
        _step(executor, node)
    node.take_all()


def main() -> None:
    sys.exit(run_recorder())


if __name__ == "__main__":
    main()
