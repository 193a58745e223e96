"""Bad recordings, property-based: `nd info` and `nd plot` (and the reader `nd play` uses) given an MCAP
file truncated anywhere, with bytes flipped, of random bytes, or with a wrong schema, end with one
line `nd <command>: ...` and exit code 1 (or read what is readable), never a traceback."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from rosbags.typesys import Stores, get_typestore

from nd_tools import analysis, cli
from nd_tools.bag_format import BagError, QosProfile
from nd_tools.bag_reader import BagReader
from nd_tools.bag_writer import BagWriter

STORE = get_typestore(Stores.ROS2_JAZZY)
T = STORE.types


def cdr(msg, name: str) -> bytes:
    return bytes(STORE.serialize_cdr(msg, name))


def joint_state(k: int) -> bytes:
    stamp = T["builtin_interfaces/msg/Time"](sec=0, nanosec=k * 10**6)
    return cdr(T["sensor_msgs/msg/JointState"](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=""),
                                               name=["joint1", "joint2"], position=np.array([0.1 * k, 0.2]),
                                               velocity=np.zeros(2), effort=np.zeros(2)), "sensor_msgs/msg/JointState")


def float64(value: float) -> bytes:
    return cdr(T["std_msgs/msg/Float64"](data=value), "std_msgs/msg/Float64")


def write_bag(folder: Path, types: dict[str, str] | None = None, ticks: int = 40) -> Path:
    """A small graph-like recording: /joint_states and /nd_ik/condition_number, several chunks."""
    types = {"/joint_states": "sensor_msgs/msg/JointState", "/nd_ik/condition_number": "std_msgs/msg/Float64",
             **(types or {})}
    writer = BagWriter(folder, chunk_size_bytes=1500)
    channels = {topic: writer.add_topic(topic, kind, [QosProfile()]) for topic, kind in types.items()}
    for k in range(ticks):
        writer.write(channels["/joint_states"], joint_state(k), 10**18 + k * 10**6, k * 10**6)
        writer.write(channels["/nd_ik/condition_number"], float64(2.0 + k), 10**18 + k * 10**6, None)
    writer.close()
    return folder / "bag_0.mcap"


@pytest.fixture(scope="module")
def good_mcap(tmp_path_factory) -> bytes:
    return write_bag(tmp_path_factory.mktemp("good") / "bag").read_bytes()


def nd(*argv: str) -> tuple[int, str, str]:
    """`nd ARGV` in this process: exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), pytest.raises(SystemExit) as exited:
        cli.main(list(argv))
    return int(exited.value.code or 0), out.getvalue(), err.getvalue()


def assert_clear(command: str, code: int, stderr: str) -> None:
    assert "Traceback" not in stderr, stderr
    if code:
        assert code == 1 and stderr.startswith(f"nd {command}: ") and stderr.count("\n") == 1, stderr


def read_everything(path: Path) -> None:
    """What `nd play` does with a bag before publishing: open it, iterate every message in log-time order."""
    reader = BagReader(path)
    for _ in reader.messages(log_time_order=True):
        pass
    for message in reader.messages():
        message.decode()


def damaged(tmp_path_factory, data: bytes) -> Path:
    path = tmp_path_factory.mktemp("bad") / "bag_0.mcap"
    path.write_bytes(data)
    return path


def assert_info_and_reading_are_clear(tmp_path_factory, data: bytes) -> None:
    """``data`` as a bag file: `nd info` prints it or fails in one line; reading every message succeeds
    or raises BagError."""
    path = damaged(tmp_path_factory, data)
    code, _, stderr = nd("info", str(path))
    assert_clear("info", code, stderr)
    with contextlib.suppress(BagError):
        read_everything(path)


@given(st.data())
def test_a_file_truncated_anywhere_reads_or_fails_clearly(tmp_path_factory, good_mcap, data):
    cut = data.draw(st.integers(0, len(good_mcap) - 1))
    assert_info_and_reading_are_clear(tmp_path_factory, good_mcap[:cut])


@given(st.data())
def test_a_file_with_flipped_bytes_reads_or_fails_clearly(tmp_path_factory, good_mcap, data):
    damage = bytearray(good_mcap)
    for _ in range(data.draw(st.integers(1, 8))):
        damage[data.draw(st.integers(0, len(damage) - 1))] ^= data.draw(st.integers(1, 255))
    assert_info_and_reading_are_clear(tmp_path_factory, bytes(damage))


@given(st.one_of(st.binary(max_size=400), st.binary(max_size=200).map(lambda b: b"\x89MCAP0\r\n" + b)))
def test_random_bytes_fail_clearly(tmp_path_factory, data):
    assert_info_and_reading_are_clear(tmp_path_factory, data)


@given(st.data())
def test_the_analysis_of_a_damaged_file_reads_or_fails_clearly(tmp_path_factory, good_mcap, data):
    """What `nd plot` (and `nd run`'s metrics) read: analysis.load_run raises BagError or returns data."""
    cut = data.draw(st.integers(0, len(good_mcap) - 1))
    damage = bytearray(good_mcap[:cut] if data.draw(st.booleans()) else good_mcap)
    if damage and data.draw(st.booleans()):
        damage[data.draw(st.integers(0, len(damage) - 1))] ^= 0xFF
    with contextlib.suppress(BagError):
        analysis.load_run(damaged(tmp_path_factory, bytes(damage)))


@pytest.mark.parametrize("cut", [0.0, 0.3, 0.97])
def test_nd_plot_of_a_truncated_file_plots_or_fails_clearly(tmp_path, good_mcap, cut):
    path = tmp_path / "bag_0.mcap"
    path.write_bytes(good_mcap[:int(cut * len(good_mcap))])
    code, _, stderr = nd("plot", str(path), "-o", str(tmp_path / "plots"))
    assert_clear("plot", code, stderr)


@pytest.mark.parametrize("types", [
    {"/joint_states": "std_msgs/msg/Float64"},  # a topic of the graph with another type
    {"/nd_ik/condition_number": "sensor_msgs/msg/JointState"},
])
def test_a_graph_topic_with_another_type_fails_clearly(tmp_path, types):
    path = write_bag(tmp_path / "bag", types)
    code, _, stderr = nd("info", str(path))
    assert code == 0  # info only lists the topics
    code, _, stderr = nd("plot", str(path), "-o", str(tmp_path / "plots"))
    assert code == 1 and "Traceback" not in stderr, stderr
    assert stderr.startswith("nd plot: ") and stderr.count("\n") == 1 and "has type" in stderr, stderr


@pytest.mark.parametrize("schema_text", [b"", b"float64 data\n", b"\xff\xfe not a definition {"])
def test_a_schema_that_does_not_describe_the_data_fails_clearly(tmp_path, schema_text):
    """A JointState channel whose schema text is empty, another message's or garbage (written with mcap)."""
    from mcap.writer import Writer

    path = tmp_path / "bag_0.mcap"
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("sensor_msgs/msg/JointState", "ros2msg", schema_text)
        channel = writer.register_channel("/joint_states", "cdr", schema)
        for k in range(5):
            writer.add_message(channel, log_time=k * 10**6, data=float64(1.0) if k % 2 else joint_state(k),
                               publish_time=k * 10**6)
        writer.finish()
    for command in (("info", str(path)), ("plot", str(path), "-o", str(tmp_path / "plots"))):
        code, _, stderr = nd(*command)
        assert_clear(command[0], code, stderr)
    with contextlib.suppress(BagError):
        read_everything(path)
