"""Read a recording: a rosbag2 bag folder (``metadata.yaml`` + ``.mcap``), a folder with only the
``.mcap`` (the recorder was killed before writing metadata.yaml) or a bare ``.mcap`` file.

The input is untrusted: every problem (missing path, not an MCAP, a record that runs past the end
of a file that claims to be finished, a chunk whose CRC does not match, an unknown message type)
raises :class:`~nd_tools.bag_format.BagError` with the path and the offset.

A file that was not finished (no footer: the writer was SIGKILLed) is read up to its last complete
record; :attr:`BagInfo.finished_cleanly` is then ``False`` and the counts come from scanning the
chunks instead of the summary's statistics.

Only ``mcap`` is imported at module level; decoding a message (``BagMessage.decode``) imports the
message's Python package and ``rclpy.serialization``.
"""

from __future__ import annotations

import heapq
import io
import struct
import zlib
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema, Statistics

from nd_tools import msgdefs
from nd_tools.bag_format import (
    METADATA_FILENAME,
    METADATA_RECORD_NAME,
    QOS_METADATA_KEY,
    SERIALIZED_METADATA_KEY,
    TYPE_HASH_METADATA_KEY,
    BagError,
    QosProfile,
    parse_metadata_yaml,
    parse_qos_profiles,
)

MAGIC = bytes([137, 77, 67, 65, 80, 48, 13, 10])
_RECORD_HEADER = struct.Struct("<BQ")
_CHUNK_TIMES = struct.Struct("<QQ")


@dataclass(slots=True)
class BagMessage:
    """One recorded message: serialized CDR ``data`` plus where and when it was recorded."""

    topic: str
    type: str
    log_time_ns: int
    publish_time_ns: int
    sequence: int
    data: bytes

    def decode(self) -> Any:
        """The ROS message (deserialized with rclpy; raises BagError for an unknown type)."""
        from rclpy.serialization import deserialize_message

        cls = msgdefs.message_class(self.type)
        try:
            return deserialize_message(self.data, cls)
        except Exception as error:  # rclpy raises plain RuntimeError/TypeError on bad CDR
            raise BagError(f"cannot deserialize message: {error}", topic=self.topic, type=self.type,
                           log_time_ns=self.log_time_ns) from error


@dataclass
class TopicInfo:
    """A topic of the recording."""

    name: str
    type: str
    message_count: int = 0
    serialization_format: str = "cdr"
    offered_qos_profiles: list[QosProfile] = field(default_factory=list)
    type_hash: str = ""
    schema_encoding: str = ""
    definition: str = ""
    first_log_time_ns: int | None = None
    last_log_time_ns: int | None = None


@dataclass
class BagInfo:
    """What ``nd info`` shows."""

    path: Path
    files: list[Path]
    size_bytes: int
    finished_cleanly: bool
    profile: str
    library: str
    message_count: int
    start_ns: int
    end_ns: int
    topics: dict[str, TopicInfo]
    chunk_count: int
    compression: str
    ros_distro: str = ""
    custom_data: dict[str, str] = field(default_factory=dict)
    has_metadata_yaml: bool = False
    problems: list[str] = field(default_factory=list)

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns) if self.message_count else 0


@dataclass
class _ChunkEntry:
    offset: int  # of the record's opcode byte
    length: int  # of the record body
    start_ns: int
    end_ns: int


@dataclass
class _FileScan:
    path: Path
    size: int
    header: Header
    chunks: list[_ChunkEntry] = field(default_factory=list)
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: list[Metadata] = field(default_factory=list)
    statistics: Statistics | None = None
    finished: bool = False
    problem: str = ""


