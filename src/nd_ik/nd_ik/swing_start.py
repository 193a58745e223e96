"""The swing from where the foot stands (ROS-free).

At a support switch the new swing foot's target is its planned footstep, a few millimetres from where the
foot stands; the IK then pulls the unloading foot towards the plan, and the last of its load cannot hold it
(the foot is dragged before it lifts). :class:`SwingStartOffset` adds the offset d = p_stands - p_planned
(the new swing foot in the new support frame at the switch, minus its target) to the swing-foot target:
held for ``hold_s`` (double support), then blended out over ``blend_s`` (the swing) with a quintic
smoothstep, so the target is continuous with the foot at the switch and on the plan at touchdown:

    p_target(t) = p_planned(t) + w(t) d,   w = 1 - s((t - t_switch - hold_s) / blend_s),
    s(u) = 10 u^3 - 15 u^4 + 6 u^5 (zero rate and acceleration at both ends).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from nd_common.records import TaskReference


class SwingStartOffset:
    """The swing-foot target offset after each switch (``begin``), applied to each solve's reference."""

    def __init__(self, hold_s: float, blend_s: float, task: str = "swing_foot") -> None:
        if hold_s < 0.0 or blend_s <= 0.0:
            raise ValueError(f"hold_s must be >= 0 and blend_s > 0 (got {hold_s}, {blend_s})")
        self.hold_s, self.blend_s, self.task = float(hold_s), float(blend_s), task
        self.offset_m: NDArray[np.float64] | None = None
        self.since_s = 0.0

    def begin(self, t_s: float, offset_m: NDArray[np.float64]) -> None:
        self.offset_m = np.asarray(offset_m, dtype=float).copy()
        self.since_s = float(t_s)

    def weight(self, t_s: float) -> tuple[float, float, float]:
        """w, dw/dt, d²w/dt² at ``t_s``."""
        u = (t_s - self.since_s - self.hold_s) / self.blend_s
        if u <= 0.0:
            return 1.0, 0.0, 0.0
        if u >= 1.0:
            return 0.0, 0.0, 0.0
        s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
        s1 = 30.0 * u * u * (1.0 - u) ** 2
        s2 = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
        return 1.0 - s, -s1 / self.blend_s, -s2 / self.blend_s**2

    def applied(self, reference: TaskReference, t_s: float) -> TaskReference:
        """``reference`` with the offset added to its swing-foot target (unchanged before the first switch,
        after the blend, and without a swing-foot task)."""
        sample = reference.tasks.get(self.task)
        if self.offset_m is None or sample is None:
            return reference
        w, w1, w2 = self.weight(t_s)
        if w == 0.0 and w1 == 0.0:
            return reference
        shifted = dataclasses.replace(sample, position=sample.position + w * self.offset_m,
                                      linear_velocity=sample.linear_velocity + w1 * self.offset_m,
                                      linear_acceleration=sample.linear_acceleration + w2 * self.offset_m)
        return dataclasses.replace(reference, tasks={**reference.tasks, self.task: shifted})
