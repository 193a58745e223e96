"""Write a rosbag2 (Jazzy) bag: one chunked MCAP file in rosbag2_storage_mcap's layout plus
``metadata.yaml`` beside it (ROS-free; the recorder node feeds it serialized CDR bytes).

Layout (see ``nd_tools.bag_format``): header profile ``ros2``; one schema per message type
(``pkg/msg/Type``, encoding ``ros2msg``, data = the complete message definition of
``nd_tools.msgdefs``); one channel per topic (message encoding ``cdr``, metadata
``offered_qos_profiles`` and ``topic_type_hash``); chunks (optionally zstd) with message indexes,
chunk indexes, statistics and summary offsets; at close a ``rosbag2`` metadata record
(``serialized_metadata``, ``ROS_DISTRO``) and ``metadata.yaml``.

Crash safety: every closed chunk is handed to the operating system at once (the file is written
unbuffered), and a chunk is closed when it reaches ``chunk_size_bytes`` or when ``flush_if_due``
finds it older than ``max_chunk_interval_s``. A process killed with SIGKILL therefore leaves a
file that is readable up to its last closed chunk (no summary, no footer, no metadata.yaml);
``nd_tools.bag_reader`` reads it and reports ``finished_cleanly = False``. A write that fails (the
disk is full, the file size limit is reached) raises ``BagWriteError`` after cutting the file back to
the end of the last complete write, so the file stays readable up to there; ``abandon`` then closes it.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from mcap.writer import CompressionType, IndexType, Writer

from nd_tools import msgdefs
from nd_tools.bag_format import (
    DEFAULT_CHUNK_SIZE_BYTES,
    MESSAGE_ENCODING,
    METADATA_FILENAME,
    METADATA_RECORD_NAME,
    PROFILE,
    QOS_METADATA_KEY,
    ROS_DISTRO,
    ROS_DISTRO_KEY,
    SCHEMA_ENCODING,
    SERIALIZED_METADATA_KEY,
    TYPE_HASH_METADATA_KEY,
    BagError,
    BagMetadata,
    QosProfile,
    TopicRecordInfo,
    qos_profiles_yaml,
)

try:
    from importlib.metadata import version as _version

    _MCAP_VERSION = _version("mcap")
except Exception:  # pragma: no cover - metadata missing in odd installs
    _MCAP_VERSION = "unknown"

#: The MCAP header's library string (rosbag2 writes "libmcap <version>").
LIBRARY = f"nd_tools bag_writer 0.1.0 (rosbag2_storage_mcap layout; mcap-python {_MCAP_VERSION})"
COMPRESSIONS = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD}


class BagWriteError(BagError):
    """The bag file cannot be written any more (no space left, file too large, I/O error)."""


class _UnbufferedSink:
    """The file object the mcap Writer writes to: every write goes to the OS immediately, so a
    closed chunk survives a SIGKILL of the writing process."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._position = 0

    def write(self, data: bytes | bytearray | memoryview) -> int:
        view = memoryview(data)
        try:
            while view:
                written = os.write(self._fd, view)
                view = view[written:]
        except OSError as error:
            with contextlib.suppress(OSError):  # drop the part of this write that made it: the file ends with a whole record
                os.ftruncate(self._fd, self._position)
            raise BagWriteError(f"cannot write the bag: {error.strerror} (errno {error.errno})",
                                path=str(self.path), bytes_written=self._position) from error
        self._position += len(data)
        return len(data)

    def tell(self) -> int:
        return self._position

    def flush(self) -> None:
        """Nothing is buffered here."""

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


@dataclass
class _Topic:
    info: TopicRecordInfo
    channel_id: int


@dataclass(frozen=True)
class BagSummary:
    """What a closed bag holds (also what metadata.yaml says)."""

    bag_dir: Path
    mcap_path: Path
    message_count: int
    counts: dict[str, int]
    starting_time_ns: int
    duration_ns: int