def resolve_bag_files(path: str | Path) -> tuple[Path, list[Path], dict[str, Any] | None]:
    """(bag path, its MCAP files in order, the metadata.yaml map or None)."""
    bag = Path(path)
    if not bag.exists():
        raise BagError("no such bag folder or file", path=str(bag))
    if bag.is_file():
        return bag, [bag], None
    meta_path = bag / METADATA_FILENAME
    if meta_path.is_file():
        try:
            meta = parse_metadata_yaml(meta_path.read_text(encoding="utf-8"))
        except OSError as error:
            raise BagError(f"cannot read metadata.yaml: {error.strerror}", path=str(meta_path)) from error
        storage = meta.get("storage_identifier")
        if storage != "mcap":
            raise BagError("only MCAP bags are supported", path=str(bag), storage_identifier=storage)
        names = meta.get("relative_file_paths") or []
        files = [bag / Path(str(name)).name for name in names]
        missing = [str(f) for f in files if not f.is_file()]
        if missing or not files:
            raise BagError("metadata.yaml names files that are not in the bag", path=str(bag), missing=missing)
        return bag, files, meta
    files = sorted(bag.glob("*.mcap"))
    if not files:
        raise BagError("the folder holds no metadata.yaml and no .mcap file", path=str(bag))
    return bag, files, None


def _read_exact(handle: io.BufferedReader, size: int) -> bytes | None:
    data = handle.read(size)
    return data if len(data) == size else None


def _parse_body(record_type: type, body: bytes, where: str) -> Any:
    try:
        stream = ReadDataStream(io.BytesIO(body))
        if record_type is Message:
            return Message.read(stream, len(body))
        return record_type.read(stream)  # type: ignore[attr-defined]  # every mcap record class has read(stream)
    except (McapError, struct.error, UnicodeDecodeError, ValueError) as error:
        raise BagError(f"corrupt {record_type.__name__} record: {error}", where=where) from error


def _scan_file(path: Path) -> _FileScan:
    """Walk the top-level records of one MCAP file (chunk contents are not decompressed)."""
    try:
        size = path.stat().st_size
        handle = open(path, "rb")  # noqa: SIM115 - closed below
    except OSError as error:
        raise BagError(f"cannot open the recording: {error.strerror}", path=str(path)) from error
    with handle:
        if size < len(MAGIC) + 9 or handle.read(len(MAGIC)) != MAGIC:
            raise BagError("not an MCAP file (bad magic bytes)", path=str(path), size=size)
        offset = len(MAGIC)
        scan: _FileScan | None = None
        while True:
            head = _read_exact(handle, 9)
            if head is None:
                problem = "the file ends inside a record header"
                break
            opcode, length = _RECORD_HEADER.unpack(head)
            if offset + 9 + length > size:
                problem = f"the file ends inside a record (opcode {opcode:#x} at byte {offset})"
                break
            where = f"{path}@{offset}"
            if opcode == Opcode.CHUNK:
                times = _read_exact(handle, 16)
                if times is None or length < 16:
                    raise BagError("corrupt chunk record", where=where)
                start_ns, end_ns = _CHUNK_TIMES.unpack(times)
                handle.seek(length - 16, io.SEEK_CUR)
                if scan is None:
                    raise BagError("chunk before the MCAP header", where=where)
                scan.chunks.append(_ChunkEntry(offset, length, start_ns, end_ns))
            elif opcode in (Opcode.HEADER, Opcode.SCHEMA, Opcode.CHANNEL, Opcode.METADATA, Opcode.STATISTICS,
                            Opcode.FOOTER):
                body = handle.read(length)
                if opcode == Opcode.HEADER:
                    header = _parse_body(Header, body, where)
                    scan = _FileScan(path, size, header)
                elif scan is None:
                    raise BagError("the first record is not an MCAP header", where=where)
                elif opcode == Opcode.SCHEMA:
                    schema = _parse_body(Schema, body, where)
                    scan.schemas[schema.id] = schema
                elif opcode == Opcode.CHANNEL:
                    channel = _parse_body(Channel, body, where)
                    scan.channels[channel.id] = channel
                elif opcode == Opcode.METADATA:
                    scan.metadata.append(_parse_body(Metadata, body, where))
                elif opcode == Opcode.STATISTICS:
                    scan.statistics = _parse_body(Statistics, body, where)
                else:
                    _parse_body(Footer, body, where)
                    if handle.read(len(MAGIC)) != MAGIC:
                        raise BagError("the footer is not followed by the MCAP magic bytes", where=where)
                    scan.finished = True
                    return scan
            else:
                handle.seek(length, io.SEEK_CUR)
            offset += 9 + length
        if scan is None:
            raise BagError("not an MCAP file (no header record)", path=str(path))
        scan.problem = problem
        return scan


