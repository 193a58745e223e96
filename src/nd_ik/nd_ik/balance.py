"""Balance feedback: the COM target corrected by the measured divergent component of motion (DCM).

The linear inverted pendulum (COM height z_c above the ground, omega = sqrt(g / z_c)) splits into a
stable part and the divergent component of motion (Takenaka 2009, Englsberger 2015)

    xi = c + c' / omega,        xi' = omega (xi - p)             (p: the ZMP)

so a DCM ahead of its plan keeps running away unless the ZMP moves ahead of it. A stiff joint
controller that tracks a COM target behind the measured COM pushes the ZMP forward (to pull the COM
back the floor must push from ahead of it), so the horizontal COM target is moved against the DCM
error:

    c_target = c_ref + u,       u = -k_xi (xi_measured - xi_ref)                 (x, y only)

clipped to ``max_offset_m`` and low-passed (u_f' = (u - u_f) / tau, which also gives the target's
rate: c_target' = c_ref' + u_f'). With ideal tracking of the target the COM error e = c - c_ref obeys
e' = -omega (1 + k_xi) / k_xi e: it decays for every k_xi > 0.

The target is not tracked ideally: the joint controller lags it, and the velocity term closes a loop
of gain about k_xi / (omega tau) at frequencies above 1 / tau (measured COM rate -> target -> joints ->
COM rate). That loop must stay below one, so the measured COM velocity is low-passed too
(``velocity_time_constant_s``) and tau is a design choice, not a smoothing detail.

Both DCMs are in the support foot's frame (the IK's base). The measured one (``measurement``):

* ``base_pose``: the COM from the joints and the measured base pose, in the support foot's *level*
  frame (its position, its yaw, gravity's vertical), its rate by differencing solves and low-passing;
  right while that foot rolls on a sole edge, which the joints alone cannot see;
* ``joints``: the COM and its rate from the joints and joint rates relative to the support foot,
  exact only while that foot lies flat (a rocking foot's ankle rate reads as a fast COM).

The support foot's tilt (``tilt_of``: its roll and pitch, R_foot = yaw(R_foot) T) is measured with
the base pose and reported (``TiltStatistics``). Re-expressing the torso, swing-foot or all targets
through T, so that they hold in the level frame while the foot rolls, was tried and fell in every
variant (src/nd_ik/README.md, "Balance feedback").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.errors import ConfigError
from nd_common.records import TaskSample

GRAVITY_M_S2 = 9.81
HORIZONTAL = slice(0, 2)


@dataclass(frozen=True)
class DcmFeedbackConfig:
    """Gain k_xi (1), pendulum height (m), offset bound (m), the offset's and the measured COM
    velocity's low-pass time constants (s; 0 = none)."""

    gain: float
    com_height_m: float
    max_offset_m: float
    time_constant_s: float = 0.0
    velocity_time_constant_s: float = 0.0

    def __post_init__(self) -> None:
        for key, value, low in (("gain", self.gain, 0.0), ("com_height_m", self.com_height_m, 1e-6),
                                ("max_offset_m", self.max_offset_m, 0.0), ("time_constant_s", self.time_constant_s, 0.0),
                                ("velocity_time_constant_s", self.velocity_time_constant_s, 0.0)):
            if not math.isfinite(value) or value < low:
                raise ConfigError(f"balance.{key}", f"must be finite and >= {low}", got=value)

    @property
    def omega_per_s(self) -> float:
        """The pendulum's natural frequency sqrt(g / z_c)."""
        return math.sqrt(GRAVITY_M_S2 / self.com_height_m)


def divergent_component(position: NDArray[np.float64], velocity: NDArray[np.float64],
                        omega_per_s: float) -> NDArray[np.float64]:
    """xi = c + c' / omega (the DCM, also the instantaneous capture point)."""
    return position + velocity / omega_per_s


