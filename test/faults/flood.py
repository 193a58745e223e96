"""A foreign publisher for the fault matrix: floods /joint_commands and /effort_controller/commands
with junk at a target rate for a bounded time, then prints what it sent as JSON.

Usage: python flood.py DURATION_S RATE_HZ [JOINTS...]   (run on the graph's ROS domain)

Junk: NaN, Inf and 1e300 efforts, the wrong number of efforts, unknown joint names, and well-formed
commands stamped for no tick the bridge can be at (stamp 0 after the start, or a day ahead).
"""

from __future__ import annotations

import json
import math
import sys
import time
from collections import Counter

import rclpy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from nd_common.env import ensure_loopback_discovery
from nd_common.qos import DATA_QOS

NODE_NAME = "nd_fault_flood"
FUTURE_S = 86_400


def junk(joints: list[str]) -> list[tuple[str, object]]:
    n = len(joints)

    def state(names, efforts, sec):
        msg = JointState()
        msg.header.stamp.sec = sec
        msg.name = list(names)
        msg.effort = [float(e) for e in efforts]
        return msg

    return [
        ("joint_state_nan", state(joints, [math.nan] * n, 0)),
        ("joint_state_inf", state(joints, [math.inf] * n, FUTURE_S)),
        ("joint_state_1e300", state(joints, [1e300] * n, 0)),
        ("joint_state_wrong_length", state(joints, [1.0] * (n + 1), FUTURE_S)),
        ("joint_state_unknown_names", state([f"no_such_{j}" for j in joints], [1.0] * n, 0)),
        ("joint_state_stale_stamp", state(joints, [5.0] * n, 0)),
        ("joint_state_future_stamp", state(joints, [5.0] * n, FUTURE_S)),
        ("array_nan", Float64MultiArray(data=[math.nan] * n)),
        ("array_inf", Float64MultiArray(data=[-math.inf] * n)),
        ("array_1e300", Float64MultiArray(data=[1e300] * n)),
        ("array_wrong_length", Float64MultiArray(data=[1.0] * (n + 2))),
    ]


def main() -> None:
    duration_s, rate_hz = float(sys.argv[1]), float(sys.argv[2])
    joints = sys.argv[3:] or ["joint1", "joint2", "joint3"]
    ensure_loopback_discovery()
    rclpy.init()
    node = rclpy.create_node(NODE_NAME)
    publishers = {JointState: node.create_publisher(JointState, "/joint_commands", DATA_QOS),
                  Float64MultiArray: node.create_publisher(Float64MultiArray, "/effort_controller/commands", DATA_QOS)}
    messages = junk(joints)
    sent: Counter[str] = Counter()
    period_s = 1.0 / rate_hz
    print("flooding", flush=True)  # the publishers exist: the fault starts now
    start = time.monotonic()
    next_send = start
    k = 0
    while (now := time.monotonic()) - start < duration_s:
        if now < next_send:
            time.sleep(min(next_send - now, 0.001))
            continue
        kind, msg = messages[k % len(messages)]
        publishers[type(msg)].publish(msg)
        sent[kind] += 1
        k += 1
        next_send += period_s
    elapsed = time.monotonic() - start
    print(json.dumps({"sent": dict(sent), "total": k, "elapsed_s": elapsed, "rate_hz": k / elapsed}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