_MESSAGE_HEAD = struct.Struct("<HIQQ")


def _decompress(chunk: Chunk, where: str) -> bytes:
    if chunk.compression == "":
        return chunk.data
    try:
        if chunk.compression == "zstd":
            import zstandard

            return zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=chunk.uncompressed_size)
        if chunk.compression == "lz4":
            import lz4.frame

            data: bytes = lz4.frame.decompress(chunk.data)
            return data
    except Exception as error:
        raise BagError(f"corrupt chunk: cannot decompress ({error})", where=where) from error
    raise BagError("unsupported chunk compression", compression=chunk.compression, where=where)


def _read_chunk_records(path: Path, entry: _ChunkEntry) -> list[Any]:
    """The records of one chunk (CRC checked): Schema and Channel records, and Message records
    parsed straight from the decompressed buffer."""
    where = f"{path}@{entry.offset}"
    try:
        with open(path, "rb") as handle:
            handle.seek(entry.offset + 9)
            body = handle.read(entry.length)
    except OSError as error:
        raise BagError(f"cannot read the recording: {error.strerror}", where=where) from error
    chunk = _parse_body(Chunk, body, where)
    data = _decompress(chunk, where)
    if len(data) != chunk.uncompressed_size:
        raise BagError("corrupt chunk: wrong uncompressed size", where=where, expected=chunk.uncompressed_size,
                       got=len(data))
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise BagError("corrupt chunk: CRC mismatch", where=where)
    records: list[Any] = []
    view = memoryview(data)
    position, end = 0, len(data)
    while position < end:
        if position + 9 > end:
            raise BagError("corrupt chunk: truncated record header", where=where)
        opcode, length = _RECORD_HEADER.unpack_from(data, position)
        start, stop = position + 9, position + 9 + length
        if stop > end:
            raise BagError("corrupt chunk: record runs past the chunk", where=where)
        if opcode == Opcode.MESSAGE:
            if length < _MESSAGE_HEAD.size:
                raise BagError("corrupt chunk: short message record", where=where)
            channel_id, sequence, log_time, publish_time = _MESSAGE_HEAD.unpack_from(data, start)
            records.append(Message(channel_id=channel_id, log_time=log_time, data=bytes(view[start + 22:stop]),
                                   publish_time=publish_time, sequence=sequence))
        elif opcode == Opcode.SCHEMA:
            records.append(_parse_body(Schema, bytes(view[start:stop]), where))
        elif opcode == Opcode.CHANNEL:
            records.append(_parse_body(Channel, bytes(view[start:stop]), where))
        position = stop
    return records


