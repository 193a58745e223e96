"""Stance damping: extra joint damping on the joints of a foot while that foot is on the ground.

    tau_stance = w_foot(t) K_s (q_d' - q'),   w_foot ramps 0 -> 1 over ``ramp_s`` while the foot
                                             touches, 1 -> 0 over ``ramp_s`` once it leaves

or, with ``full_load_n`` > 0, w_foot follows the foot's measured normal force instead of its contact
flag: target min(1, F_n / full_load_n), reached at the same ramp rate (a foot that touches but carries
almost nothing, e.g. the rear foot at lift-off, is barely damped; one that rocks on an edge under the
whole weight stays damped while its flag flickers).

Why: the per-joint K_d of the legs is capped by each joint's *free* effective inertia at the 1 ms
physics step (nd_control.joint_gains: K_d dt / I <= 0.5), which for an ankle is the foot's own
(~0.01 kg m^2, K_d <= 6 N m s/rad). On the ground the ankle carries the whole body (~60 kg m^2
about it), so that cap leaves the body's sway about the stance ankle almost undamped (damping
ratio ~0.01 at the legs' K_p 1000); a damping of ~100 N m s/rad there is well inside the explicit
step's limit for that inertia, and is applied only while the foot is down (the swinging foot keeps
its capped gains). Contacts: the /nd_sim/contacts link names (``l_foot``, ``r_foot``). ROS-free.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from nd_control.contact_ramp import RampStep, ramp_toward
from nd_control.controller import ControlError


class StanceDamping:
    """K_s per joint (N m s/rad) on the joints of each contact link, weighted by its contact ramp."""

    def __init__(self, joint_names: Sequence[str], joints_by_contact: Mapping[str, Sequence[str]],
                 kd_n_m_s_rad: Sequence[float], ramp_s: float = 0.1, single_support_only: bool = False,
                 full_load_n: float = 0.0) -> None:
        names = list(joint_names)
        if ramp_s < 0:
            raise ControlError("stance damping: ramp_s must be >= 0", ramp_s=ramp_s)
        listed = [joint for joints in joints_by_contact.values() for joint in joints]
        unknown = sorted(set(listed) - set(names))
        if unknown or len(set(listed)) != len(listed):
            raise ControlError("stance damping: each joint once, and a controlled joint",
                               unknown=unknown, joints=listed)
        kd = np.atleast_1d(np.asarray(kd_n_m_s_rad, dtype=float))
        if kd.shape == (1,):
            kd = np.full(len(listed), kd[0])
        if kd.shape != (len(listed),) or np.any(kd < 0) or not np.all(np.isfinite(kd)):
            raise ControlError("stance damping: kd needs 1 value or 1 per listed joint, each >= 0",
                               kd=kd.tolist(), joints=listed)
        if not (full_load_n >= 0 and np.isfinite(full_load_n)):
            raise ControlError("stance damping: full_load_n must be >= 0 (0: follow the contact flags)",
                               full_load_n=full_load_n)
        self.full_load_n = float(full_load_n)
        self.ramp_s = float(ramp_s)
        self.single_support_only = bool(single_support_only)  # damp a foot only while it is the only one down
        self.kd_n_m_s_rad = np.zeros(len(names))
        self._index: dict[str, NDArray[np.intp]] = {}
        k = 0
        for contact, joints in joints_by_contact.items():
            index = np.array([names.index(j) for j in joints], dtype=np.intp)
            self.kd_n_m_s_rad[index] = kd[k:k + len(index)]
            self._index[contact] = index
            k += len(index)
        self.weights = {contact: 0.0 for contact in self._index}
        self._ramp_step = RampStep(self.ramp_s)

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool],
                        normal_force_n: Mapping[str, float] | None = None) -> None:
        """Ramp each foot's weight towards its target: 1 while it touches, 0 while it does not (or its
        share of ``full_load_n`` when that is set; a foot with no measured force counts as unloaded)."""
        step = self._ramp_step(t_s)
        down = [contact for contact in self.weights if in_contact.get(contact, False)]
        forces = normal_force_n or {}
        for contact, w in self.weights.items():
            if self.full_load_n > 0:
                load = forces.get(contact, 0.0)
                target = min(1.0, max(0.0, load) / self.full_load_n) if np.isfinite(load) else 0.0
            else:
                target = 1.0 if contact in down else 0.0
            if self.single_support_only and len(down) != 1:
                target = 0.0
            self.weights[contact] = ramp_toward(w, target, step)

    def torques(self, qdot: NDArray[np.float64], qdot_d: NDArray[np.float64]) -> NDArray[np.float64]:
        """w K_s (q_d' - q') in the controller's joint order (0 on the joints of feet in the air)."""
        weight = np.zeros(len(self.kd_n_m_s_rad))
        for contact, index in self._index.items():
            weight[index] = self.weights[contact]
        tau: NDArray[np.float64] = weight * self.kd_n_m_s_rad * (qdot_d - qdot)
        return tau
