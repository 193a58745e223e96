"""The contact ramp shared by the terms that follow /nd_sim/contacts (stance damping, the load-shared
gravity's foot weights, the NAC's stance gate): a weight in [0, 1] moves towards its target by at most
dt / ramp_s per call, dt from the calls' stamps (a full swing takes ``ramp_s``; 0 s: at once). ROS-free."""

from __future__ import annotations


class RampStep:
    """The largest move of a ramped weight at each call: dt / ramp_s, dt since the previous call's stamp
    (0 at the first call and for a stamp that goes back)."""

    def __init__(self, ramp_s: float) -> None:
        self.ramp_s = float(ramp_s)
        self._last_t: float | None = None

    def __call__(self, t_s: float) -> float:
        dt = 0.0 if self._last_t is None else max(0.0, t_s - self._last_t)
        self._last_t = t_s
        return 1.0 if self.ramp_s == 0 else dt / self.ramp_s


def ramp_toward(weight: float, target: float, step: float) -> float:
    """``weight`` moved towards ``target`` by at most ``step``."""
    return min(target, weight + step) if target > weight else max(target, weight - step)
