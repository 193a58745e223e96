"""Fused kernels of one NAC network's update (numba, compiled once and cached on disk).

The same equations as ``nd_control.nac`` (its numpy functions are the reference the tests compare
these with, to ~1e-12), in two calls per network and tick instead of about forty numpy calls:

* ``advance``: x = [1, e, e', q_d, q_d', q_d''] gathered from the controller's vectors (eq. 7.5),
  the weights integrated over dt in place (Euler, or Heun with the derivative at the predicted
  weights, eq. 7.25-7.26), and ||Z||_F returned;
* ``output_and_tune``: sigma_hat = [1, s(V^T x)] (eq. 7.10), tau = W^T sigma_hat + K_v r - v with
  v = -K_z (||Z|| + Z_b) r (eq. 7.11-7.12), and, if tau is finite, (W', V') of eq. 7.25-7.26 into
  the network's buffers.

Loops over a few hundred weights: no BLAS call, no temporaries; sums run in index order, so the
results differ from numpy's (BLAS) in the last bits only.
"""

from __future__ import annotations

import math
from typing import TypeAlias

import numpy as np
from numba import njit
from numpy.typing import NDArray

Floats: TypeAlias = NDArray[np.float64]


@njit(cache=True)
def _gather_input(index: NDArray[np.intp], e: Floats, edot: Floats, q_d: Floats, qdot_d: Floats, qddot_d: Floats,
                  x: Floats) -> None:
    k = index.size
    x[0] = 1.0
    for j in range(k):
        i = index[j]
        x[1 + j] = e[i]
        x[1 + k + j] = edot[i]
        x[1 + 2 * k + j] = q_d[i]
        x[1 + 3 * k + j] = qdot_d[i]
        x[1 + 4 * k + j] = qddot_d[i]


@njit(cache=True)
def _hidden(v: Floats, x: Floats, sigma: Floats, slope: Floats, vx: Floats) -> None:
    """sigma = [1, s(V^T x)], slope = s (1 - s), vx = V^T x (eq. 7.10)."""
    n_in, hidden = v.shape
    sigma[0] = 1.0
    for h in range(hidden):
        acc = 0.0
        for i in range(n_in):
            acc += v[i, h] * x[i]
        vx[h] = acc
        s = 0.5 * (1.0 + math.tanh(0.5 * acc))
        sigma[h + 1] = s
        slope[h] = s * (1.0 - s)


@njit(cache=True)
def _tune(w: Floats, v: Floats, x: Floats, r: Floats, sigma: Floats, slope: Floats, vx: Floats, f: float, g: float,
          kappa: float, w_dot: Floats, v_dot: Floats) -> None:
    """(W', V') of eq. 7.25-7.26 into w_dot, v_dot."""
    n_in, hidden = v.shape
    k = r.size
    r_sq = 0.0
    for j in range(k):
        r_sq += r[j] * r[j]
    leak = kappa * math.sqrt(r_sq)
    for h in range(hidden + 1):
        linearised = sigma[h] - (slope[h - 1] * vx[h - 1] if h > 0 else 0.0)  # sigma_hat - sigma_hat' V^T x
        for j in range(k):
            w_dot[h, j] = f * (linearised * r[j] - leak * w[h, j])
    for h in range(hidden):
        acc = 0.0
        for j in range(k):
            acc += w[h + 1, j] * r[j]
        back = slope[h] * acc  # sigma_hat'^T W r
        for i in range(n_in):
            v_dot[i, h] = g * (x[i] * back - leak * v[i, h])


