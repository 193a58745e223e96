"""Lock-step runs are deterministic: two runs of three_link_linear, multi-process and composed,
record bit-identical /joint_states (and joint commands) for every stamp."""

import subprocess
import sys

import pytest

from nd_common.testing import scaled
from nd_tools.bag_reader import messages_by_stamp

pytestmark = [pytest.mark.ros, pytest.mark.slow]
DURATION_S = "1.0"
TOPICS = ("/joint_states", "/joint_commands")


def record(tmp_path, name: str, *extra: str) -> dict[str, dict[int, bytes]]:
    out = tmp_path / name
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "run", "three_link_linear", "--duration", DURATION_S,
                             "-o", str(out), "-q", *extra], capture_output=True, text=True, timeout=scaled(300))
    assert result.returncode == 0, result.stdout + result.stderr
    return messages_by_stamp(out / "bag", TOPICS)  # a re-sent stamp repeats the same bytes: kept once


def test_multi_process_and_composed_runs_are_identical(tmp_path):
    first = record(tmp_path, "first")
    second = record(tmp_path, "second")
    composed = record(tmp_path, "composed", "--composed")
    ticks = int(float(DURATION_S) * 1000)
    for topic in TOPICS:
        assert len(first[topic]) == ticks, topic
        assert first[topic] == second[topic], f"{topic}: two multi-process runs differ"
        assert first[topic] == composed[topic], f"{topic}: the composed run differs from the multi-process one"
