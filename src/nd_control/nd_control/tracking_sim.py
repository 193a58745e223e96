"""Closed-loop runs of a controller on the numpy arm (no ROS), the way the lock-step bridge runs:
the command computed from the state at step k is held over [t_k, t_k + dt] (semi-implicit Euler)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nd_control.arm_model import PlanarArm
from nd_control.controller import Controller, ControllerDiagnostics
from nd_control.planar_reference import JointReference


@dataclass
class TrackingRun:
    t_s: NDArray[np.float64]
    q: NDArray[np.float64]
    q_d: NDArray[np.float64]
    effort_n_m: NDArray[np.float64]
    filtered_error_norm: NDArray[np.float64]  # sampled at diagnostics_t_s
    weight_norm: NDArray[np.float64]
    diagnostics: ControllerDiagnostics  # at the end of the run
    diagnostics_t_s: NDArray[np.float64]

    def joint_rms_rad(self, from_s: float = 0.0) -> NDArray[np.float64]:
        """RMS of q_d - q per joint over t >= from_s."""
        window = self.t_s >= from_s
        return np.asarray(np.sqrt(np.mean((self.q_d[window] - self.q[window]) ** 2, axis=0)), dtype=float)

    def rms_rad(self, from_s: float = 0.0) -> float:
        """RMS over joints and samples of q_d - q for t >= from_s (sqrt of the mean of squares)."""
        return float(np.sqrt(np.mean(self.joint_rms_rad(from_s) ** 2)))

    def peak_effort_n_m(self) -> NDArray[np.float64]:
        return np.asarray(np.max(np.abs(self.effort_n_m), axis=0), dtype=float)


def run_tracking(arm: PlanarArm, controller: Controller, reference: Callable[[float], JointReference],
                 duration_s: float, dt_s: float = 1e-3, q0: NDArray[np.float64] | None = None,
                 qdot0: NDArray[np.float64] | None = None, period_s: float | None = None,
                 diagnostics_every: int = 10) -> TrackingRun:
    """Simulate ``duration_s`` at ``dt_s``; starts on the reference unless q0 / qdot0 are given.

    q, q_d and the efforts are recorded every step, the diagnostics every ``diagnostics_every``
    steps. ``period_s`` (a multiple of dt_s): the reference is periodic, evaluate one period only.
    """
    start = reference(0.0)
    q = start.q.copy() if q0 is None else np.asarray(q0, dtype=float).copy()
    qdot = start.qdot.copy() if qdot0 is None else np.asarray(qdot0, dtype=float).copy()
    steps = round(duration_s / dt_s)
    period_steps = round(period_s / dt_s) if period_s else 0
    cache: dict[int, JointReference] = {}
    n = len(q)
    t_s = np.arange(steps + 1, dtype=float) * dt_s
    qs, qds, taus = np.empty((steps + 1, n)), np.empty((steps + 1, n)), np.empty((steps + 1, n))
    r_norm: list[float] = []
    w_norm: list[float] = []
    for k in range(steps + 1):
        t = t_s[k]
        if period_steps:
            ref = cache.get(k % period_steps)
            if ref is None:
                ref = cache[k % period_steps] = reference(t)
        else:
            ref = reference(t)
        tau = controller.compute(t, q, qdot, ref.q, ref.qdot, ref.qddot)
        qs[k], qds[k], taus[k] = q, ref.q, tau
        if k % diagnostics_every == 0:
            diag = controller.diagnostics()
            r_norm.append(diag.filtered_error_norm)
            w_norm.append(0.0 if diag.weight_norm is None else diag.weight_norm)
        if k < steps:
            q, qdot = arm.step(q, qdot, tau, dt_s)
    return TrackingRun(t_s, qs, qds, taus, np.array(r_norm), np.array(w_norm), controller.diagnostics(),
                       t_s[::diagnostics_every].copy())
