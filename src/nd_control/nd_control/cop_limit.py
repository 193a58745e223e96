"""Ankle torques bounded by what the sole can carry: the centre of pressure (COP) kept inside it.

For a flat foot loaded by a normal force F_n (N) with its COP at (p_x, p_y) from the ankle (foot
frame), the ankle's joint torques that hold it in static equilibrium are

    tau_pitch = p_x F_n,   tau_roll = -p_y F_n     (pitch axis +y, roll axis +x; tau = -J^T f)

so a sole spanning x in [x_min, x_max] and y in [-w, w] around the ankle carries

    tau_pitch in [F_n (x_min + m), F_n (x_max - m)],   |tau_roll| <= F_n (w - m)   (margin m)

Any larger torque only rolls the foot onto its edge (the measured ZMP at the polygon's edge); bounding
it keeps the sole flat and leaves the rest of the correction to the hips. Applied only to a foot in
contact, with its measured normal force (the last /nd_sim/contacts); ROS-free.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nd_control.controller import ControlError


@dataclass(frozen=True)
class SoleSpec:
    """One foot: its contact link, its ankle's pitch and roll joints, and its sole around the ankle (m)."""

    contact_link: str
    pitch_joint: str
    roll_joint: str
    x_min_m: float
    x_max_m: float
    half_width_m: float


class CopLimit:
    """Bounds each loaded foot's ankle torques to keep its COP ``margin_m`` inside the sole."""

    def __init__(self, joint_names: Sequence[str], soles: Sequence[SoleSpec], margin_m: float = 0.01) -> None:
        names = list(joint_names)
        self.soles = tuple(soles)
        for sole in self.soles:
            missing = [j for j in (sole.pitch_joint, sole.roll_joint) if j not in names]
            if missing:
                raise ControlError("cop limit: ankle joints not controlled", missing=missing)
            if not (sole.x_min_m + margin_m < sole.x_max_m - margin_m and sole.half_width_m > margin_m >= 0):
                raise ControlError("cop limit: the sole minus the margin is empty", sole=sole, margin_m=margin_m)
        self.margin_m = float(margin_m)
        self._index = [(names.index(s.pitch_joint), names.index(s.roll_joint)) for s in self.soles]
        self._load_n = {s.contact_link: 0.0 for s in self.soles}
        self.limited_samples = 0  # torques bounded, summed over joints and calls

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool],
                        normal_force_n: Mapping[str, float] | None = None) -> None:
        """A foot's load: its measured normal force while in contact, else 0 (not bounded)."""
        forces = normal_force_n or {}
        for link in self._load_n:
            self._load_n[link] = float(forces.get(link, 0.0)) if in_contact.get(link, False) else 0.0

    def bound(self, effort: NDArray[np.float64]) -> NDArray[np.float64]:
        """``effort`` with each loaded foot's ankle torques clipped to its sole's range."""
        bounded = effort
        for sole, (pitch, roll) in zip(self.soles, self._index, strict=True):
            load_n = self._load_n[sole.contact_link]
            if not load_n > 0.0:
                continue
            low = load_n * (sole.x_min_m + self.margin_m)
            high = load_n * (sole.x_max_m - self.margin_m)
            roll_max = load_n * (sole.half_width_m - self.margin_m)
            pitch_torque, roll_torque = effort[pitch], effort[roll]
            clipped_pitch = min(max(pitch_torque, low), high)
            clipped_roll = min(max(roll_torque, -roll_max), roll_max)
            if clipped_pitch != pitch_torque or clipped_roll != roll_torque:
                if bounded is effort:
                    bounded = effort.copy()
                bounded[pitch], bounded[roll] = clipped_pitch, clipped_roll
                self.limited_samples += int(clipped_pitch != pitch_torque) + int(clipped_roll != roll_torque)
        return bounded
