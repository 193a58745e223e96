"""The statically stable gaits of thesis section 8.5.2 (ROS-free): the curves, the footstep plan and
the support-foot state machine.

Design (world frame = the simulator's, x forward, y left, z up; foot points are the foot *link*
frames, i.e. the ankles, ``ankle_height_m`` above the ground when flat; the COM is over a foot when
it is above that foot's sole centre, ``sole_offset_x_m`` ahead of the ankle):

- The start stance has the feet one step apart (the first support foot ahead): footstep j has its
  sole centre at x = (j - 1/2) s, y = +-w/2 (j = 0 the back foot, j = 1 the first support foot, and
  step n lands footstep n + 2). The COM starts at the centre between the soles.
- Each step n (gait phase Θ in [nπ, (n+1)π), two steps per oscillator cycle) is: the end of a
  double support (the COM finishes its shift onto the support foot, first half of the step's
  ``double_support_fraction``), single support (the swing foot is *lifted* by ``swing_height_m``,
  then *moved* forward by 2 s, then *lowered*: lift : move : lower = ``lift_fraction`` :
  rest : ``lower_fraction`` of the single support), touchdown, and the first half of the next double
  support (the COM starts moving to the landed foot). The COM stays over the support foot in single
  support and moves only in double support (statically stable); from the start's centre the first
  shift is half the foot separation sideways and half a step forward. Every segment is a quintic
  smoothstep, so positions, rates and accelerations are continuous and zero at the segment ends.
- A world-frame walk is not periodic (everything advances by 2 s per cycle); in the frame that
  moves forward at the mean walking speed v = s / T_step it is. The DNN's networks learn the curves
  in that moving frame (:class:`GaitCurve`, period 2π = two steps); :meth:`Gait.world_from_moving`
  adds the frame's motion back. The trajectory node then expresses them in the current support
  foot's frame (planned footstep), which is where the jumps of thesis figs. 8.12/8.13 come from.
- Gait 2: each hand's x follows the swing-foot x curve (the hand opposite the swing foot swings
  forward with it): x_hand = x_com + hand_offset_x ± g (x_right_foot - x_left_foot) / 2 (+ for the
  left hand), computed from the learned feet and COM (no extra network).

:class:`SupportStateMachine` is the switching logic: the support foot changes at the planned
touchdown once the contact state confirms the swing foot is down; while the gait has reached
touchdown but the foot is not down yet, the gait clock waits (touchdown is an event, not a time),
up to ``touchdown_timeout_s``, after which it switches anyway (counted). With ``wait="swing_foot"`` the
gait clock goes on while the switch waits (a dynamic gait's COM must not stop mid-stride); the walk then
holds the swing foot's target where the wait began.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.curves import Curve
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.zmp_preview import PreviewConfig, PreviewTrajectory, preview_com

SIDES = ("left", "right")
GAIT_CURVES = ("left_foot", "right_foot", "com")
COM_MODELS = ("quasi_static", "zmp_preview")
SWING_PROFILES = ("lift_move_lower", "arc")
#: what waits for a late touchdown (SupportStateMachine)
TOUCHDOWN_WAITS = ("gait_clock", "swing_foot")
#: the dynamic gait's periodic cycle is taken from a walk this long, at cycle PERIODIC_CYCLE (steps 6, 7)
PERIODIC_PLAN_STEPS = 12
PERIODIC_CYCLE = 3
_DYNAMIC_KEYS = ("preview_s", "preview_dt_s", "preview_jerk_weight")
TWO_PI = 2.0 * math.pi


def other(side: str) -> str:
    return "right" if side == "left" else "left"


def smoothstep5(u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Quintic 10u³ - 15u⁴ + 6u⁵ on [0, 1] (clipped outside) and its first two derivatives in u."""
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) ** 2, 60 * u * (1 - u) * (1 - 2 * u)


