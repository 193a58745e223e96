"""A bare 4-hop rclpy relay chain doing no work: the floor for the lock-step loop's cost.

A driver publishes a 28-joint JointState on /relay0, hops 0..3 forward /relay{i} -> /relay{i+1},
and the driver answers /relay4 with the next message: one round trip is one lock-step tick.

    python bench/relay_chain.py hop I          # one hop process
    python bench/relay_chain.py driver TICKS   # the driver; prints ms/tick
    python bench/relay_chain.py composed TICKS # driver and hops in one process, one executor
"""

from __future__ import annotations

import contextlib
import sys
import time

import rclpy
from sensor_msgs.msg import JointState

from nd_common.env import ensure_loopback_discovery
from nd_common.node import make_executor
from nd_common.qos import DATA_QOS

JOINTS = 28
HOPS = 4
WARMUP_TICKS = 50


def make_hop(index: int):
    node = rclpy.create_node(f"relay_hop{index}")
    publisher = node.create_publisher(JointState, f"/relay{index + 1}", DATA_QOS)
    node.create_subscription(JointState, f"/relay{index}", publisher.publish, DATA_QOS)
    return node


class Driver:
    def __init__(self, ticks: int) -> None:
        self.node = rclpy.create_node("relay_driver")
        self.publisher = self.node.create_publisher(JointState, "/relay0", DATA_QOS)
        self.node.create_subscription(JointState, f"/relay{HOPS}", self.on_return, DATA_QOS)
        self.msg = JointState(name=[f"j{i}" for i in range(JOINTS)], position=[0.0] * JOINTS,
                              velocity=[0.0] * JOINTS, effort=[0.0] * JOINTS)
        self.ticks, self.k, self.start, self.result = ticks, 0, 0.0, None
        self.timer = self.node.create_timer(0.2, self.send)  # resend until the chain has matched

    def send(self) -> None:
        self.msg.header.stamp.sec = self.k
        self.publisher.publish(self.msg)

    def on_return(self, msg: JointState) -> None:
        if msg.header.stamp.sec != self.k:
            return
        self.timer.cancel()
        self.k += 1
        if self.k == WARMUP_TICKS:
            self.start = time.perf_counter()
        if self.k == WARMUP_TICKS + self.ticks:
            self.result = (time.perf_counter() - self.start) / self.ticks
            return
        self.send()


def spin(executor, until) -> None:
    while rclpy.ok() and not until():
        executor.spin_once(timeout_sec=0.1)


def main() -> None:
    ensure_loopback_discovery()
    role = sys.argv[1]
    rclpy.init()
    executor = make_executor()
    if role == "hop":
        executor.add_node(make_hop(int(sys.argv[2])))
        with contextlib.suppress(KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
            spin(executor, lambda: False)
        return
    driver = Driver(int(sys.argv[2]))
    executor.add_node(driver.node)
    if role == "composed":
        for i in range(HOPS):
            executor.add_node(make_hop(i))
    spin(executor, lambda: driver.result is not None)
    print(f"{driver.result * 1e3:.4f}")
    rclpy.shutdown()


if __name__ == "__main__":
    main()
