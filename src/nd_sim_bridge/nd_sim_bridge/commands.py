"""Validation of effort commands (ROS-free): nothing malformed ever reaches the simulator."""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class Rejection:
    reason: str
    detail: str


class CommandValidator:
    """Checks commands against the bridge's joint list and counts every rejection by reason.

    A JointState command must name every simulated joint exactly once (any order), with one
    finite effort per name, at most ``max_abs_effort`` in magnitude. A Float64MultiArray command
    (ros2_control's effort controller) must carry one such effort per joint in the bridge's
    ``joints`` order. A well-formed command stamped for another tick than the one it may answer is
    not an answer: ``check_stamp`` counts it in ``ignored`` (never applied; not a rejection,
    since the graph's own controller answers a re-sent state again, late).
    """

    def __init__(self, joint_names: Sequence[str], max_abs_effort: float = np.inf) -> None:
        self.joint_names = tuple(joint_names)
        self.max_abs_effort = max_abs_effort
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self.rejected: Counter[str] = Counter()
        self.ignored: Counter[str] = Counter()
        self.accepted = 0

    def check_stamp(self, stamp_ns: int, current_ns: int, stale_after_ns: int = 0) -> str | None:
        """None if a command stamped ``stamp_ns`` may act now (the current tick is ``current_ns``),
        else the reason it is ignored (counted): ``future_stamp`` (after the current tick),
        ``stale_stamp`` (more than ``stale_after_ns`` before it; 0 in lock-step: only the current
        tick is answered)."""
        if stamp_ns > current_ns:
            reason = "future_stamp"
        elif stamp_ns < current_ns - stale_after_ns:
            reason = "stale_stamp"
        else:
            return None
        self.ignored[reason] += 1
        return reason

    def _reject(self, reason: str, detail: str) -> Rejection:
        self.rejected[reason] += 1
        return Rejection(reason, detail)

    def _finite(self, efforts: NDArray[np.float64]) -> Rejection | None:
        if not np.all(np.isfinite(efforts)):
            bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(efforts))]
            return self._reject("non_finite", f"NaN/Inf effort for {bad}")
        if np.any(np.abs(efforts) > self.max_abs_effort):
            bad = [self.joint_names[i] for i in np.flatnonzero(np.abs(efforts) > self.max_abs_effort)]
            return self._reject("out_of_range", f"|effort| > {self.max_abs_effort:g} for {bad}")
        return None

    def from_joint_state(self, names: Sequence[str], efforts: Sequence[float]) -> NDArray[np.float64] | Rejection:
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

    def from_array(self, efforts: Sequence[float]) -> NDArray[np.float64] | Rejection:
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

    @property
    def ignored_total(self) -> int:
        return sum(self.ignored.values())

    def summary(self) -> str:
        """``"non_finite 40, wrong_length 31"``: the rejections by reason, most frequent first."""
        return ", ".join(f"{reason} {count}" for reason, count in self.rejected.most_common())
