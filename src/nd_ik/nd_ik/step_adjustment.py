"""Step adjustment: the swing foot's landing moved by the measured DCM error (capture-point stepping).

A push that moves the divergent component of motion (``nd_ik.balance``, xi = c + c' / omega) farther
than the ankles can hold it, the ZMP being bounded by the support sole, is caught by stepping: the
next ZMP lands where the DCM will be. xi's error grows as e(t) = e(t0) exp(omega (t - t0)) until
the touchdown, so a landing moved by

    delta = k_step (|e| - d) e / |e|        for |e| > d, else 0          (horizontal, support-foot frame)

puts the new sole under the error it has grown to when k_step ~ exp(omega t_remaining) (the swing's
remaining time, unknown to the IK: k_step is a design choice). The deadband d keeps the unpushed
gait's DCM error (its ankle strategy) from moving the feet. delta is bounded per axis of the swing
foot (forward / backward, outward / inward: the inward bound keeps the feet from crossing) and
latched for the step: the landing follows the largest command of the step, not the latest (the swing
leg's own motion moves the measured COM, and a landing that comes back halfway lands nowhere useful).
The applied offset follows it low-passed (tau) and rate-bounded (``max_speed_m_s``: a swing foot
thrown sideways at metres per second kicks the stance leg over; ``return_speed_m_s`` while the offset
shrinks, the foot returning to its plan over its swing); its rate is added to the target's velocity.

The offset may change only while the swing foot is lifted (its target and its measured position above
its height at the step's start by ``lifted_height_m``): a foot on the ground would be dragged. At the support switch the adjusted
foot becomes the support and the old support foot the swing foot; in the new frame that foot lies
at -R delta from its planned place (R: the rotation from the old support frame to the new), so the
offset starts there and holds it until the foot lifts, then decays to the new command (0 when the
DCM is back within the deadband): the next step lands where planned relative to the new support.

The plan's COM moves with the feet it planned: in the new support frame its target is -R delta from
where the old frame's target was, a step the IK would read as a COM rate of delta / dt, and the
measured DCM would read as an error of delta (and step back by it). So at the switch the COM target
takes the offset -R delta too and returns to the plan from there, c_offset' = -c_offset / tau_c
(``com_return_time_constant_s``), its rate added to the target's velocity; the DCM feedback then
compares the measured DCM with that shifted target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_common.errors import ConfigError
from nd_common.records import TaskSample

HORIZONTAL = slice(0, 2)


@dataclass(frozen=True)
class StepAdjustmentConfig:
    """Gain k_step (1), deadband d (m), the landing offset's bounds along the swing foot's axes (m),
    the lifted height from which the landing may move (m), the offset's low-pass time constant (s)."""

    gain: float
    deadband_m: float
    max_forward_m: float
    max_backward_m: float
    max_outward_m: float
    max_inward_m: float
    lifted_height_m: float
    time_constant_s: float
    com_return_time_constant_s: float = 0.5
    max_speed_m_s: float = 0.5
    return_speed_m_s: float = 0.25

    def __post_init__(self) -> None:
        for key in ("gain", "deadband_m", "max_forward_m", "max_backward_m", "max_outward_m", "max_inward_m",
                    "lifted_height_m", "time_constant_s", "com_return_time_constant_s", "max_speed_m_s", "return_speed_m_s"):
            value = getattr(self, key)
            if not math.isfinite(value) or value < 0.0:
                raise ConfigError(f"step_adjustment.{key}", "must be finite and >= 0", got=value)


def landing_command(dcm_error_m: NDArray[np.float64], swing_side_sign: float,
                    config: StepAdjustmentConfig) -> NDArray[np.float64]:
    """delta (module docstring) for a horizontal DCM error in the support foot's frame, bounded along x
    (forward +) and y (outward = the swing foot's side, ``swing_side_sign`` +1 left of the support foot)."""
    error = np.zeros(3)
    error[HORIZONTAL] = dcm_error_m[HORIZONTAL]
    norm = float(np.linalg.norm(error))
    if norm <= config.deadband_m:
        return np.zeros(3)
    command = config.gain * (norm - config.deadband_m) / norm * error
    command[0] = min(max(command[0], -config.max_backward_m), config.max_forward_m)
    outward = command[1] * swing_side_sign
    command[1] = swing_side_sign * min(max(outward, -config.max_inward_m), config.max_outward_m)
    return command


