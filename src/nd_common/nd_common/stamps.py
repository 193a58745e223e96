"""Simulation time as integer nanoseconds, the key of every lock-step join."""

from __future__ import annotations

from builtin_interfaces.msg import Time

NS_PER_S = 1_000_000_000


def to_ns(stamp: Time) -> int:
    return stamp.sec * NS_PER_S + stamp.nanosec


def from_ns(t_ns: int) -> Time:
    sec, nanosec = divmod(int(t_ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def seconds(t_ns: int) -> float:
    return t_ns / NS_PER_S


def ns_from_seconds(t_s: float) -> int:
    return round(t_s * NS_PER_S)