@dataclass(frozen=True)
class GaitConfig:
    """Sizes (m), timing and the plan of a walk (see the module docstring)."""

    step_length_m: float = 0.35
    swing_height_m: float = 0.10
    foot_separation_m: float = 0.27
    step_period_s: float = 23.0
    double_support_fraction: float = 1.0 / 3.0
    lift_fraction: float = 0.25
    lower_fraction: float = 0.25
    steps: int = 10
    first_support: str = "left"
    com_height_m: float = 0.80  # above the ground
    com_offset_x_m: float = 0.0  # COM target ahead of the sole centre
    ankle_height_m: float = 0.081119
    sole_offset_x_m: float = 0.048
    arm_swing_gain: float = 0.5
    hand_offset_x_m: float = 0.0
    com_model: str = "quasi_static"  # or zmp_preview: the dynamic gait (module docstring)
    preview_s: float = 1.6
    preview_dt_s: float = 0.005
    preview_jerk_weight: float = 1e-6
    swing_profile: str = "lift_move_lower"  # or arc: x over the whole single support, z a C² bump
    lead_s: float = 1.6  # zmp_preview: the COM starts moving this long before the gait clock (the ZMP held)
    settle_s: float = 1.5  # zmp_preview: the gait clock runs on after the last step while the COM comes to rest

    def __post_init__(self) -> None:
        if self.com_model not in COM_MODELS:
            raise TrajectoryError("com_model must be quasi_static or zmp_preview", got=self.com_model)
        if self.swing_profile not in SWING_PROFILES:
            raise TrajectoryError("swing_profile must be lift_move_lower or arc", got=self.swing_profile)
        if self.settle_s < 0 or self.lead_s < 0:
            raise TrajectoryError("lead_s and settle_s must be >= 0", lead_s=self.lead_s, settle_s=self.settle_s)
        if self.first_support not in SIDES:
            raise TrajectoryError("first_support must be left or right", got=self.first_support)
        if not 0.0 < self.double_support_fraction < 1.0:
            raise TrajectoryError("double_support_fraction must be in (0, 1)", got=self.double_support_fraction)
        if self.lift_fraction <= 0 or self.lower_fraction <= 0 or self.lift_fraction + self.lower_fraction >= 1.0:
            raise TrajectoryError("lift and lower fractions must be > 0 and leave time to move",
                                  lift=self.lift_fraction, lower=self.lower_fraction)
        if self.step_period_s <= 0 or self.steps < 0:
            raise TrajectoryError("step period must be > 0 and steps >= 0", period=self.step_period_s, steps=self.steps)

    @property
    def omega_rad_s(self) -> float:
        """Oscillator frequency: one cycle = two steps."""
        return math.pi / self.step_period_s

    @property
    def speed_m_s(self) -> float:
        return self.step_length_m / self.step_period_s

    @property
    def duration_s(self) -> float:
        """Planned walking time: ``steps`` steps from the start's mid double support to the last one (the
        dynamic gait: with the lead-in and the settle time)."""
        return self.steps * self.step_period_s + (self.lead_s + self.settle_s if self.dynamic else 0.0)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def shape_dict(self) -> dict[str, Any]:
        """What the curves depend on (not the step count or the arm swing): a curve's identity, the DNN cache key."""
        skipped = {"steps", "arm_swing_gain", "hand_offset_x_m", "lead_s", "settle_s"}
        if self.com_model == "quasi_static":  # the thesis gaits' identity as before the dynamic one existed
            skipped |= {"com_model", *_DYNAMIC_KEYS}
        if self.swing_profile == "lift_move_lower":
            skipped.add("swing_profile")
        return {k: (float(v) if isinstance(v, int | float) else v) for k, v in asdict(self).items()
                if k not in skipped}

    @property
    def dynamic(self) -> bool:
        return self.com_model == "zmp_preview"

    @property
    def preview(self) -> PreviewConfig:
        return PreviewConfig(self.com_height_m, self.preview_dt_s, self.preview_s, 1.0, self.preview_jerk_weight)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> GaitConfig:
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(values) - known)
        if unknown:
            raise TrajectoryError("unknown gait parameter", unknown=unknown, known=sorted(known))
        fields: dict[str, Any] = {k: (int(v) if k == "steps" else v) for k, v in values.items()}
        return cls(**fields)


