"""Fused kernels of the M-ZNN (numba, compiled once and cached on disk): the right-hand side of
eq. 6.19 and a whole RK4 step, for the small matrices of CLIK (M = 2 … 14 task rows).

The same arithmetic as ``nd_ik.mzn.MZnn`` (its numpy methods are the reference the tests compare
these with, to ~1e-12), without the ~15 numpy calls per right-hand side:

    M = A A^T + lambda^2 I,  G = Adot A^T + A Adot^T
    Xdot M = Adot^T - gamma F(X M - A^T) - X G                                  (eq. 6.19)

solved for Xdot row by row with one Cholesky factorisation of M (symmetric positive definite:
lambda > 0), where numpy uses an LU solve: the two agree to rounding.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray


@njit(cache=True)
def _power_sigmoid(e: float, p: float, zeta: float, scale: float) -> float:
    """eq. 6.12 as fixed in nd_ik.mzn.power_sigmoid: e^p for |e| >= 1, else tanh(zeta e / 2) / tanh(zeta / 2)."""
    if abs(e) >= 1.0:
        return float(e ** p)
    return math.tanh((0.5 * zeta) * e) * scale


@njit(cache=True)
def _row_dot(a: NDArray[np.float64], i: int, b: NDArray[np.float64], j: int) -> float:
    """Row i of a dot row j of b, summed in column order."""
    acc = 0.0
    for k in range(a.shape[1]):
        acc += a[i, k] * b[j, k]
    return acc


@njit(cache=True)
def _gram(a: NDArray[np.float64], damping: float, m: NDArray[np.float64]) -> None:
    """M = A A^T + lambda^2 I."""
    rows = a.shape[0]
    for i in range(rows):
        for j in range(i + 1):
            m[i, j] = m[j, i] = _row_dot(a, i, a, j)
        m[i, i] += damping * damping


@njit(cache=True)
def _cholesky(m: NDArray[np.float64], low: NDArray[np.float64]) -> None:
    """low low^T = m (lower triangle of ``low``)."""
    n = m.shape[0]
    for j in range(n):
        acc = m[j, j]
        for k in range(j):
            acc -= low[j, k] * low[j, k]
        low[j, j] = math.sqrt(acc)
        for i in range(j + 1, n):
            acc = m[i, j]
            for k in range(j):
                acc -= low[i, k] * low[j, k]
            low[i, j] = acc / low[j, j]


@njit(cache=True)
def _solve_rows(low: NDArray[np.float64], rhs: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """out M = rhs row by row, M = low low^T (M symmetric: each row solves M y = r)."""
    n = low.shape[0]
    for row in range(rhs.shape[0]):
        for i in range(n):  # low z = r
            acc = rhs[row, i]
            for k in range(i):
                acc -= low[i, k] * out[row, k]
            out[row, i] = acc / low[i, i]
        for i in range(n - 1, -1, -1):  # low^T y = z
            acc = out[row, i]
            for k in range(i + 1, n):
                acc -= low[k, i] * out[row, k]
            out[row, i] = acc / low[i, i]


@njit(cache=True)
def _gram_rate(a: NDArray[np.float64], a_dot: NDArray[np.float64], g: NDArray[np.float64]) -> None:
    """G = Adot A^T + A Adot^T = P + P^T with P = Adot A^T."""
    rows = a.shape[0]
    for i in range(rows):  # P
        for j in range(rows):
            g[i, j] = _row_dot(a_dot, i, a, j)
    for i in range(rows):
        for j in range(i + 1):
            g[i, j] = g[j, i] = g[i, j] + g[j, i]


@njit(cache=True)
def _rhs(x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64], m: NDArray[np.float64],
         g: NDArray[np.float64], gamma: float, p: float, zeta: float, scale: float,
         out: NDArray[np.float64]) -> None:
    """Adot^T - gamma F(X M - A^T) - X G into out (N x M)."""
    n_rows, n_cols = a.shape  # A is M x N; X is N x M
    for i in range(n_cols):
        for j in range(n_rows):
            xm = 0.0
            xg = 0.0
            for k in range(n_rows):
                xm += x[i, k] * m[k, j]
                xg += x[i, k] * g[k, j]
            out[i, j] = a_dot[j, i] - gamma * _power_sigmoid(xm - a[j, i], p, zeta, scale) - xg


@njit(cache=True)
def rate(x: NDArray[np.float64], a: NDArray[np.float64], a_dot: NDArray[np.float64], gamma: float, damping: float, p: float,
         zeta: float) -> NDArray[np.float64]:
    """Xdot of eq. 6.19 (``MZnn.rate``)."""
    n_rows = a.shape[0]
    m = np.empty((n_rows, n_rows))
    g = np.empty((n_rows, n_rows))
    low = np.zeros((n_rows, n_rows))
    rhs = np.empty(x.shape)
    out = np.empty(x.shape)
    _gram(a, damping, m)
    _gram_rate(a, a_dot, g)
    _cholesky(m, low)
    _rhs(x, a, a_dot, m, g, gamma, p, zeta, 1.0 / math.tanh(0.5 * zeta), rhs)
    _solve_rows(low, rhs, out)
    return out


@njit(cache=True)
def rk4_step(x: NDArray[np.float64], a0: NDArray[np.float64], ad0: NDArray[np.float64], am: NDArray[np.float64],
             adm: NDArray[np.float64], a1: NDArray[np.float64], ad1: NDArray[np.float64], dt: float, gamma: float,
             damping: float, p: float, zeta: float) -> NDArray[np.float64]:
    """One classical RK4 step of eq. 6.19 with (A, Adot) at s = 0, dt/2, dt (``MZnn.step``)."""
    half = 0.5 * dt
    k1 = rate(x, a0, ad0, gamma, damping, p, zeta)
    k2 = rate(x + half * k1, am, adm, gamma, damping, p, zeta)
    k3 = rate(x + half * k2, am, adm, gamma, damping, p, zeta)
    k4 = rate(x + dt * k3, a1, ad1, gamma, damping, p, zeta)
    return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@njit(cache=True)
def residual(x: NDArray[np.float64], a: NDArray[np.float64], damping: float) -> float:
    """||X (A A^T + lambda^2 I) - A^T||_F (eq. 6.15)."""
    n_rows = a.shape[0]
    m = np.empty((n_rows, n_rows))
    _gram(a, damping, m)
    total = 0.0
    for i in range(x.shape[0]):
        for j in range(n_rows):
            acc = 0.0
            for k in range(n_rows):
                acc += x[i, k] * m[k, j]
            diff = acc - a[j, i]
            total += diff * diff
    return math.sqrt(total)


def warm_up() -> None:
    """Compile the kernels for float64 C-ordered matrices (or load them from the on-disk cache;
    compiling takes a few seconds once, after an install or an edit of this file). ``make setup``
    and the test session call it, ``MZnn`` on construction."""
    a = np.eye(2, 3)
    x = np.ascontiguousarray(a.T)
    rate(x, a, a, 10.0, 0.05, 3, 4.0)
    rk4_step(x, a, a, a, a, a, a, 1e-3, 10.0, 0.05, 3, 4.0)
    residual(x, a, 0.05)
