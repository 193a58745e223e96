"""Recorded runs end to end: the bag is complete (recorded count == published count, 0 lost) and
readable by both independent readers, for a robot-less DNN scenario and a full graph."""

import json
import subprocess
import sys

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def recorded_run(tmp_path, scenario: str, duration: str, *extra: str) -> tuple[dict, object]:
    out = tmp_path / scenario
    result = subprocess.run([sys.executable, "-m", "nd_tools.cli", "run", scenario, "--duration", duration, "-o", str(out),
                             "-q", *extra], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    return json.loads((out / "metrics.json").read_text()), out


@pytest.mark.parametrize("scenario, duration, topics", [
    ("dnn_circle", "1.0", {"/clock", "/nd_trajectory/reference", "/nd_trajectory/dnn"}),
    ("three_link_linear", "0.5", {"/clock", "/joint_states", "/joint_commands", "/nd_ik/joint_reference",
                                  "/nd_ik/condition_number", "/nd/markers"}),
])
def test_the_recording_holds_every_published_message(tmp_path, scenario, duration, topics):
    metrics, out = recorded_run(tmp_path, scenario, duration)
    recording = metrics["recording"]
    assert recording["finished_cleanly"] and recording["complete"], recording
    assert recording["published_minus_recorded"] == {} and recording["lost"] == 0
    from rosbags.highlevel import AnyReader

    with AnyReader([out / "bag"]) as reader:
        counts = {c.topic: 0 for c in reader.connections}
        for connection, _, raw in reader.messages():
            reader.deserialize(raw, connection.msgtype)
            counts[connection.topic] += 1
    assert topics <= set(counts)
    ticks = round(float(duration) * 1000)
    assert counts["/clock"] >= ticks
    assert (out / "plots").is_dir() and list((out / "plots").glob("*.png"))