@dataclass(frozen=True)
class Footstep:
    index: int
    side: str
    position: NDArray[np.float64]  # foot link frame (ankle), world
    sole_centre: NDArray[np.float64]


class Gait:
    """The designed walk: world-frame curves at any gait phase Θ >= 0, the footsteps, and the
    moving-frame periodic curves the DNN learns."""

    def __init__(self, config: GaitConfig) -> None:
        self.config = config
        c = config
        self.half_ds = 0.5 * math.pi * c.double_support_fraction
        single = math.pi - 2 * self.half_ds
        self.lift_end = self.half_ds + c.lift_fraction * single
        self.lower_start = math.pi - self.half_ds - c.lower_fraction * single
        self.touchdown_phase = math.pi - self.half_ds  # within a step
        self._plans: dict[int, PreviewTrajectory] = {}

    @property
    def end_theta(self) -> float:
        """Where the gait clock stops: mid double support after the last touchdown, plus (dynamic gait)
        ``settle_s`` for the COM to come to rest."""
        c = self.config
        return c.steps * math.pi + (c.omega_rad_s * c.settle_s if c.dynamic else 0.0)

    # -- the plan -------------------------------------------------------------------------------
    def support_side(self, step: int) -> str:
        c = self.config
        return c.first_support if step % 2 == 0 else other(c.first_support)

    def footstep_side(self, index: int) -> str:
        return self.config.first_support if index % 2 == 1 else other(self.config.first_support)

    def footstep(self, index: int) -> Footstep:
        c = self.config
        side = self.footstep_side(index)
        y = 0.5 * c.foot_separation_m * (1 if side == "left" else -1)
        sole = np.array([(index - 0.5) * c.step_length_m, y, 0.0])
        ankle = sole + np.array([-c.sole_offset_x_m, 0.0, c.ankle_height_m])
        return Footstep(index, side, ankle, sole)

    def footsteps(self) -> list[Footstep]:
        """Every planned footstep: the two of the start stance, then one per step."""
        return [self.footstep(j) for j in range(self.config.steps + 2)]

    def support_footstep(self, step: int) -> Footstep:
        """The support foot's footstep during step ``step`` (it landed as footstep step + 1)."""
        return self.footstep(step + 1)

    # -- world-frame curves ------------------------------------------------------------------------
    def _foot_world(self, side: str, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                    NDArray[np.float64]]:
        """(value, d/dΘ, d²/dΘ²), each (N, 3), of a foot link frame."""
        c = self.config
        n = np.floor(theta / math.pi).astype(int)
        phi = theta - n * math.pi
        # the foot's last footstep before step n ends: it swings in step n when it is not the support
        swinging = np.array([self.support_side(k) != side for k in n])
        support_index = n + 1  # footstep of the support foot in step n
        start_index = np.where(swinging, support_index - 1, support_index)  # where this foot stands at the step's start
        value, d1, d2 = (np.zeros((theta.size, 3)) for _ in range(3))
        x_start = (start_index - 0.5) * c.step_length_m - c.sole_offset_x_m
        value[:, 0] = x_start
        value[:, 1] = 0.5 * c.foot_separation_m * (1 if side == "left" else -1)
        value[:, 2] = c.ankle_height_m
        if c.swing_profile == "arc":
            return self._arc_swing(value, d1, d2, swinging, phi)
        # move: x from its footstep to two steps ahead
        span = self.lower_start - self.lift_end
        s, s1, s2 = smoothstep5((phi - self.lift_end) / span)
        dx = 2 * c.step_length_m
        value[:, 0] += np.where(swinging, dx * s, 0.0)
        d1[:, 0] = np.where(swinging, dx * s1 / span, 0.0)
        d2[:, 0] = np.where(swinging, dx * s2 / span**2, 0.0)
        # lift, then lower
        up = self.lift_end - self.half_ds
        down = self.touchdown_phase - self.lower_start
        a, a1, a2 = smoothstep5((phi - self.half_ds) / up)
        b, b1, b2 = smoothstep5((phi - self.lower_start) / down)
        h = c.swing_height_m
        value[:, 2] += np.where(swinging, h * (a - b), 0.0)
        d1[:, 2] = np.where(swinging, h * (a1 / up - b1 / down), 0.0)
        d2[:, 2] = np.where(swinging, h * (a2 / up**2 - b2 / down**2), 0.0)
        return value, d1, d2

    def _arc_swing(self, value: NDArray[np.float64], d1: NDArray[np.float64], d2: NDArray[np.float64],
                   swinging: NDArray[np.bool_], phi: NDArray[np.float64]) -> tuple[NDArray[np.float64],
                   NDArray[np.float64], NDArray[np.float64]]:
        """The arc swing: x a quintic smoothstep over the whole single support, z = 64 h u³(1 - u)³ (peak h
        at mid swing, zero rate and acceleration at lift-off and touchdown)."""
        c = self.config
        span = self.touchdown_phase - self.half_ds
        u = np.clip((phi - self.half_ds) / span, 0.0, 1.0)
        s, s1, s2 = smoothstep5(u)
        dx = 2 * c.step_length_m
        value[:, 0] += np.where(swinging, dx * s, 0.0)
        d1[:, 0] = np.where(swinging, dx * s1 / span, 0.0)
        d2[:, 0] = np.where(swinging, dx * s2 / span**2, 0.0)
        h = 64.0 * c.swing_height_m
        bump = u**3 * (1 - u) ** 3
        bump1 = 3 * u**2 * (1 - u) ** 2 * (1 - 2 * u)
        bump2 = 6 * u * (1 - u) * ((1 - 2 * u) ** 2 - u * (1 - u))
        value[:, 2] += np.where(swinging, h * bump, 0.0)
        d1[:, 2] = np.where(swinging, h * bump1 / span, 0.0)
        d2[:, 2] = np.where(swinging, h * bump2 / span**2, 0.0)
        return value, d1, d2

    def _com_world(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        if self.config.dynamic:
            return self._preview_com_world(theta, self.config.steps)
        return self._quasi_static_com(theta)

    # -- the dynamic gait: the COM of ZMP preview control -----------------------------------------------
    def zmp_reference(self, theta: NDArray[np.float64], steps: int) -> NDArray[np.float64]:
        """The planned ZMP (x, y) of a walk of ``steps`` steps: the quasi-static COM curve (at the support
        sole's centre in single support, a quintic transfer across double support), held before the
        start and after the last step."""
        held = np.clip(np.asarray(theta, dtype=float), 0.0, steps * math.pi)
        zmp: NDArray[np.float64] = self._quasi_static_com(held)[0][:, :2]
        return zmp

    def preview_plan(self, steps: int) -> PreviewTrajectory:
        """Preview control over the ZMP plan of a ``steps``-step walk, from ``lead_s`` before Θ = 0 (the COM
        at rest over the start's centre, the ZMP held there) to the end of the settle time; time 0 is
        Θ = 0 (cached per step count)."""
        if steps not in self._plans:
            c = self.config
            end_s = steps * c.step_period_s + c.settle_s + c.preview_s
            times = np.arange(-c.lead_s, end_s + c.preview_dt_s, c.preview_dt_s)
            self._plans[steps] = preview_com(self.zmp_reference(c.omega_rad_s * times, steps), c.preview,
                                             t0_s=-c.lead_s)
        return self._plans[steps]

    def _preview_com_world(self, theta: NDArray[np.float64], steps: int) -> tuple[NDArray[np.float64],
                           NDArray[np.float64], NDArray[np.float64]]:
        """The preview COM at phases Θ (value, d/dΘ, d²/dΘ²)."""
        omega = self.config.omega_rad_s
        value, rate, acceleration = self._preview_com_at(np.asarray(theta, dtype=float) / omega, steps)
        return value, rate / omega, acceleration / omega**2

    def _preview_com_at(self, t_s: NDArray[np.float64], steps: int) -> tuple[NDArray[np.float64],
                        NDArray[np.float64], NDArray[np.float64]]:
        """The preview COM at plan times (s from Θ = 0): value, d/dt, d²/dt², each (N, 3), z at the COM height."""
        position, rate, acceleration = self.preview_plan(steps).at(np.atleast_1d(np.asarray(t_s, dtype=float)))
        value, d1, d2 = (np.zeros((position.shape[0], 3)) for _ in range(3))
        value[:, :2], d1[:, :2], d2[:, :2] = position, rate, acceleration
        value[:, 2] = self.config.com_height_m
        return value, d1, d2

    def lead_com(self, lead_time_s: float) -> NDArray[np.float64]:
        """The dynamic gait's COM during the lead-in, ``lead_time_s`` (<= 0) before the gait clock starts."""
        return self._preview_com_scalar(lead_time_s, self.config.steps)[0]

    def _periodic_theta(self, theta: NDArray[np.float64]) -> NDArray[np.float64]:
        """Θ mod 2π moved into the steady cycle of the long plan (the dynamic gait's periodic part)."""
        shifted: NDArray[np.float64] = np.mod(theta, TWO_PI) + TWO_PI * PERIODIC_CYCLE
        return shifted

    def transient(self, name: str, theta: float, lead_time_s: float | None = None
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """What the DNN's periodic curves leave out: the world curve minus the periodic part (the
        moving-frame curve plus the frame's advance), as (offset m, its rate m/s, its acceleration m/s²).
        The quasi-static gait: zero. The dynamic gait: the COM's start from rest and its stop, the feet held
        after the last step. ``lead_time_s`` (<= 0, with Θ = 0): the lead-in before the gait clock runs;
        the periodic part is then held at Θ = 0, so the rate and acceleration are the plan's own."""
        zeros = np.zeros(3)
        c = self.config
        if not c.dynamic or (name != "com" and theta <= c.steps * math.pi):
            # the feet's world curves are their periodic ones plus the frame's advance until the last step
            return zeros, zeros.copy(), zeros.copy()
        if name != "com":  # after the last step: the foot held where it landed
            held = np.asarray(self.world(name, theta)[0], dtype=float)
            periodic, periodic_rate, periodic_acceleration = (np.asarray(v, dtype=float) for v in self.moving(name, theta))
            periodic[0] += float(self.drift(theta))
            periodic_rate[0] += c.step_length_m / math.pi
            return held - periodic, -c.omega_rad_s * periodic_rate, -c.omega_rad_s**2 * periodic_acceleration
        plan_time_s = theta / c.omega_rad_s if lead_time_s is None else lead_time_s
        world = self._preview_com_scalar(plan_time_s, c.steps)
        periodic_time_s = float(self._periodic_theta(np.asarray(theta))) / c.omega_rad_s
        periodic_com = self._preview_com_scalar(periodic_time_s, PERIODIC_PLAN_STEPS)
        offset = world[0] - periodic_com[0]
        offset[0] -= float(self.drift(theta)) - float(self.drift(periodic_time_s * c.omega_rad_s))
        if lead_time_s is not None:  # the periodic part is held at Θ = 0: the plan's own rates
            return offset, world[1], world[2]
        return offset, world[1] - periodic_com[1], world[2] - periodic_com[2]

    def _preview_com_scalar(self, t_s: float, steps: int) -> tuple[NDArray[np.float64], NDArray[np.float64],
                            NDArray[np.float64]]:
        position, rate, acceleration = self.preview_plan(steps).at_time(t_s)
        value = np.array([position[0], position[1], self.config.com_height_m])
        return value, np.array([rate[0], rate[1], 0.0]), np.array([acceleration[0], acceleration[1], 0.0])

    def _quasi_static_com(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                          NDArray[np.float64]]:
        c = self.config
        n = np.floor(theta / math.pi).astype(int)
        phi = theta - n * math.pi
        y_sup = np.array([0.5 * c.foot_separation_m * (1 if self.support_side(k) == "left" else -1) for k in n])
        x_mid = n * c.step_length_m + c.com_offset_x_m  # centre between the feet at the step's start
        half = 0.5 * c.step_length_m
        hd = self.half_ds
        a, a1, a2 = smoothstep5(phi / hd)  # the end of the double support: onto the support foot
        b, b1, b2 = smoothstep5((phi - self.touchdown_phase) / hd)  # after touchdown: towards the landed foot
        value, d1, d2 = (np.zeros((theta.size, 3)) for _ in range(3))
        value[:, 0] = x_mid + half * (a + b)
        d1[:, 0] = half * (a1 + b1) / hd
        d2[:, 0] = half * (a2 + b2) / hd**2
        value[:, 1] = y_sup * (a - b)
        d1[:, 1] = y_sup * (a1 - b1) / hd
        d2[:, 1] = y_sup * (a2 - b2) / hd**2
        value[:, 2] = c.com_height_m
        return value, d1, d2

    def world(self, name: str, theta: float | NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
              NDArray[np.float64]]:
        """World-frame curve ``name`` (left_foot, right_foot, com) at phases Θ >= 0: (value, d/dΘ, d²/dΘ²);
        (3,) each for a scalar Θ, (N, 3) for an array."""
        scalar = np.ndim(theta) == 0
        th = np.atleast_1d(np.asarray(theta, dtype=float))
        if name == "com":
            out = self._com_world(th)
        elif name in ("left_foot", "right_foot"):
            if self.config.dynamic:  # the feet stay put after the last step while the COM settles
                th = np.minimum(th, self.config.steps * math.pi)
            out = self._foot_world(name.split("_")[0], th)
        else:
            raise TrajectoryError("unknown gait curve", name=name, known=GAIT_CURVES)
        return tuple(o[0] for o in out) if scalar else out

    # -- the moving frame ---------------------------------------------------------------------------
    def drift(self, theta: float | NDArray[np.float64]) -> NDArray[np.float64]:
        """x advance of the moving frame at Θ: s Θ / π (m)."""
        drift: NDArray[np.float64] = self.config.step_length_m * np.asarray(theta, dtype=float) / math.pi
        return drift

    def moving(self, name: str, theta: float | NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
               NDArray[np.float64]]:
        """The periodic curve the DNN learns (Θ taken modulo 2π): world minus the frame's advance."""
        th = np.mod(np.asarray(theta, dtype=float), TWO_PI)
        if self.config.dynamic:  # the steady cycle of a long walk (the start's transient left out)
            th = self._periodic_theta(th)
            shifted = np.atleast_1d(th)
            value, d1, d2 = (self._preview_com_world(shifted, PERIODIC_PLAN_STEPS) if name == "com"
                             else self._foot_world(name.split("_")[0], shifted))
            if np.ndim(theta) == 0:
                value, d1, d2 = value[0], d1[0], d2[0]
        else:
            value, d1, d2 = self.world(name, th)
        value = np.array(value, dtype=float)
        d1 = np.array(d1, dtype=float)
        value[..., 0] -= self.drift(th)
        d1[..., 0] -= self.config.step_length_m / math.pi
        return value, d1, d2

    def world_from_moving(self, value: NDArray[np.float64], rate_per_s: NDArray[np.float64], theta_unwrapped: float
                          ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A learned moving-frame point (and its rate d/dt) back in the world at the unwrapped phase."""
        value = np.array(value, dtype=float)
        rate = np.array(rate_per_s, dtype=float)
        value[0] += float(self.drift(theta_unwrapped))
        rate[0] += self.config.speed_m_s
        return value, rate

    def hands_x(self, com_x: NDArray[np.float64], left_x: NDArray[np.float64],
                right_x: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Gait 2: (left hand x, right hand x) from the COM and feet x (values, rates or accelerations:
        the map is linear; pass ``hand_offset_x_m`` only with values)."""
        swing = 0.5 * self.config.arm_swing_gain * (np.asarray(right_x) - np.asarray(left_x))
        return np.asarray(com_x) + swing, np.asarray(com_x) - swing


@dataclass(frozen=True)
class GaitCurve(Curve):
    """One gait curve in the moving frame, as a :class:`~nd_trajectory.curves.Curve` (periodic in θ)."""

    config: GaitConfig
    name: str
    phase_offset_rad: float = 0.0
    _gait: Gait = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.name not in GAIT_CURVES:
            raise TrajectoryError("unknown gait curve", name=self.name, known=GAIT_CURVES)
        object.__setattr__(self, "_gait", Gait(self.config))

    @property
    def gait(self) -> Gait:
        return self._gait

    @property
    def dimension(self) -> int:
        return 3

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        return self.gait.moving(self.name, theta)


# -- the switching logic ---------------------------------------------------------------------------------
@dataclass
class SupportState:
    step: int = 0  # current step (0 .. steps); == steps: the walk is over
    support: str = "left"
    waiting_since_s: float | None = None  # gait reached touchdown, swing foot not down yet
    switches: list[dict[str, Any]] = field(default_factory=list)
    forced_switches: int = 0
    waited_s: float = 0.0


class SupportStateMachine:
    """Decides, once per tick, whether the gait clock may advance and when the support foot switches.

    ``decide(t_s, theta, contacts)`` with the gait phase Θ the DNN has reached (unwrapped) and the
    latest contact state {side: in contact} (None: no contact information, the planned phase alone
    decides). Returns ``advance`` (may the gait clock run this tick) and ``switched`` (the support
    foot changed at this tick). The walk ends at Θ = steps π (mid double support after the last
    touchdown): from then on ``advance`` is False. ``wait``: what waits for a late touchdown, the
    gait clock (``advance`` False) or only the switch (``swing_foot``: ``advance`` stays True).
    """

    def __init__(self, gait: Gait, touchdown_timeout_s: float = 1.0, confirm: bool = True,
                 wait: str = "gait_clock") -> None:
        if wait not in TOUCHDOWN_WAITS:
            raise TrajectoryError(f"touchdown wait {wait!r} is not one of {list(TOUCHDOWN_WAITS)}")
        self.gait = gait
        self.timeout_s = float(touchdown_timeout_s)
        self.confirm = confirm
        self.clock_waits = wait == "gait_clock"
        self.state = SupportState(support=gait.config.first_support)

    @property
    def support(self) -> str:
        return self.state.support

    @property
    def swing(self) -> str:
        return other(self.state.support)

    @property
    def done(self) -> bool:
        return self.state.step >= self.gait.config.steps

    def touchdown_theta(self, step: int) -> float:
        return step * math.pi + self.gait.touchdown_phase

    @property
    def end_theta(self) -> float:
        return self.gait.end_theta

    def decide(self, t_s: float, theta: float, contacts: Mapping[str, bool] | None) -> tuple[bool, bool]:
        s = self.state
        if theta >= self.end_theta - 1e-12:
            return False, False
        if s.step >= self.gait.config.steps or theta < self.touchdown_theta(s.step) - 1e-12:
            return True, False
        # the planned touchdown has been reached: switch when the swing foot is down
        down = (not self.confirm) or contacts is None or bool(contacts.get(self.swing, False))
        if not down:
            if s.waiting_since_s is None:
                s.waiting_since_s = t_s
            if t_s - s.waiting_since_s < self.timeout_s:
                return not self.clock_waits, False
            s.forced_switches += 1
        waited = 0.0 if s.waiting_since_s is None else t_s - s.waiting_since_s
        s.waited_s += waited
        s.switches.append({"t_s": t_s, "step": s.step, "from": s.support, "to": self.swing, "waited_s": waited,
                           "confirmed": down})
        s.support = self.swing
        s.step += 1
        s.waiting_since_s = None
        return True, True

    def snapshot(self) -> SupportState:
        return replace(self.state, switches=list(self.state.switches))
