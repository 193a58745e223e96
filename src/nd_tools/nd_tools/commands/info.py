"""``nd info BAG``: what a recording holds (``ros2 bag info``), and whether it was finished."""

from __future__ import annotations

import argparse
from datetime import UTC, datetime
from typing import TYPE_CHECKING

from nd_tools.commands import Subparsers

if TYPE_CHECKING:  # imported when run: mcap loads only for this command
    from nd_tools.bag_reader import BagInfo

NAME = "info"


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(NAME, help="summarise a recording (like ros2 bag info)")
    parser.add_argument("bag", help="bag folder or .mcap file")
    return parser


def _size(n: int) -> str:
    value = float(n)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if value < 1024 or unit == "GiB":
            return f"{value:.1f} {unit}" if unit != "B" else f"{n} B"
        value /= 1024
    return f"{n} B"


def _stamp(t_ns: int) -> str:
    sec, nsec = divmod(t_ns, 1_000_000_000)
    when = datetime.fromtimestamp(sec, tz=UTC).astimezone()
    return f"{when.strftime('%b %e %Y %H:%M:%S')}.{nsec:09d} ({sec}.{nsec:09d})"


def format_info(info: BagInfo) -> str:
    """The ``ros2 bag info`` layout, plus the recording's state and its sim-time span."""
    label = 19
    lines = [f"{'Files:':<{label}}{info.files[0].name}"]
    lines += [f"{'':<{label}}{f.name}" for f in info.files[1:]]
    lines.append(f"{'Bag size:':<{label}}{_size(info.size_bytes)}")
    lines.append(f"{'Storage id:':<{label}}mcap")
    lines.append(f"{'ROS Distro:':<{label}}{info.ros_distro or 'unknown'}")
    lines.append(f"{'Duration:':<{label}}{info.duration_ns / 1e9:.9f}s")
    if info.message_count:
        lines.append(f"{'Start:':<{label}}{_stamp(info.start_ns)}")
        lines.append(f"{'End:':<{label}}{_stamp(info.end_ns)}")
    offset = info.custom_data.get("nd.log_time_offset_ns")
    if offset and info.message_count:
        start = (info.start_ns - int(offset)) / 1e9
        end = (info.end_ns - int(offset)) / 1e9
        lines.append(f"{'Sim time:':<{label}}{start:.6f} s to {end:.6f} s")
    lines.append(f"{'Messages:':<{label}}{info.message_count}")
    lines.append(f"{'Chunks:':<{label}}{info.chunk_count} (compression: {info.compression})")
    if info.finished_cleanly:
        lines.append(f"{'Status:':<{label}}finished cleanly")
    else:
        why = "; ".join(info.problems) or "no summary and footer"
        lines.append(f"{'Status:':<{label}}NOT finished cleanly ({why}); read up to the last complete chunk")
    topics = sorted(info.topics.values(), key=lambda t: t.name)
    for i, topic in enumerate(topics):
        head = "Topic information: " if i == 0 else " " * label
        lines.append(f"{head}Topic: {topic.name} | Type: {topic.type} | Count: {topic.message_count} | "
                     f"Serialization Format: {topic.serialization_format}")
    if not topics:
        lines.append("Topic information: ")
    lines.append(f"{'Service:':<{label}}0")
    lines.append("Service information: ")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from nd_tools.bag_reader import BagReader

    print(format_info(BagReader(args.bag).info))
    return 0
