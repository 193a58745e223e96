"""Validation of effort commands (ROS-free): nothing malformed ever reaches the simulator."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Rejection:
    reason: str
    detail: str


class CommandValidator:
    """Checks commands against the bridge's joint list and counts every rejection by reason.

    A JointState command must name every simulated joint exactly once (any order), with one
    finite effort per name. A Float64MultiArray command (ros2_control's effort controller) must
    carry one finite effort per joint in the bridge's ``joints`` order.
    """

    def __init__(self, joint_names: Sequence[str]) -> None:
        self.joint_names = tuple(joint_names)
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self.rejected: Counter[str] = Counter()
        self.accepted = 0

    def _reject(self, reason: str, detail: str) -> Rejection:
        self.rejected[reason] += 1
        return Rejection(reason, detail)

    def _finite(self, efforts: np.ndarray) -> Rejection | None:
        if not np.all(np.isfinite(efforts)):
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(efforts))]
            return self._reject("non_finite", f"NaN/Inf effort for {bad}")
        return None

    def from_joint_state(self, names: Sequence[str], efforts: Sequence[float]) -> np.ndarray | Rejection:
        if len(names) != len(efforts):
            return self._reject("wrong_length", f"{len(names)} names but {len(efforts)} efforts")
        unknown = [n for n in names if n not in self._index]
        if unknown:
            return self._reject("unknown_joint", f"unknown joints {unknown}")
        if len(set(names)) != len(names):
            return self._reject("duplicate_joint", "a joint is named twice")
        if len(names) != len(self.joint_names):
            missing = [n for n in self.joint_names if n not in names]
            return self._reject("missing_joint", f"missing joints {missing}")
        ordered = np.empty(len(self.joint_names))
        ordered[[self._index[n] for n in names]] = np.asarray(efforts, dtype=float)
        problem = self._finite(ordered)
        if problem:
            return problem
        self.accepted += 1
        return ordered

    def from_array(self, efforts: Sequence[float]) -> np.ndarray | Rejection:
        values = np.asarray(efforts, dtype=float)
        if values.shape != (len(self.joint_names),):
            return self._reject("wrong_length", f"expected {len(self.joint_names)} efforts, got {values.size}")
        problem = self._finite(values)
        if problem:
            return problem
        self.accepted += 1
        return values

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())
