"""The walking reference (ROS-free): the DNN's moving-frame gait curves -> the humanoid tasks in the
current support foot's frame, with the support-foot switching of :class:`~nd_trajectory.gait.SupportStateMachine`.

Per tick the trajectory node asks :meth:`Walk.decide` whether the gait clock may run (it waits at a
planned touchdown until the contact confirms it, and stops after the last step), steps the DNN if so,
and publishes :meth:`Walk.samples`:

- ``com``: the learned COM, back in the world (:meth:`Gait.world_from_moving`), minus the planned
  position of the support foot's link frame (feet flat and aligned with the world, so the support
  frame is a translation of the world);
- ``torso``: upright (rpy 0);
- ``swing_foot``: the learned curve of the foot that is not the support, in the same frame, flat;
- gait 2 (``arm_swing``): ``left_hand`` / ``right_hand`` x from the learned COM and feet x
  (:meth:`Gait.hands_x`).

The rates are the learned ones plus the moving frame's speed; accelerations are the learned ones.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_common.records import TaskSample
from nd_trajectory.dnn import DnnOutput
from nd_trajectory.gait import Gait, GaitConfig, SupportStateMachine, other

LABEL_TASKS = ("com", "swing_foot")


@dataclass(frozen=True, slots=True)
class WalkDiagnostics:
    """The walk at one tick (published in /nd_trajectory/dnn): the unwrapped gait phase, the step, the
    support foot, whether the gait waits for a touchdown, and the planned (desired) task positions in
    the support foot's frame (the hands: x only)."""

    theta: float
    step: int
    support: str
    waiting: bool
    desired: tuple[tuple[str, tuple[float, ...]], ...]

    def labelled(self) -> list[tuple[str, float]]:
        """(label, value) pairs in the published order: walk.theta, walk.step, walk.support (0 left, 1
        right), walk.waiting (0 / 1), then desired.<task>.<x|y|z>."""
        items = [("walk.theta", self.theta), ("walk.step", float(self.step)),
                 ("walk.support", 0.0 if self.support == "left" else 1.0), ("walk.waiting", float(self.waiting))]
        for task, value in self.desired:
            coords = ("x",) if task.endswith("hand") else ("x", "y", "z")
            items += [(f"desired.{task}.{c}", v) for c, v in zip(coords, value, strict=False)]
        return items


