"""ZMP preview control of the linear inverted pendulum (Kajita et al. 2003), ROS-free.

The cart-table model of one horizontal axis, sampled at ``dt_s`` with the COM jerk u held over a
sample:

    x_{k+1} = A x_k + B u_k,   x = (c, c', c'')        (the COM's position, rate, acceleration)
    p_k     = C x_k = c_k - (z_c / g) c''_k              (the ZMP of the table: LIPM, COM height z_c)

Preview control minimises sum Q_e (p_ref - p)^2 + R u^2 over an infinite horizon, with the reference
known ``preview_s`` ahead. In the integral-action form (Katayama 1985, as Kajita uses it) the optimal
jerk is

    u_k = -G_i sum_{i<=k} (p_i - p_ref_i) - G_x x_k - sum_{j=1..N} G_p[j] p_ref_{k+j}

with the gains from the discrete algebraic Riccati equation of the augmented system
(error integral, state). Between samples the COM follows the exact cubic of the held jerk, so
:meth:`PreviewTrajectory.at` gives position, rate and acceleration at any time, all continuous.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.errors import TrajectoryError

GRAVITY_M_S2 = 9.81


@dataclass(frozen=True)
class PreviewConfig:
    """The pendulum and the cost: COM height above the ZMP plane (m), sample (s), preview horizon (s),
    tracking weight Q_e and jerk weight R."""

    com_height_m: float
    dt_s: float = 0.005
    preview_s: float = 1.6
    tracking_weight: float = 1.0
    jerk_weight: float = 1e-6

    def __post_init__(self) -> None:
        if self.com_height_m <= 0 or self.dt_s <= 0 or self.preview_s < self.dt_s:
            raise TrajectoryError("preview control needs com height > 0, dt > 0 and a preview of >= one sample",
                                  com_height_m=self.com_height_m, dt_s=self.dt_s, preview_s=self.preview_s)
        if self.tracking_weight <= 0 or self.jerk_weight <= 0:
            raise TrajectoryError("preview weights must be > 0", tracking=self.tracking_weight, jerk=self.jerk_weight)

    @property
    def preview_samples(self) -> int:
        return round(self.preview_s / self.dt_s)


def cart_table_model(com_height_m: float, dt_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                                 NDArray[np.float64]]:
    """(A, B, C) of the sampled cart-table model (module docstring)."""
    a = np.array([[1.0, dt_s, dt_s**2 / 2], [0.0, 1.0, dt_s], [0.0, 0.0, 1.0]])
    b = np.array([dt_s**3 / 6, dt_s**2 / 2, dt_s])
    c = np.array([1.0, 0.0, -com_height_m / GRAVITY_M_S2])
    return a, b, c


def solve_dare(a: NDArray[np.float64], b: NDArray[np.float64], q: NDArray[np.float64], r: float,
               tolerance: float = 1e-12, max_iterations: int = 200) -> NDArray[np.float64]:
    """P of the discrete algebraic Riccati equation P = Q + A'PA - A'PB (R + B'PB)^-1 B'PA (one input),
    by the structure-preserving doubling algorithm (quadratic convergence)."""
    n = a.shape[0]
    g = np.outer(b, b) / r
    a_k, g_k, h_k = a.copy(), g, q.copy()
    for _ in range(max_iterations):
        w = np.linalg.inv(np.eye(n) + g_k @ h_k)
        a_next = a_k @ w @ a_k
        g_next = g_k + a_k @ w @ g_k @ a_k.T
        h_next = h_k + a_k.T @ h_k @ w @ a_k
        converged = np.max(np.abs(h_next - h_k)) <= tolerance * max(1.0, float(np.max(np.abs(h_next))))
        a_k, g_k, h_k = a_next, g_next, h_next
        if converged:
            return 0.5 * (h_k + h_k.T)
    raise TrajectoryError("the preview control's Riccati equation did not converge", iterations=max_iterations)


@dataclass(frozen=True)
class PreviewGains:
    integral: float  # G_i
    state: NDArray[np.float64]  # G_x (3,)
    preview: NDArray[np.float64]  # G_p[1..N] (N,)


def preview_gains(config: PreviewConfig) -> PreviewGains:
    """The optimal gains of the integral-action preview controller (Katayama's augmented system)."""
    a, b, c = cart_table_model(config.com_height_m, config.dt_s)
    a_aug = np.zeros((4, 4))
    a_aug[0, 0] = 1.0
    a_aug[0, 1:] = c @ a
    a_aug[1:, 1:] = a
    b_aug = np.concatenate([[c @ b], b])
    q_aug = np.zeros((4, 4))
    q_aug[0, 0] = config.tracking_weight
    p = solve_dare(a_aug, b_aug, q_aug, config.jerk_weight)
    denominator = config.jerk_weight + b_aug @ p @ b_aug
    k = (b_aug @ p @ a_aug) / denominator
    closed_loop = a_aug - np.outer(b_aug, k)
    unit = np.array([1.0, 0.0, 0.0, 0.0])
    x = -closed_loop.T @ p @ unit
    preview = np.empty(config.preview_samples)
    preview[0] = -k[0]  # G_p[1] = -G_i
    for j in range(1, config.preview_samples):
        preview[j] = (b_aug @ x) / denominator
        x = closed_loop.T @ x
    return PreviewGains(float(k[0]), k[1:].copy(), preview)


@dataclass(frozen=True)
class PreviewTrajectory:
    """The COM of one preview-control run: per sample k (time t0 + k dt) the state (c, c', c'') and the
    jerk held until the next sample, each (K, axes)."""

    t0_s: float
    dt_s: float
    state: NDArray[np.float64]  # (K, 3, axes)
    jerk: NDArray[np.float64]  # (K, axes)
    zmp_reference: NDArray[np.float64]  # (K, axes)
    com_height_m: float

    @property
    def zmp(self) -> NDArray[np.float64]:
        """The model's ZMP at the samples, p = c - (z_c / g) c'' (K, axes)."""
        zmp: NDArray[np.float64] = self.state[:, 0] - self.com_height_m / GRAVITY_M_S2 * self.state[:, 2]
        return zmp

    def at_time(self, t_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """:meth:`at` for one time: position, rate and acceleration, each (axes,) (the per-tick path)."""
        k_last = self.state.shape[0] - 1
        k = min(max(math.floor((t_s - self.t0_s) / self.dt_s), 0), k_last)
        tau = 0.0 if k == k_last else min(max(t_s - (self.t0_s + k * self.dt_s), 0.0), self.dt_s)
        c, cd, cdd = self.state[k]
        u = self.jerk[k]
        return (c + tau * (cd + tau * (cdd / 2 + tau * u / 6)), cd + tau * (cdd + tau * u / 2), cdd + tau * u)

    def at(self, t_s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Position, rate and acceleration at times ``t_s`` (N,), each (N, axes); held at the ends."""
        t = np.asarray(t_s, dtype=float)
        k_last = self.state.shape[0] - 1
        k = np.clip(np.floor((t - self.t0_s) / self.dt_s).astype(int), 0, k_last)
        tau = np.clip(t - (self.t0_s + k * self.dt_s), 0.0, self.dt_s)[:, None]
        tau = np.where((k == k_last)[:, None], 0.0, tau)
        c, cd, cdd = self.state[k, 0], self.state[k, 1], self.state[k, 2]
        u = self.jerk[k]
        position = c + cd * tau + cdd * tau**2 / 2 + u * tau**3 / 6
        rate = cd + cdd * tau + u * tau**2 / 2
        acceleration = cdd + u * tau
        return position, rate, acceleration


def preview_com(zmp_reference: NDArray[np.float64], config: PreviewConfig, t0_s: float = 0.0,
                gains: PreviewGains | None = None) -> PreviewTrajectory:
    """Run preview control over a sampled ZMP reference (K, axes); the COM starts at rest over the first
    reference point and the reference is held at its last value beyond the end (for the preview)."""
    reference = np.atleast_2d(np.asarray(zmp_reference, dtype=float))
    if reference.ndim != 2 or reference.shape[0] < 2 or not np.all(np.isfinite(reference)):
        raise TrajectoryError("the ZMP reference must be a finite (samples, axes) array", shape=reference.shape)
    gains = gains or preview_gains(config)
    a, b, c = cart_table_model(config.com_height_m, config.dt_s)
    samples, axes = reference.shape
    horizon = gains.preview.size
    padded = np.vstack([reference, np.repeat(reference[-1:], horizon, axis=0)])
    state = np.zeros((samples, 3, axes))
    jerk = np.zeros((samples, axes))
    x = np.zeros((3, axes))
    x[0] = reference[0]
    error_sum = np.zeros(axes)
    for k in range(samples):
        state[k] = x
        error_sum += c @ x - reference[k]
        u = -gains.integral * error_sum - gains.state @ x - gains.preview @ padded[k + 1:k + 1 + horizon]
        jerk[k] = u
        x = a @ x + np.outer(b, u)
    return PreviewTrajectory(t0_s, config.dt_s, state, jerk, reference, config.com_height_m)