class BagWriter:
    """A rosbag2 bag folder being written: ``add_topic`` once per topic, then ``write`` raw CDR."""

    def __init__(self, bag_dir: str | Path, *, compression: str = "none",
                 chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES, max_chunk_interval_s: float = 1.0,
                 custom_data: Mapping[str, str] | None = None, ros_distro: str = ROS_DISTRO) -> None:
        if compression not in COMPRESSIONS:
            raise BagError("unknown compression", compression=compression, allowed=sorted(COMPRESSIONS))
        if chunk_size_bytes < 1:
            raise BagError("chunk_size_bytes must be positive", chunk_size_bytes=chunk_size_bytes)
        self.bag_dir = Path(bag_dir)
        if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
            raise BagError("output bag folder exists and is not empty", path=str(self.bag_dir))
        try:
            self.bag_dir.mkdir(parents=True, exist_ok=True)
            self.mcap_path = self.bag_dir / f"{self.bag_dir.resolve().name}_0.mcap"
            self._sink = _UnbufferedSink(self.mcap_path)
        except OSError as error:
            raise BagError(f"cannot create the bag: {error.strerror}", path=str(self.bag_dir)) from error
        self.custom_data = dict(custom_data or {})
        self.ros_distro = ros_distro
        self.max_chunk_interval_s = max_chunk_interval_s
        # the sink has the write/tell/flush Writer uses, not all of IO
        self._writer = Writer(self._sink, chunk_size=chunk_size_bytes,  # type: ignore[arg-type]
                              compression=COMPRESSIONS[compression],
                              index_types=IndexType.ALL, repeat_channels=True, repeat_schemas=True,
                              use_chunking=True, use_statistics=True, use_summary_offsets=True)
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._counts: list[int] = [0]  # by channel id (ids start at 1)
        self._first_ns: int | None = None
        self._last_ns = 0
        self._unflushed = 0
        self._last_flush = time.monotonic()
        self.closed = False
        self.finished = False  # closed with summary, footer and metadata.yaml

    # -- topics ---------------------------------------------------------------------------------

    def add_topic(self, topic: str, type_name: str, offered_qos: Sequence[QosProfile] = (),
                  type_hash: str | None = None) -> int:
        """Create the channel of ``topic`` (and the schema of its type, once); returns its id."""
        self._check_open()
        full_type = msgdefs.full_type_name(type_name)
        if topic in self._topics:
            existing = self._topics[topic]
            if existing.info.type != full_type:
                raise BagError("topic already recorded with another type", topic=topic,
                               recorded=existing.info.type, new=full_type)
            return existing.channel_id
        schema_id = self._schemas.get(full_type)
        if schema_id is None:
            definition = msgdefs.message_definition(full_type)
            schema_id = self._writer.register_schema(full_type, SCHEMA_ENCODING, definition.encode("utf-8"))
            self._schemas[full_type] = schema_id
        hash_string = msgdefs.type_description_hash(full_type) if type_hash is None else type_hash
        profiles = list(offered_qos)
        channel_id = self._writer.register_channel(
            topic, MESSAGE_ENCODING, schema_id,
            {QOS_METADATA_KEY: qos_profiles_yaml(profiles), TYPE_HASH_METADATA_KEY: hash_string})
        info = TopicRecordInfo(topic, full_type, 0, profiles, hash_string)
        self._topics[topic] = _Topic(info, channel_id)
        while len(self._counts) <= channel_id:
            self._counts.append(0)
        return channel_id

    def channel_id(self, topic: str) -> int:
        return self._topics[topic].channel_id

    @property
    def topics(self) -> dict[str, str]:
        """Recorded topics and their types."""
        return {name: t.info.type for name, t in self._topics.items()}

    # -- messages -------------------------------------------------------------------------------

    def write(self, channel_id: int, data: bytes, log_time_ns: int, publish_time_ns: int | None = None,
              sequence: int = 0) -> None:
        """Append one serialized message (``log_time_ns`` > 0; ``publish_time_ns`` defaults to it)."""
        if log_time_ns <= 0:
            raise BagError("log time must be positive", log_time_ns=log_time_ns, channel_id=channel_id)
        self._writer.add_message(channel_id, log_time_ns, data,
                                 log_time_ns if publish_time_ns is None else publish_time_ns,
                                 sequence & 0xFFFFFFFF)
        self._counts[channel_id] += 1
        if self._first_ns is None or log_time_ns < self._first_ns:
            self._first_ns = log_time_ns
        if log_time_ns > self._last_ns:
            self._last_ns = log_time_ns
        self._unflushed += 1

    def flush(self) -> None:
        """Close the open chunk and hand it to the OS (it survives a SIGKILL from now on)."""
        self._check_open()
        self._writer.flush()
        self._unflushed = 0
        self._last_flush = time.monotonic()

    def flush_if_due(self, now_monotonic: float | None = None) -> bool:
        """Close the open chunk if it holds messages older than ``max_chunk_interval_s``."""
        now = time.monotonic() if now_monotonic is None else now_monotonic
        if self._unflushed and now - self._last_flush >= self.max_chunk_interval_s:
            self.flush()
            return True
        return False

    @property
    def message_count(self) -> int:
        return sum(self._counts)

    def counts(self) -> dict[str, int]:
        return {name: self._counts[t.channel_id] for name, t in self._topics.items()}

    # -- closing --------------------------------------------------------------------------------

    def metadata(self) -> BagMetadata:
        start = self._first_ns or 0
        topics = []
        for name, topic in self._topics.items():
            info = topic.info
            topics.append(TopicRecordInfo(name, info.type, self._counts[topic.channel_id],
                                          info.offered_qos_profiles, info.type_description_hash))
        return BagMetadata(relative_file_path=self.mcap_path.name, starting_time_ns=start,
                           duration_ns=(self._last_ns - start) if self._first_ns is not None else 0,
                           message_count=self.message_count, topics=topics, custom_data=self.custom_data,
                           ros_distro=self.ros_distro)

    def close(self) -> BagSummary:
        """Write the rosbag2 metadata record, the summary and footer, then metadata.yaml."""
        self._check_open()
        metadata = self.metadata()
        try:
            self._writer.flush()
            self._writer.add_metadata(METADATA_RECORD_NAME, {SERIALIZED_METADATA_KEY: metadata.serialized(),
                                                             ROS_DISTRO_KEY: self.ros_distro})
            self._writer.finish()
        finally:
            self._sink.close()
            self.closed = True
        (self.bag_dir / METADATA_FILENAME).write_text(metadata.metadata_yaml(), encoding="utf-8")
        self.finished = True
        return BagSummary(self.bag_dir, self.mcap_path, metadata.message_count, self.counts(),
                          metadata.starting_time_ns, metadata.duration_ns)

    def abandon(self) -> None:
        """Close the file as it is, after a BagWriteError: no summary (it could not be written);
        readers recover every complete chunk."""
        if not self.closed:
            self._sink.close()
            self.closed = True

    def _check_open(self) -> None:
        if self.closed:
            raise BagError("the bag is closed", path=str(self.bag_dir))

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        if not self.closed:
            self.close()
