"""The trajectory source at a divisor of the control rate (``nd_trajectory.rate_divisor``, ROS-free).

The source (the DNN, or the analytic curves) is stepped on every n-th tick, over the time since its
last step; on the ticks in between its last output is carried forward at constant acceleration
(``nd_common.extrapolation``, the IK's formula): every task's value, rate and acceleration, the phase
at the cycle frequency and the desired curve at that phase (so desired-vs-learned figures measure
what is published). The oscillator fields (state, feedback and relay inputs) stay those of the last
step: nothing integrates the oscillator in between.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_common.extrapolation import constant_acceleration
from nd_trajectory.dnn import DnnOutput
from nd_trajectory.sources import ReferenceSource


def extrapolated(output: DnnOutput, h_s: float, phase_rate_rad_s: float,
                 desired_at: Callable[[float], dict[str, NDArray[np.float64]]] | None = None) -> DnnOutput:
    """``output`` carried forward by h_s: tasks at constant acceleration, phase + ω h (mod 2π), and the
    desired curves at that phase (``desired_at``; without it the output's own)."""
    tasks = {name: constant_acceleration(value, rate, acceleration, h_s)
             for name, (value, rate, acceleration) in output.tasks.items()}
    phase = (output.phase_rad + phase_rate_rad_s * h_s) % (2 * math.pi)
    return dataclasses.replace(output, time_s=output.time_s + h_s, tasks=tasks, phase_rad=phase,
                               desired=output.desired if desired_at is None else desired_at(phase))


class EveryNthTick:
    """A :class:`~nd_trajectory.sources.ReferenceSource` stepped every ``divisor``-th ``advance``
    (module docstring); divisor 1 passes every call through unchanged."""

    def __init__(self, source: ReferenceSource, divisor: int) -> None:
        if divisor < 1:
            raise ValueError(f"rate divisor must be at least 1, got {divisor}")
        self.source = source
        self.divisor = divisor
        self.extrapolated_ticks = 0
        self._last: DnnOutput | None = None
        self._ticks = 0
        self._pending_s = 0.0

    def start(self, t_s: float) -> DnnOutput:
        self._last = self.source.start(t_s)
        self._ticks, self._pending_s = 0, 0.0
        return self._last

    def advance(self, dt_s: float) -> DnnOutput:
        """The source stepped over the time since its last step (every divisor-th call), or its last output
        extrapolated to now."""
        if self._last is None:
            raise RuntimeError("advance before start")
        self._ticks += 1
        self._pending_s += dt_s
        if self._ticks % self.divisor == 0:
            self._last = self.source.advance(self._pending_s)
            self._pending_s = 0.0
            return self._last
        self.extrapolated_ticks += 1
        return extrapolated(self._last, self._pending_s, self.source.phase_rate_rad_s, self.source.desired_at)

    @property
    def phase_rate_rad_s(self) -> float:
        return self.source.phase_rate_rad_s

    def desired_at(self, phase_rad: float) -> dict[str, NDArray[np.float64]]:
        return self.source.desired_at(phase_rad)

    def statistics(self) -> dict[str, Any]:
        return {**self.source.statistics(), "rate_divisor": self.divisor,
                "extrapolated_ticks": self.extrapolated_ticks}
