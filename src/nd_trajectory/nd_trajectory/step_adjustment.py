"""Capture-point step adjustment (ROS-free): the swing foot lands where the measured DCM says it must.

The linear inverted pendulum's divergent component of motion (DCM, the instantaneous capture point)
obeys xi' = omega (xi - p) (omega = sqrt(g / z_c), p the ZMP). Over the rest of a single support on
the planned ZMP, an error e = xi_measured - xi_planned grows as e exp(omega t), so at the planned
touchdown, T_r from now, it is e exp(omega T_r). Landing the swing foot that much away from its plan
puts the DCM where the plan has it relative to the new support foot (Koolen 2012, Englsberger 2015):

    delta = gain * shrink(e, deadband) * exp(omega T_r)                 (x, y; shrink: |e| - d along e)

bounded along the foot's axes (outward / inward, forward / backward: a foot never steps across the
other), low-passed (time constant ``time_constant_s``) and frozen ``freeze_before_touchdown_s``
before the planned touchdown. Every task is in the support foot's frame, which is the world's axes
moved to the planned foothold, so after the touchdown the rest of the plan follows the foot where it
landed; only the old support foot, now the swing foot, stands at -delta from where the new frame's
plan has it. Its target carries that offset (``carried_m``) until its own lift-off and sheds it over
its swing, reaching the plan's relative foothold before it lowers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from nd_common.dcm import pendulum_omega
from nd_trajectory.errors import TrajectoryError


@dataclass(frozen=True)
class StepAdjustmentConfig:
    """The law's gain (1), deadband (m), bounds (m), filter (s), freeze time (s) and pendulum height (m)."""

    com_height_m: float
    gain: float = 1.0
    deadband_m: float = 0.02
    max_outward_m: float = 0.15
    max_inward_m: float = 0.02
    max_forward_m: float = 0.10
    max_backward_m: float = 0.05
    time_constant_s: float = 0.03
    freeze_before_touchdown_s: float = 0.1

    def __post_init__(self) -> None:
        for key in ("com_height_m", "gain", "deadband_m", "max_outward_m", "max_inward_m", "max_forward_m",
                    "max_backward_m", "time_constant_s", "freeze_before_touchdown_s"):
            value = getattr(self, key)
            if not math.isfinite(value) or value < 0.0 or (key == "com_height_m" and value == 0.0):
                raise TrajectoryError(f"step adjustment {key} must be finite and >= 0 (com_height_m > 0)", got=value)

    @property
    def omega_per_s(self) -> float:
        """The pendulum's natural frequency sqrt(g / z_c)."""
        return pendulum_omega(self.com_height_m)


def shrink(error: NDArray[np.float64], deadband: float) -> NDArray[np.float64]:
    """``error`` shortened by ``deadband`` along itself (zero inside it)."""
    norm = float(np.linalg.norm(error))
    if norm <= deadband:
        return np.zeros_like(error)
    return error * ((norm - deadband) / norm)


def landing_offset(dcm_error_m: NDArray[np.float64], remaining_s: float, swing_side: str,
                   config: StepAdjustmentConfig) -> NDArray[np.float64]:
    """The bounded capture-point offset of the landing (x, y; m) for a horizontal DCM error (x, y)."""
    raw = config.gain * shrink(np.asarray(dcm_error_m, dtype=float)[:2], config.deadband_m) \
        * math.exp(config.omega_per_s * max(remaining_s, 0.0))
    outward = 1.0 if swing_side == "left" else -1.0  # +y is the left
    x = min(max(raw[0], -config.max_backward_m), config.max_forward_m)
    y = outward * min(max(outward * raw[1], -config.max_inward_m), config.max_outward_m)
    return np.array([x, y])


@dataclass
class StepAdjuster:
    """The landing offset of the current swing and the offset the new swing foot carries (x, y; m)."""

    config: StepAdjustmentConfig
    offset_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))
    offset_rate_m_s: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))
    carried_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(2))
    adjusted_steps: int = 0
    largest_m: float = 0.0
    landings: list[dict[str, float]] = field(default_factory=list)
    error_samples: int = 0
    error_square_sum: float = 0.0
    error_max_m: float = 0.0
    _adjusted_this_step: bool = False

    def update(self, dcm_error_m: NDArray[np.float64] | None, remaining_s: float | None, swing_side: str,
               dt_s: float) -> None:
        """One tick: ``remaining_s`` to the planned touchdown while the swing foot is lifted (None in double
        support: the offset holds); ``dcm_error_m`` None when no measurement is in (it holds too)."""
        self.offset_rate_m_s = np.zeros(2)
        if dcm_error_m is not None:
            size = float(np.linalg.norm(np.asarray(dcm_error_m)[:2]))
            self.error_samples += 1
            self.error_square_sum += size ** 2
            self.error_max_m = max(self.error_max_m, size)
        if remaining_s is None or dcm_error_m is None or remaining_s < self.config.freeze_before_touchdown_s:
            return
        target = landing_offset(dcm_error_m, remaining_s, swing_side, self.config)
        tau = self.config.time_constant_s
        alpha = 1.0 if tau <= 0.0 or dt_s <= 0.0 else 1.0 - math.exp(-dt_s / tau)
        step = alpha * (target - self.offset_m)
        self.offset_rate_m_s = step / dt_s if dt_s > 0.0 else np.zeros(2)
        self.offset_m = self.offset_m + step
        size = float(np.linalg.norm(self.offset_m))
        self.largest_m = max(self.largest_m, size)
        if size > 1e-3 and not self._adjusted_this_step:
            self._adjusted_this_step = True
            self.adjusted_steps += 1

    def switched(self, t_s: float) -> None:
        """The swing foot landed (the support switched): the old support foot stands at -offset in the new frame."""
        if self._adjusted_this_step or np.any(self.carried_m):
            self.landings.append({"t_s": t_s, "x_m": float(self.offset_m[0]), "y_m": float(self.offset_m[1])})
        self.carried_m = -self.offset_m
        self.offset_m = np.zeros(2)
        self.offset_rate_m_s = np.zeros(2)
        self._adjusted_this_step = False

    def swing_offset(self, shed: float, shed_rate_per_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The swing-foot target's offset (x, y) and its rate: the landing offset plus the carried one,
        (1 - shed) of it left (``shed`` 0 until the lift-off, 1 from the lower start on)."""
        return (self.offset_m + (1.0 - shed) * self.carried_m,
                self.offset_rate_m_s - shed_rate_per_s * self.carried_m)

    def statistics(self) -> dict[str, object]:
        rms = math.sqrt(self.error_square_sum / self.error_samples) if self.error_samples else 0.0
        return {"adjusted_steps": self.adjusted_steps, "largest_offset_m": self.largest_m, "landings": self.landings,
                "dcm_error_rms_m": rms, "dcm_error_max_m": self.error_max_m, "dcm_error_samples": self.error_samples}