def yaw_rotation(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rotation about the world's vertical with the heading (x axis) of ``rotation``."""
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def point_in_level_frame(point_world: NDArray[np.float64], frame_rotation: NDArray[np.float64],
                         frame_origin: NDArray[np.float64]) -> NDArray[np.float64]:
    """A world point in the frame at ``frame_origin`` with the yaw of ``frame_rotation`` and a vertical z."""
    point: NDArray[np.float64] = yaw_rotation(frame_rotation).T @ (np.asarray(point_world, dtype=float) - frame_origin)
    return point


def tilt_of(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """A frame's roll and pitch: its rotation in its own level frame (R = yaw(R) T; T = I when level)."""
    tilt: NDArray[np.float64] = yaw_rotation(rotation).T @ rotation
    return tilt


def tilt_angle_rad(tilt: NDArray[np.float64]) -> float:
    """The angle of a tilt rotation (rad): |log(T)|."""
    return float(np.linalg.norm(pin.log3(tilt)))


@dataclass
class RmsMax:
    """Running RMS and largest of a non-negative quantity."""

    samples: int = 0
    square_sum: float = 0.0
    max: float = 0.0

    def add(self, value: float) -> None:
        self.samples += 1
        self.square_sum += value ** 2
        self.max = max(self.max, value)

    @property
    def rms(self) -> float:
        return math.sqrt(self.square_sum / self.samples) if self.samples else 0.0


class TiltStatistics(RmsMax):
    """RMS and largest of the support foot's measured tilt angle (added in rad, reported in degrees)."""

    def statistics(self) -> dict[str, float]:
        return {"support_tilt_rms_deg": math.degrees(self.rms), "support_tilt_max_deg": math.degrees(self.max)}


@dataclass
class DifferencedVelocity:
    """The rate of a measured point from its successive samples (backward difference; none across a reset)."""

    previous: NDArray[np.float64] | None = None

    def update(self, position: NDArray[np.float64], dt_s: float) -> NDArray[np.float64] | None:
        """The rate since the previous sample, None for the first one after a reset."""
        velocity = None if self.previous is None or dt_s <= 0.0 else (position - self.previous) / dt_s
        self.previous = np.array(position, dtype=float)
        return velocity

    def reset(self) -> None:
        self.previous = None


@dataclass
class DcmFeedback:
    """The corrected COM target (module docstring), with the offset's state and its statistics."""

    config: DcmFeedbackConfig
    offset_m: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    com_velocity_m_s: NDArray[np.float64] | None = None  # the low-passed measured COM velocity
    saturated: int = 0
    max_offset_seen_m: float = 0.0
    error_m: RmsMax = field(default_factory=RmsMax)  # the horizontal DCM error

    def correct(self, reference: TaskSample, measured: TaskSample, dt_s: float, engaged: bool = True) -> TaskSample:
        """The COM target ``reference`` moved against the DCM error of ``measured`` (both in one frame).

        Not ``engaged`` (e.g. before the harness lets go): the velocity filter runs, the target is the
        reference."""
        velocity = self._filtered_velocity(measured.linear_velocity, dt_s)
        if not engaged:
            return reference
        omega = self.config.omega_per_s
        error = (divergent_component(measured.position, velocity, omega)
                 - divergent_component(reference.position, reference.linear_velocity, omega))
        error[2] = 0.0
        command = -self.config.gain * error
        norm = float(np.linalg.norm(command[HORIZONTAL]))
        if norm > self.config.max_offset_m:
            command *= self.config.max_offset_m / norm
            self.saturated += 1
        tau = self.config.time_constant_s
        if tau > 0.0 and dt_s > 0.0:
            alpha = 1.0 - math.exp(-dt_s / tau)  # the exact first-order hold of u_f' = (u - u_f) / tau
            rate = (command - self.offset_m) * alpha / dt_s
            self.offset_m = self.offset_m + alpha * (command - self.offset_m)
        else:
            rate = np.zeros(3)
            self.offset_m = command
        self._record(float(np.linalg.norm(error[HORIZONTAL])))
        return TaskSample(reference.name, reference.position + self.offset_m, reference.quaternion_xyzw,
                          reference.linear_velocity + rate, reference.angular_velocity,
                          reference.linear_acceleration, reference.angular_acceleration)

    def _filtered_velocity(self, velocity: NDArray[np.float64], dt_s: float) -> NDArray[np.float64]:
        tau = self.config.velocity_time_constant_s
        if self.com_velocity_m_s is None or tau <= 0.0:
            self.com_velocity_m_s = np.array(velocity, dtype=float)
        elif dt_s > 0.0:
            self.com_velocity_m_s = self.com_velocity_m_s + (1.0 - math.exp(-dt_s / tau)) * (velocity - self.com_velocity_m_s)
        return self.com_velocity_m_s

    def rebase(self, rotation_new_from_old: NDArray[np.float64]) -> None:
        """The support foot changed: express the offset and the filtered velocity in the new foot's axes."""
        self.offset_m = rotation_new_from_old @ self.offset_m
        self.offset_m[2] = 0.0
        if self.com_velocity_m_s is not None:
            self.com_velocity_m_s = rotation_new_from_old @ self.com_velocity_m_s

    def _record(self, error_m: float) -> None:
        self.error_m.add(error_m)
        self.max_offset_seen_m = max(self.max_offset_seen_m, float(np.linalg.norm(self.offset_m[HORIZONTAL])))

    def statistics(self) -> dict[str, float | int]:
        return {"gain": self.config.gain, "omega_per_s": self.config.omega_per_s, "samples": self.error_m.samples,
                "dcm_error_rms_m": self.error_m.rms, "dcm_error_max_m": self.error_m.max,
                "offset_max_m": self.max_offset_seen_m, "saturated_samples": self.saturated}