class BagReader:
    """Typed access to one recording. ``info`` is computed on open; ``messages`` streams records."""

    def __init__(self, path: str | Path) -> None:
        self.path, self.files, self._meta_yaml = resolve_bag_files(path)
        self._scans = [_scan_file(f) for f in self.files]
        self._schemas: dict[tuple[int, int], Schema] = {}
        self._channels: dict[tuple[int, int], Channel] = {}
        for index, scan in enumerate(self._scans):
            if scan.header.profile != "ros2":
                raise BagError("the MCAP profile is not ros2", path=str(scan.path), profile=scan.header.profile)
            self._register(index, scan.schemas.values(), scan.channels.values())
        self.info = self._build_info()

    # -- structure ------------------------------------------------------------------------------

    def _register(self, file_index: int, schemas: Iterable[Schema], channels: Iterable[Channel]) -> None:
        for schema in schemas:
            self._schemas[(file_index, schema.id)] = schema
        for channel in channels:
            self._channels[(file_index, channel.id)] = channel

    def _type_of(self, file_index: int, channel: Channel) -> str:
        schema = self._schemas.get((file_index, channel.schema_id))
        if schema is None:
            raise BagError("channel refers to an unknown schema", topic=channel.topic, schema_id=channel.schema_id,
                           path=str(self.files[file_index]))
        return schema.name

    def _build_info(self) -> BagInfo:
        topics: dict[str, TopicInfo] = {}
        counts: Counter[str] = Counter()
        first: dict[str, int] = {}
        last: dict[str, int] = {}
        finished = all(scan.finished and scan.statistics is not None for scan in self._scans)
        problems = [f"{scan.path.name}: {scan.problem}" for scan in self._scans if scan.problem]
        chunk_count = 0
        compressions: set[str] = set()
        for index, scan in enumerate(self._scans):
            chunk_count += len(scan.chunks)
            if scan.finished and scan.statistics is not None:
                for channel_id, count in scan.statistics.channel_message_counts.items():
                    channel = self._channels.get((index, channel_id))
                    if channel is not None:
                        counts[channel.topic] += count
                for entry in scan.chunks:
                    compressions.add(self._chunk_compression(scan.path, entry))
                    break
            else:
                for entry in scan.chunks:
                    records = _read_chunk_records(scan.path, entry)
                    self._register(index, [r for r in records if isinstance(r, Schema)],
                                   [r for r in records if isinstance(r, Channel)])
                    for record in records:
                        if isinstance(record, Message):
                            channel = self._channels.get((index, record.channel_id))
                            if channel is None:
                                raise BagError("message on an unknown channel", channel_id=record.channel_id,
                                               path=str(scan.path))
                            counts[channel.topic] += 1
                            t = record.log_time
                            if channel.topic not in first or t < first[channel.topic]:
                                first[channel.topic] = t
                            if channel.topic not in last or t > last[channel.topic]:
                                last[channel.topic] = t
                    if len(compressions) < 1:
                        compressions.add(self._chunk_compression(scan.path, entry))
        for (index, _), channel in self._channels.items():
            if channel.topic in topics:
                continue
            type_name = self._type_of(index, channel)
            schema = self._schemas[(index, channel.schema_id)]
            topics[channel.topic] = TopicInfo(
                name=channel.topic, type=type_name, message_count=counts.get(channel.topic, 0),
                serialization_format=channel.message_encoding,
                offered_qos_profiles=_safe_qos(channel.metadata.get(QOS_METADATA_KEY, "")),
                type_hash=channel.metadata.get(TYPE_HASH_METADATA_KEY, ""), schema_encoding=schema.encoding,
                definition=schema.data.decode("utf-8", errors="replace"),
                first_log_time_ns=first.get(channel.topic), last_log_time_ns=last.get(channel.topic))
        if finished:
            stats = [s.statistics for s in self._scans if s.statistics is not None and s.statistics.message_count]
            message_count = sum(s.statistics.message_count for s in self._scans if s.statistics is not None)
            start = min((s.message_start_time for s in stats), default=0)
            end = max((s.message_end_time for s in stats), default=0)
        else:
            message_count = sum(counts.values())
            start = min(first.values(), default=0)
            end = max(last.values(), default=0)
        ros_distro, custom = self._rosbag2_metadata()
        return BagInfo(path=self.path, files=self.files, size_bytes=sum(s.size for s in self._scans),
                       finished_cleanly=finished, profile=self._scans[0].header.profile,
                       library=self._scans[0].header.library, message_count=message_count, start_ns=start,
                       end_ns=end, topics=topics, chunk_count=chunk_count,
                       compression=",".join(sorted(c for c in compressions if c)) or "none",
                       ros_distro=ros_distro, custom_data=custom, has_metadata_yaml=self._meta_yaml is not None,
                       problems=problems)

    @staticmethod
    def _chunk_compression(path: Path, entry: _ChunkEntry) -> str:
        with open(path, "rb") as handle:
            handle.seek(entry.offset + 9 + 16 + 8 + 4)
            raw = handle.read(4)
            if len(raw) != 4:
                return ""
            (length,) = struct.unpack("<I", raw)
            return handle.read(min(length, 16)).decode("ascii", errors="replace")

    def _rosbag2_metadata(self) -> tuple[str, dict[str, str]]:
        import yaml

        tree: dict[str, Any] | None = self._meta_yaml
        distro = ""
        if tree is None:
            for scan in self._scans:
                for record in scan.metadata:
                    if record.name == METADATA_RECORD_NAME:
                        distro = record.metadata.get("ROS_DISTRO", distro)
                        text = record.metadata.get(SERIALIZED_METADATA_KEY, "")
                        try:
                            loaded = yaml.safe_load(text) if text else None
                        except yaml.YAMLError:
                            loaded = None
                        if isinstance(loaded, dict):
                            tree = loaded
        if tree is None:
            return distro, {}
        custom = tree.get("custom_data") or {}
        return str(tree.get("ros_distro", distro) or distro), {str(k): str(v) for k, v in dict(custom).items()}

    # -- messages -------------------------------------------------------------------------------

    def messages(self, topics: Iterable[str] | None = None, log_time_order: bool = False) -> Iterator[BagMessage]:
        """Every message (of ``topics``, if given): in file order, or sorted by log time."""
        wanted = set(topics) if topics is not None else None
        for index, scan in enumerate(self._scans):
            if log_time_order:
                yield from self._messages_by_log_time(index, scan, wanted)
            else:
                for entry in scan.chunks:
                    yield from self._chunk_messages(index, scan, entry, wanted)

    def _chunk_messages(self, index: int, scan: _FileScan, entry: _ChunkEntry,
                        wanted: set[str] | None) -> Iterator[BagMessage]:
        records = _read_chunk_records(scan.path, entry)
        for record in records:
            if isinstance(record, Message):
                channel = self._channels.get((index, record.channel_id))
                if channel is None:
                    raise BagError("message on an unknown channel", channel_id=record.channel_id, path=str(scan.path))
                if wanted is not None and channel.topic not in wanted:
                    continue
                yield BagMessage(channel.topic, self._type_of(index, channel), record.log_time,
                                 record.publish_time, record.sequence, record.data)
            elif isinstance(record, Schema):
                self._schemas[(index, record.id)] = record
            elif isinstance(record, Channel):
                self._channels[(index, record.id)] = record

    def _messages_by_log_time(self, index: int, scan: _FileScan, wanted: set[str] | None) -> Iterator[BagMessage]:
        # A message can be released once no later chunk can hold an earlier one.
        chunks = scan.chunks
        later_start = [0] * len(chunks)
        running = 2**64
        for i in range(len(chunks) - 1, -1, -1):
            later_start[i] = running
            running = min(running, chunks[i].start_ns)
        heap: list[tuple[int, int, BagMessage]] = []
        serial = 0
        for i, entry in enumerate(chunks):
            for message in self._chunk_messages(index, scan, entry, wanted):
                heapq.heappush(heap, (message.log_time_ns, serial, message))
                serial += 1
            while heap and heap[0][0] < later_start[i]:
                yield heapq.heappop(heap)[2]
        while heap:
            yield heapq.heappop(heap)[2]

    def decoded(self, topics: Iterable[str] | None = None) -> Iterator[tuple[BagMessage, Any]]:
        for message in self.messages(topics):
            yield message, message.decode()


def _safe_qos(text: str) -> list[QosProfile]:
    try:
        return parse_qos_profiles(text)
    except BagError:
        return []


def open_bag(path: str | Path) -> BagReader:
    return BagReader(path)


def messages_by_stamp(path: str | Path, topics: Iterable[str]) -> dict[str, dict[int, bytes]]:
    """Topic -> header stamp (ns) -> the serialized message, for comparing lock-step runs byte for byte.
    A re-sent stamp repeats the same bytes and is kept once; two different messages for one stamp
    raise BagError."""
    by_topic: dict[str, dict[int, bytes]] = {topic: {} for topic in topics}
    for message in BagReader(path).messages(topics=list(by_topic)):
        previous = by_topic[message.topic].setdefault(message.publish_time_ns, message.data)
        if previous != message.data:
            raise BagError(f"{message.topic} holds two different messages for one stamp",
                           stamp_ns=message.publish_time_ns)
    return by_topic
