"""Task curves on the oscillator phase θ ∈ [0, 2π): what the shaping networks learn.

Every curve maps θ (scalar or array (N,)) to task coordinates (1-3 components) with exact
derivatives d/dθ and d²/dθ²; in time, y' = ω dy/dθ and y'' = ω² d²y/dθ² on the settled cycle.
``phase_offset_rad`` shifts every curve: it is evaluated at θ + offset.

- :class:`Circle`: centre (2 or 3 values: a third one is held constant), diameter, direction
  (+1 counter-clockwise, -1 clockwise); starts at centre + (R, 0) for a zero offset.
- :class:`FigureEight`: x = cx + ax cos θ, y = cy - ay sin 2θ (ch. 4.3.2 with δ = π/2; the
  thesis's 0.5 and 1 rad/s become harmonics 1 and 2 of the oscillator: its period is the curve's).
- :class:`Sinusoid`: mean + amplitude cos θ, per component (e.g. COM z = 0.7 + 0.1 cos θ).
- :class:`Constant`: a fixed value.
- :class:`PiecewiseCurve`: periodic C² cubic spline through keyframes at given phases (gaits).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.errors import TrajectoryError

TWO_PI = 2.0 * math.pi


class Curve:
    """Base: subclasses implement :meth:`_evaluate` on offset-shifted phases (N,)."""

    phase_offset_rad: float = 0.0

    @property
    def dimension(self) -> int:
        raise NotImplementedError

    @property
    def is_constant(self) -> bool:
        return False

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        raise NotImplementedError

    def evaluate(self, theta: float | NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                 NDArray[np.float64]]:
        """(value, d/dθ, d²/dθ²): (n,) each for a scalar θ, (N, n) for an array."""
        scalar = np.ndim(theta) == 0
        th = np.atleast_1d(np.asarray(theta, dtype=float)) + self.phase_offset_rad
        v, d1, d2 = self._evaluate(th)
        return (v[0], d1[0], d2[0]) if scalar else (v, d1, d2)

    def value(self, theta: float | NDArray[np.float64]) -> NDArray[np.float64]:
        return self.evaluate(theta)[0]

    def value_at(self, theta: float) -> NDArray[np.float64]:
        """Value at one phase (scalar fast path where a subclass has one)."""
        return self.evaluate(float(theta))[0]


def _planar(center: NDArray[np.float64], xy: tuple[NDArray[np.float64], ...]) -> NDArray[np.float64]:
    """Stack planar components and append any constant third centre component."""
    out = np.empty((xy[0].shape[0], center.size))
    out[:, 0], out[:, 1] = center[0] + xy[0], center[1] + xy[1]
    if center.size == 3:
        out[:, 2] = center[2]
    return out


def _planar_rate(center: NDArray[np.float64], xy: tuple[NDArray[np.float64], ...]) -> NDArray[np.float64]:
    return _planar(np.zeros_like(center), xy)


@dataclass(frozen=True)
class Circle(Curve):
    center: tuple[float, ...]
    diameter: float
    direction: int = 1
    phase_offset_rad: float = 0.0

    def __post_init__(self) -> None:
        if len(self.center) not in (2, 3):
            raise TrajectoryError("circle centre needs 2 or 3 components", center=self.center)

    @property
    def dimension(self) -> int:
        return len(self.center)

    def value_at(self, theta: float) -> NDArray[np.float64]:
        a = self.direction * (theta + self.phase_offset_rad)
        r = 0.5 * self.diameter
        return np.array([self.center[0] + r * math.cos(a), self.center[1] + r * math.sin(a), *self.center[2:]])

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        c, r, s = np.asarray(self.center, dtype=float), 0.5 * self.diameter, float(self.direction)
        cos, sin = np.cos(s * theta), np.sin(s * theta)
        return (_planar(c, (r * cos, r * sin)), _planar_rate(c, (-s * r * sin, s * r * cos)),
                _planar_rate(c, (-r * cos, -r * sin)))


@dataclass(frozen=True)
class FigureEight(Curve):
    center: tuple[float, ...]
    amplitude: tuple[float, float] = (0.5, 0.5)
    phase_offset_rad: float = 0.0

    def __post_init__(self) -> None:
        if len(self.center) not in (2, 3) or len(self.amplitude) != 2:
            raise TrajectoryError("figure-eight needs a 2-3 component centre and 2 amplitudes",
                                  center=self.center, amplitude=self.amplitude)

    @property
    def dimension(self) -> int:
        return len(self.center)

    def value_at(self, theta: float) -> NDArray[np.float64]:
        a = theta + self.phase_offset_rad
        ax, ay = self.amplitude
        return np.array([self.center[0] + ax * math.cos(a), self.center[1] - ay * math.sin(2 * a), *self.center[2:]])

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        c = np.asarray(self.center, dtype=float)
        ax, ay = self.amplitude
        return (_planar(c, (ax * np.cos(theta), -ay * np.sin(2 * theta))),
                _planar_rate(c, (-ax * np.sin(theta), -2 * ay * np.cos(2 * theta))),
                _planar_rate(c, (-ax * np.cos(theta), 4 * ay * np.sin(2 * theta))))


@dataclass(frozen=True)
class Sinusoid(Curve):
    mean: tuple[float, ...]
    amplitude: tuple[float, ...]
    phase_offset_rad: float = 0.0

    def __post_init__(self) -> None:
        if len(self.mean) != len(self.amplitude) or not 1 <= len(self.mean) <= 3:
            raise TrajectoryError("sinusoid needs mean and amplitude of the same length (1-3)",
                                  mean=self.mean, amplitude=self.amplitude)

    @property
    def dimension(self) -> int:
        return len(self.mean)

    def value_at(self, theta: float) -> NDArray[np.float64]:
        c = math.cos(theta + self.phase_offset_rad)
        return np.array([m + a * c for m, a in zip(self.mean, self.amplitude, strict=True)])

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        m, a = np.asarray(self.mean, dtype=float), np.asarray(self.amplitude, dtype=float)
        cos, sin = np.cos(theta)[:, None], np.sin(theta)[:, None]
        return m + a * cos, -a * sin, -a * cos


@dataclass(frozen=True)
class Constant(Curve):
    constant: tuple[float, ...]
    phase_offset_rad: float = 0.0

    @property
    def dimension(self) -> int:
        return len(self.constant)

    @property
    def is_constant(self) -> bool:
        return True

    def value_at(self, theta: float) -> NDArray[np.float64]:
        return np.array(self.constant, dtype=float)

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        v = np.broadcast_to(np.asarray(self.constant, dtype=float), (theta.size, self.dimension)).copy()
        return v, np.zeros_like(v), np.zeros_like(v)


class PiecewiseCurve(Curve):
    """Periodic cubic spline (C², period 2π) through ``keyframes`` (K, n) at ``phases_rad`` (K,)."""

    def __init__(self, phases_rad: NDArray[np.float64], keyframes: NDArray[np.float64], phase_offset_rad: float = 0.0) -> None:
        t = np.asarray(phases_rad, dtype=float)
        y = np.asarray(keyframes, dtype=float)
        if y.ndim == 1:
            y = y[:, None]
        if t.ndim != 1 or t.size < 3 or y.shape[0] != t.size:
            raise TrajectoryError("piecewise curve needs >= 3 keyframes with one phase each",
                                  n_phases=t.size, keyframes_shape=y.shape)
        if np.any(np.diff(t) <= 0) or t[0] < 0 or t[-1] >= TWO_PI:
            raise TrajectoryError("keyframe phases must increase strictly within [0, 2π)", phases=t.tolist())
        self.phases_rad, self.keyframes, self.phase_offset_rad = t, y, float(phase_offset_rad)
        k = t.size
        h = np.diff(np.append(t, t[0] + TWO_PI))  # h[i] = t[i+1] - t[i], cyclic
        a = np.zeros((k, k))
        rhs = np.zeros_like(y)
        for i in range(k):
            im = (i - 1) % k
            ip = (i + 1) % k
            a[i, im] += h[im]
            a[i, i] += 2.0 * (h[im] + h[i])
            a[i, ip] += h[i]
            rhs[i] = 6.0 * ((y[ip] - y[i]) / h[i] - (y[i] - y[im]) / h[im])
        self._m = np.linalg.solve(a, rhs)  # second derivatives at the knots
        self._h = h

    @property
    def dimension(self) -> int:
        return int(self.keyframes.shape[1])

    def value_at(self, theta: float) -> NDArray[np.float64]:
        t, k = self.phases_rad, self.phases_rad.size
        th = (theta + self.phase_offset_rad - t[0]) % TWO_PI + t[0]
        i = min(max(int(np.searchsorted(t, th, side="right")) - 1, 0), k - 1)
        ip = (i + 1) % k
        h = self._h[i]
        s = th - t[i]
        r = h - s
        mi, mp = self._m[i], self._m[ip]
        value: NDArray[np.float64] = (mi * r**3 + mp * s**3) / (6 * h) + (self.keyframes[i] / h - mi * h / 6) * r + (
            self.keyframes[ip] / h - mp * h / 6) * s
        return value

    def _evaluate(self, theta: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        t, y, m, h = self.phases_rad, self.keyframes, self._m, self._h
        k = t.size
        th = np.mod(theta - t[0], TWO_PI) + t[0]
        i = np.clip(np.searchsorted(t, th, side="right") - 1, 0, k - 1)
        ip = (i + 1) % k
        hi = h[i][:, None]
        s = (th - t[i])[:, None]
        r = hi - s
        mi, mp, yi, yp = m[i], m[ip], y[i], y[ip]
        value = (mi * r**3 + mp * s**3) / (6 * hi) + (yi / hi - mi * hi / 6) * r + (yp / hi - mp * hi / 6) * s
        first = (-mi * r**2 + mp * s**2) / (2 * hi) - (yi / hi - mi * hi / 6) + (yp / hi - mp * hi / 6)
        second = (mi * r + mp * s) / hi
        return value, first, second


CURVE_KINDS = ("circle", "figure_eight", "sinusoid", "constant", "piecewise", "gait")


def curve_to_dict(curve: Curve) -> dict[str, Any]:
    """JSON-able description of a curve (for the saved DNN and the spec hash)."""
    if isinstance(curve, Circle):
        return {"kind": "circle", "center": list(curve.center), "diameter": curve.diameter,
                "direction": curve.direction, "phase_offset_rad": curve.phase_offset_rad}
    if isinstance(curve, FigureEight):
        return {"kind": "figure_eight", "center": list(curve.center), "amplitude": list(curve.amplitude),
                "phase_offset_rad": curve.phase_offset_rad}
    if isinstance(curve, Sinusoid):
        return {"kind": "sinusoid", "mean": list(curve.mean), "amplitude": list(curve.amplitude),
                "phase_offset_rad": curve.phase_offset_rad}
    if isinstance(curve, Constant):
        return {"kind": "constant", "value": list(curve.constant), "phase_offset_rad": curve.phase_offset_rad}
    if isinstance(curve, PiecewiseCurve):
        return {"kind": "piecewise", "phases_rad": curve.phases_rad.tolist(), "keyframes": curve.keyframes.tolist(),
                "phase_offset_rad": curve.phase_offset_rad}
    from nd_trajectory.gait import GaitCurve

    if isinstance(curve, GaitCurve):
        return {"kind": "gait", "name": curve.name, "gait": curve.config.shape_dict(), "phase_offset_rad": curve.phase_offset_rad}
    raise TrajectoryError("cannot describe curve", curve=type(curve).__name__)


def curve_from_dict(data: Mapping[str, Any]) -> Curve:
    kind, offset = data.get("kind"), float(data.get("phase_offset_rad", 0.0))
    if kind == "circle":
        return Circle(tuple(data["center"]), float(data["diameter"]), int(data["direction"]), offset)
    if kind == "figure_eight":
        return FigureEight(tuple(data["center"]), tuple(data["amplitude"]), offset)
    if kind == "sinusoid":
        return Sinusoid(tuple(data["mean"]), tuple(data["amplitude"]), offset)
    if kind == "constant":
        return Constant(tuple(data["value"]), offset)
    if kind == "piecewise":
        return PiecewiseCurve(np.asarray(data["phases_rad"]), np.asarray(data["keyframes"]), offset)
    if kind == "gait":
        from nd_trajectory.gait import GaitConfig, GaitCurve

        return GaitCurve(GaitConfig.from_mapping(data["gait"]), data["name"], offset)
    raise TrajectoryError("unknown curve kind", kind=kind, known=CURVE_KINDS)