@dataclass
class StepAdjustment:
    """The applied landing offset (support-foot frame) and its statistics (module docstring)."""

    config: StepAdjustmentConfig
    offset_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))  # the swing foot's
    com_offset_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))  # the COM target's, since a switch
    adjusting_samples: int = 0  # ticks with a non-zero command
    max_command_m: float = 0.0
    max_offset_m: float = 0.0
    adjusted_steps: list[dict[str, Any]] = field(default_factory=list)  # per switch: the landing offset it carried
    _step_max_m: float = 0.0
    _ground_height_m: float | None = None  # the swing target's height at the step's first sample
    _step_command_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))  # the step's largest command

    def adjust(self, swing: TaskSample, dcm_error_m: NDArray[np.float64] | None, dt_s: float,
               measured_height_m: float | None = None) -> TaskSample:
        """The swing-foot target ``swing`` moved by the offset; the offset follows the command while the
        foot is lifted (its target and, when given, its measured height ``measured_height_m``, both in the
        support foot's frame: a foot that touched down early is not dragged) and a DCM error is given (the
        feedback engaged)."""
        if self._ground_height_m is None:
            self._ground_height_m = float(swing.position[2])
        clearance = self._ground_height_m + self.config.lifted_height_m
        lifted = bool(swing.position[2] > clearance and (measured_height_m is None or measured_height_m > clearance))
        rate = np.zeros(3)
        if lifted and dcm_error_m is not None:
            side = 1.0 if swing.position[1] >= 0.0 else -1.0
            command = landing_command(dcm_error_m, side, self.config)
            norm = float(np.linalg.norm(command))
            if norm > 0.0:
                self.adjusting_samples += 1
                self.max_command_m = max(self.max_command_m, norm)
            if norm >= float(np.linalg.norm(self._step_command_m)):
                self._step_command_m = command
            tau = self.config.time_constant_s
            alpha = 1.0 - math.exp(-dt_s / tau) if tau > 0.0 and dt_s > 0.0 else 1.0
            change = alpha * (self._step_command_m - self.offset_m)
            if dt_s > 0.0:
                returning = float(np.linalg.norm(self._step_command_m)) < float(np.linalg.norm(self.offset_m))
                speed = self.config.return_speed_m_s if returning else self.config.max_speed_m_s
                step_bound = speed * dt_s
                size = float(np.linalg.norm(change))
                if size > step_bound:
                    change *= step_bound / size
                rate = change / dt_s
            self.offset_m = self.offset_m + change
        size = float(np.linalg.norm(self.offset_m))
        self.max_offset_m = max(self.max_offset_m, size)
        self._step_max_m = max(self._step_max_m, size)
        if not self.offset_m.any():
            return swing
        return TaskSample(swing.name, swing.position + self.offset_m, swing.quaternion_xyzw,
                          swing.linear_velocity + rate, swing.angular_velocity, swing.linear_acceleration,
                          swing.angular_acceleration)

    def shift_com(self, com: TaskSample, dt_s: float) -> TaskSample:
        """The COM target ``com`` with the offset carried from the last switch, returning to the plan."""
        if not self.com_offset_m.any():
            return com
        tau = self.config.com_return_time_constant_s
        decay = math.exp(-dt_s / tau) if tau > 0.0 and dt_s > 0.0 else (0.0 if dt_s > 0.0 else 1.0)
        previous = self.com_offset_m
        self.com_offset_m = previous * decay
        rate = (self.com_offset_m - previous) / dt_s if dt_s > 0.0 else np.zeros(3)
        if float(np.linalg.norm(self.com_offset_m)) < 1e-9:
            self.com_offset_m = np.zeros(3)
        return TaskSample(com.name, com.position + self.com_offset_m, com.quaternion_xyzw,
                          com.linear_velocity + rate, com.angular_velocity, com.linear_acceleration,
                          com.angular_acceleration)

    def switch_support(self, rotation_new_from_old: NDArray[np.float64], t_s: float) -> None:
        """The adjusted foot became the support: the old support foot's and the COM target's offsets from
        their plan in the new frame, -R delta (the COM's added to what is left of the previous one)."""
        landed = self.offset_m.copy()
        self.adjusted_steps.append({"t_s": t_s, "landing_offset_m": landed[HORIZONTAL].tolist(),
                                    "step_max_offset_m": self._step_max_m})
        self.offset_m = -(rotation_new_from_old @ landed)
        self.offset_m[2] = 0.0
        self.com_offset_m = rotation_new_from_old @ self.com_offset_m + self.offset_m
        self._step_max_m = float(np.linalg.norm(self.offset_m))
        self._ground_height_m = None
        self._step_command_m = np.zeros(3)

    def statistics(self) -> dict[str, Any]:
        landed = [float(np.linalg.norm(step["landing_offset_m"])) for step in self.adjusted_steps]
        return {"gain": self.config.gain, "deadband_m": self.config.deadband_m,
                "adjusting_samples": self.adjusting_samples, "max_command_m": self.max_command_m,
                "max_offset_m": self.max_offset_m, "largest_landing_offset_m": max(landed, default=0.0),
                "steps": self.adjusted_steps}
