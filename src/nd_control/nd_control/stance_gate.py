"""Stance gate: a leg's NAC network learns and acts while its foot swings, and fades out while the
foot is on the ground.

    tau_leg = (1 - w_foot) W^T sigma(V^T x) + K_v r - v (+ prior),   (W', V') scaled by (1 - w_foot)

w_foot ramps 0 -> 1 over ``ramp_s`` while the foot touches and back to 0 once it leaves (the contact
flags of /nd_sim/contacts). Why: the thesis's NAC (Lewis et al.) assumes a fully actuated arm; a
stance leg is not one. Its ankle carries the whole body through the sole, whose centre of pressure
bounds the ankle torque, and its joint errors are the body's balance error, on which an online
learned term acts like an integrator on an inverted pendulum. A swinging leg is a fully actuated
chain again, the controller's own case. ROS-free.
"""

from __future__ import annotations

from collections.abc import Mapping

from nd_control.contact_ramp import RampStep, ramp_toward
from nd_control.controller import ControlError


class StanceGate:
    """Per network (by name): the ramped on-the-ground weight of the contact link that gates it."""

    def __init__(self, contact_of_network: Mapping[str, str], ramp_s: float) -> None:
        if not ramp_s >= 0.0:
            raise ControlError("the stance gate's ramp must be >= 0 s", ramp_s=ramp_s)
        if not contact_of_network:
            raise ControlError("the stance gate needs at least one network and its contact link")
        self.contact_of_network = dict(contact_of_network)
        self.ramp_s = float(ramp_s)
        self.stance_weight = {name: 0.0 for name in self.contact_of_network}
        self._ramp_step = RampStep(self.ramp_s)

    def update_contacts(self, t_s: float, in_contact: Mapping[str, bool]) -> None:
        """Ramp each gated network's weight towards its link's contact flag (1 down, 0 up)."""
        step = self._ramp_step(t_s)
        for name, link in self.contact_of_network.items():
            target = 1.0 if in_contact.get(link, False) else 0.0
            self.stance_weight[name] = ramp_toward(self.stance_weight[name], target, step)

    def network_share(self, name: str) -> float:
        """1 - w_foot: how much of the network's output and learning is applied (1 for ungated networks)."""
        return 1.0 - self.stance_weight.get(name, 0.0)