class Walk:
    def __init__(self, config: GaitConfig, frames: Mapping[str, str], arm_swing: bool = False,
                 confirm_contacts: bool = True, touchdown_timeout_s: float = 1.0, reach_down_m_s: float = 0.0,
                 reach_down_max_m: float = 0.03, touchdown_wait: str = "gait_clock") -> None:
        self.gait = Gait(config)
        self.frames = dict(frames)
        self.arm_swing = arm_swing
        self.machine = SupportStateMachine(self.gait, touchdown_timeout_s, confirm_contacts, touchdown_wait)
        self._swing_held: NDArray[np.float64] | None = None  # touchdown_wait swing_foot: the held target (world)
        self.theta = 0.0  # unwrapped gait phase
        self._last_phase: float | None = None
        self.last_output: DnnOutput | None = None
        self.reach_down_m_s = float(reach_down_m_s)
        self.reach_down_max_m = float(reach_down_max_m)
        self._t_s = 0.0
        self._lead_start_s: float | None = None  # the first tick after the hold (dynamic gait)

    # -- the clock ----------------------------------------------------------------------------------
    @property
    def support(self) -> str:
        return self.machine.support

    @property
    def support_frame(self) -> str:
        return self.frames[self.machine.support]

    def start(self, output: DnnOutput) -> None:
        self._last_phase = output.phase_rad
        self.theta = output.phase_rad if output.phase_rad < math.pi else output.phase_rad - 2 * math.pi
        self.theta = max(self.theta, 0.0)
        self.last_output = output

    def decide(self, t_s: float, contacts: Mapping[str, bool] | None) -> tuple[bool, bool]:
        self._t_s = t_s
        if self._lead_start_s is None:
            self._lead_start_s = t_s
        if self.lead_time_s() is not None:  # the dynamic gait's lead-in: the COM moves, the gait clock waits
            return False, False
        return self.machine.decide(t_s, self.theta, contacts)

    def lead_time_s(self) -> float | None:
        """The dynamic gait's lead-in: its time relative to the gait clock's start (-lead_s during the hold,
        then up to 0), None once the gait clock runs (and for the quasi-static gait)."""
        config = self.gait.config
        if not config.dynamic:
            return None
        if self._lead_start_s is None:
            return -config.lead_s
        relative = self._t_s - self._lead_start_s - config.lead_s
        return relative if relative < 0.0 else None

    def reach_down(self) -> tuple[float, float]:
        """While waiting for a late touchdown the swing foot's target keeps going down at ``reach_down_m_s``
        (at most ``reach_down_max_m`` below the plan): (offset m, its rate m/s)."""
        since = self.machine.state.waiting_since_s
        if since is None or self.reach_down_m_s <= 0.0:
            return 0.0, 0.0
        depth = self.reach_down_m_s * (self._t_s - since)
        return (self.reach_down_max_m, 0.0) if depth >= self.reach_down_max_m else (depth, self.reach_down_m_s)

    def advanced(self, output: DnnOutput) -> DnnOutput:
        """Track the unwrapped phase of a new DNN output."""
        if self._last_phase is not None:
            delta = (output.phase_rad - self._last_phase + math.pi) % (2 * math.pi) - math.pi
            self.theta += delta
        self._last_phase = output.phase_rad
        self.last_output = output
        return output

    # -- the tasks ----------------------------------------------------------------------------------
    def _world(self, output: DnnOutput, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        value, rate, acc = output.tasks[name]
        held = not np.any(rate) and not np.any(acc)  # held still: no frame motion either
        position, velocity = self.gait.world_from_moving(value, rate, self.theta)
        if held:
            velocity = np.zeros(3)
        acceleration = np.asarray(acc, dtype=float)
        if self.gait.config.dynamic:  # the analytic start and stop around the learned periodic gait
            lead = self.lead_time_s()
            offset, rate_offset, acceleration_offset = self.gait.transient(name, self.theta, lead)
            position = position + offset
            if lead is not None:  # the gait clock waits: the plan's own motion
                velocity, acceleration = rate_offset, acceleration_offset
            elif not held:  # held at a touchdown: the whole reference waits
                velocity, acceleration = velocity + rate_offset, acceleration + acceleration_offset
        return position, velocity, acceleration

    def _held_swing(self, swing: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """While the switch waits and the gait clock goes on (touchdown_wait swing_foot), the swing foot's
        target stays where the wait began, at rest."""
        if self.machine.clock_waits or self.machine.state.waiting_since_s is None:
            self._swing_held = None
            return swing
        if self._swing_held is None:
            self._swing_held = np.array(swing[0], dtype=float)
        return self._swing_held.copy(), np.zeros(3), np.zeros(3)

    def support_origin(self) -> NDArray[np.float64]:
        step = min(self.machine.state.step, self.gait.config.steps)
        return self.gait.support_footstep(step).position

    def samples(self, output: DnnOutput) -> dict[str, TaskSample]:
        origin = self.support_origin()
        com = self._world(output, "com")
        swing = self._world(output, f"{other(self.support)}_foot")
        swing = self._held_swing(swing)
        depth, rate = self.reach_down()
        if depth:
            swing = (swing[0] - [0.0, 0.0, depth], swing[1] - [0.0, 0.0, rate], swing[2])
        tasks = {
            "com": TaskSample("com", com[0] - origin, linear_velocity=com[1], linear_acceleration=com[2]),
            "torso": TaskSample("torso"),
            "swing_foot": TaskSample("swing_foot", swing[0] - origin, linear_velocity=swing[1],
                                     linear_acceleration=swing[2]),
        }
        if self.arm_swing:
            left = self._world(output, "left_foot")
            right = self._world(output, "right_foot")
            offset = self.gait.config.hand_offset_x_m
            values = [self.gait.hands_x(com[i][0], left[i][0], right[i][0]) for i in range(3)]
            for j, side in enumerate(("left", "right")):
                x, xd, xdd = values[0][j] + offset - origin[0], values[1][j], values[2][j]
                tasks[f"{side}_hand"] = TaskSample(f"{side}_hand", np.array([float(x), 0.0, 0.0]),
                                                   linear_velocity=np.array([float(xd), 0.0, 0.0]),
                                                   linear_acceleration=np.array([float(xdd), 0.0, 0.0]))
        return tasks

    def desired(self) -> dict[str, NDArray[np.float64]]:
        """The designed curves at the current phase, in the support frame (for learned-vs-desired)."""
        origin = self.support_origin()
        theta = self.theta
        lead = self.lead_time_s()
        com_world = self.gait.world("com", theta)[0] if lead is None else self.gait.lead_com(lead)
        com = np.asarray(com_world) - origin
        swing = np.asarray(self.gait.world(f"{other(self.support)}_foot", theta)[0]) - origin
        out = {"com": com, "swing_foot": swing}
        if self.arm_swing:
            left = self.gait.world("left_foot", theta)[0][0]
            right = self.gait.world("right_foot", theta)[0][0]
            lx, rx = self.gait.hands_x(com[0] + origin[0], left, right)
            out["left_hand"] = np.array([lx + self.gait.config.hand_offset_x_m - origin[0]])
            out["right_hand"] = np.array([rx + self.gait.config.hand_offset_x_m - origin[0]])
        return out

    def diagnostics(self, output: DnnOutput) -> WalkDiagnostics:
        state = self.machine.state
        desired = tuple((task, tuple(float(v) for v in value)) for task, value in self.desired().items())
        return WalkDiagnostics(self.theta, state.step, self.support, state.waiting_since_s is not None, desired)

    def statistics(self) -> dict[str, Any]:
        state = self.machine.state
        return {"steps_planned": self.gait.config.steps, "steps_switched": state.step, "switches": state.switches,
                "forced_switches": state.forced_switches, "touchdown_wait_s": state.waited_s,
                "final_theta": self.theta, "gait": self.gait.config.to_dict()}