@njit(cache=True)
def advance(w: Floats, v: Floats, w_dot: Floats, v_dot: Floats, dt: float, heun: bool, index: NDArray[np.intp],
            e: Floats, edot: Floats, q_d: Floats, qdot_d: Floats, qddot_d: Floats, r_all: Floats, f: float, g: float,
            kappa: float, x: Floats, scratch: tuple[Floats, ...]) -> float:
    """Gather x into ``x``; if dt > 0, integrate (W, V) in place from the stored (W', V'); return ||Z||_F.

    ``scratch``: (sigma (L+1), slope (L), vx (L), r (k), W~ (L+1, k), V~ (n_in, L), W'2, V'2) buffers."""
    _gather_input(index, e, edot, q_d, qdot_d, qddot_d, x)
    sigma, slope, vx, r, w_pred, v_pred, w_dot2, v_dot2 = scratch
    if dt > 0.0:
        if heun:
            for j in range(index.size):
                r[j] = r_all[index[j]]
            w_pred[:, :] = w + dt * w_dot
            v_pred[:, :] = v + dt * v_dot
            _hidden(v_pred, x, sigma, slope, vx)
            _tune(w_pred, v_pred, x, r, sigma, slope, vx, f, g, kappa, w_dot2, v_dot2)
            half = 0.5 * dt
            w[:, :] = w + half * (w_dot + w_dot2)
            v[:, :] = v + half * (v_dot + v_dot2)
        else:
            w[:, :] = w + dt * w_dot
            v[:, :] = v + dt * v_dot
    total = 0.0
    for value in w.ravel():
        total += value * value
    for value in v.ravel():
        total += value * value
    return math.sqrt(total)


@njit(cache=True)
def output_and_tune(w: Floats, v: Floats, x: Floats, index: NDArray[np.intp], r_all: Floats, kv_all: Floats, kz: float,
                    zb: float, z_norm: float, f: float, g: float, kappa: float, tau: Floats, w_dot: Floats,
                    v_dot: Floats, scratch: tuple[Floats, ...]) -> bool:
    """tau (k) of eq. 7.11; if it is finite, (W', V') into w_dot, v_dot. Returns whether it is finite."""
    sigma, slope, vx, r = scratch[0], scratch[1], scratch[2], scratch[3]
    k = index.size
    for j in range(k):
        r[j] = r_all[index[j]]
    _hidden(v, x, sigma, slope, vx)
    robust = -kz * (z_norm + zb)  # v = robust r (eq. 7.12)
    total = 0.0
    for j in range(k):
        acc = 0.0
        for h in range(sigma.size):
            acc += w[h, j] * sigma[h]
        tau[j] = acc + kv_all[index[j]] * r[j] - robust * r[j]
        total += tau[j]
    if not math.isfinite(total):
        return False
    _tune(w, v, x, r, sigma, slope, vx, f, g, kappa, w_dot, v_dot)
    return True


def scratch_buffers(n_inputs: int, hidden: int, n_joints: int) -> tuple[Floats, ...]:
    """The work arrays ``advance`` and ``output_and_tune`` use for one network (allocated once)."""
    return (np.empty(hidden + 1), np.empty(hidden), np.empty(hidden), np.empty(n_joints),
            np.empty((hidden + 1, n_joints)), np.empty((n_inputs, hidden)), np.empty((hidden + 1, n_joints)),
            np.empty((n_inputs, hidden)))


def warm_up() -> None:
    """Compile the kernels for the argument types the controller passes (or load them from the
    on-disk cache: ~0.4 s with numba's import; compiling takes 10-25 s once, after an install or an
    edit of this file). ``make setup`` and the test session call it, the controller on construction."""
    index = np.arange(2)
    w, v = np.zeros((3, 2)), np.zeros((11, 2))
    signals = np.zeros((6, 2))
    scratch = scratch_buffers(11, 2, 2)
    for heun in (False, True):
        z = advance(w, v, np.zeros_like(w), np.zeros_like(v), 1e-3, heun, index, signals[0], signals[1], signals[2],
                    signals[3], signals[4], signals[5], 1.0, 1.0,
                    0.1, np.empty(11), scratch)
    output_and_tune(w, v, np.ones(11), index, signals[0], signals[1], 0.01, 10.0, z, 1.0, 1.0, 0.1, np.empty(2),
                    np.empty_like(w), np.empty_like(v), scratch)
