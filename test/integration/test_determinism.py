"""Lock-step runs are deterministic: two runs of three_link_linear, multi-process and composed,
record bit-identical /joint_states (and joint commands) for every stamp."""

import subprocess
import sys

import pytest

from nd_tools.bag_reader import BagReader

pytestmark = [pytest.mark.ros, pytest.mark.slow]
DURATION_S = "1.0"


def record(tmp_path, name: str, *extra: str) -> dict[str, dict[int, bytes]]:
    out = tmp_path / name
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "run", "three_link_linear", "--duration", DURATION_S,
                             "-o", str(out), "-q", *extra], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    by_topic: dict[str, dict[int, bytes]] = {"/joint_states": {}, "/joint_commands": {}}
    for message in BagReader(out / "bag").messages(topics=list(by_topic)):
        # a re-sent stamp repeats the same bytes; keep one
        previous = by_topic[message.topic].setdefault(message.publish_time_ns, message.data)
        assert previous == message.data, f"{message.topic} sent two different messages for one stamp"
    return by_topic


def test_multi_process_and_composed_runs_are_identical(tmp_path):
    first = record(tmp_path, "first")
    second = record(tmp_path, "second")
    composed = record(tmp_path, "composed", "--composed")
    ticks = int(float(DURATION_S) * 1000)
    for topic in ("/joint_states", "/joint_commands"):
        assert len(first[topic]) == ticks, topic
        assert first[topic] == second[topic], f"{topic}: two multi-process runs differ"
        assert first[topic] == composed[topic], f"{topic}: the composed run differs from the multi-process one"
