"""Shared fixtures of the nd_tools tests: one recording of synthetic graph traffic per session,
made by the real recorder process on the session's private ROS domain."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from nd_common.node import NODE_READY_TOPIC
from nd_common.testing import scaled, start_node, stop_process
from nd_tools.traffic import MARKER_TOPIC, SUPPORT_TOPIC, TICK_TOPICS, TrafficSpec

RECORDED_TOPICS = [*TICK_TOPICS, MARKER_TOPIC, SUPPORT_TOPIC, NODE_READY_TOPIC]


@pytest.fixture
def recorded_topics():
    return list(RECORDED_TOPICS)


@dataclass
class RecordedRun:
    bag: Path
    published: dict[str, int]
    stats: dict
    spec: TrafficSpec
    ticks: int
    recorder_exit: int


def recorder_params(bag: Path, stats: Path, **extra) -> dict:
    params = {"output_dir": str(bag), "stats_path": str(stats), "expected_topics": list(RECORDED_TOPICS),
              "topics": list(RECORDED_TOPICS),
              "exclude_regex": "^/(rosout|parameter_events)$", "mode": "realtime", **extra}
    return {"/**": {"ros__parameters": params}}


def traffic_process(*args: str, timeout_s: float = 90.0) -> dict[str, int]:
    """Run ``python -m nd_tools.traffic ARGS`` (its own process, like a node of the graph) and return
    the count it published per topic."""
    result = subprocess.run([sys.executable, "-m", "nd_tools.traffic", *args], capture_output=True, text=True,
                            timeout=scaled(timeout_s))
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])["published"]


@pytest.fixture
def make_recorder_params():
    return recorder_params


@pytest.fixture
def run_traffic_process():
    return traffic_process


@pytest.fixture(scope="session")
def recorded_run(tmp_path_factory) -> RecordedRun:
    """1500 ticks of all the graph's topics published as a burst at 2 kHz (no backpressure; the
    writers keep every message), recorded, then the recorder stopped with SIGINT once its progress
    reached the last tick."""
    tmp = tmp_path_factory.mktemp("recorded_run")
    bag, stats = tmp / "bag", tmp / "recorder.stats.json"
    recorder = start_node("nd_tools.recorder_node", recorder_params(bag, stats), tmp, "recorder")
    try:
        published = traffic_process("--ticks", "1500", "--rate", "2000", "--depth", "2000", "--wait-ready", "30",
                                    "--final-wait", "30")
    finally:
        code = stop_process(recorder)
    return RecordedRun(bag, published, json.loads(stats.read_text()), TrafficSpec(), 1500, code)
