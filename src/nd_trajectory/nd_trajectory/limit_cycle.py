"""Measure, calibrate and record the oscillator's settled limit cycle.

Measurement: upward zero crossings of x3 give the periods, the peaks and troughs of x3
(zero crossings of x2 = x3') the amplitudes; both are located by cubic Hermite interpolation
between integration steps, using the exact derivatives (x3' = x2, x2' = x1).

Calibration (the describing function of eq. 4.1 is a few per cent off): find the plant
frequency ω_p and gain K for which the simulated, settled cycle has the requested frequency and
amplitude. Unknowns p = (ln ω_p, ln K), residual F(p) = (ln ω_meas/ω_req, ln A_meas/A_req);
Broyden's secant method in these log coordinates, starting from the describing-function design
with the identity as the Jacobian estimate (ω_meas ∝ ω_p, A_meas ∝ K to first order; the
smooth relay's finite sharpness couples the two, which the secant updates learn). Every
evaluation simulates with the same RK4 step as the runtime until two successive cycles agree
to 1e-9, warm-started from the previous cycle. It converges in 3-5 evaluations.

Phase: θ = 0 at the x3 peak, θ = ω (t - t_peak) along the settled cycle; :class:`PhaseMap` reads
θ back from a state (exact on the cycle) for desired-vs-learned comparisons.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.errors import TrajectoryError
from nd_trajectory.oscillator import RelayOscillator, describing_function_state

SETTLE_TOLERANCE = 1e-9  # relative change of period and amplitude between successive cycles


_Values = TypeVar("_Values", float, NDArray[np.float64])  # one scalar or one value per interval


def _hermite(p0: _Values, p1: _Values, m0: _Values, m1: _Values, h: _Values, s: _Values) -> _Values:
    """Cubic Hermite interpolant on [0, h] at s (values p, derivatives m)."""
    u = s / h
    h00 = 2 * u**3 - 3 * u**2 + 1
    h10 = u**3 - 2 * u**2 + u
    h01 = -2 * u**3 + 3 * u**2
    h11 = u**3 - u**2
    return h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1


def _hermite_slope(p0: _Values, p1: _Values, m0: _Values, m1: _Values, h: _Values, s: _Values) -> _Values:
    u = s / h
    return ((6 * u**2 - 6 * u) * p0 + (3 * u**2 - 4 * u + 1) * h * m0 + (-6 * u**2 + 6 * u) * p1
            + (3 * u**2 - 2 * u) * h * m1) / h


def _roots(times: NDArray[np.float64], value: NDArray[np.float64], slope: NDArray[np.float64],
           rising: bool) -> tuple[NDArray[np.float64], NDArray[np.intp], NDArray[np.float64]]:
    """Times where ``value`` crosses zero (upwards if ``rising``), interval indices and Hermite roots."""
    if rising:
        idx = np.nonzero((value[:-1] < 0.0) & (value[1:] >= 0.0))[0]
    else:
        idx = np.nonzero((value[:-1] > 0.0) & (value[1:] <= 0.0))[0]
    p0, p1, m0, m1 = value[idx], value[idx + 1], slope[idx], slope[idx + 1]
    h = times[idx + 1] - times[idx]
    s = h * p0 / (p0 - p1)
    for _ in range(4):  # Newton on the cubic
        d = _hermite_slope(p0, p1, m0, m1, h, s)
        s = np.clip(s - _hermite(p0, p1, m0, m1, h, s) / np.where(d == 0, 1.0, d), 0.0, h)
    return times[idx] + s, idx, s


@dataclass(frozen=True)
class CycleMeasurement:
    """Per-cycle periods and amplitudes of x3, cycle k running between upward crossings k and k+1."""

    crossing_times_s: NDArray[np.float64]
    periods_s: NDArray[np.float64]
    amplitudes: NDArray[np.float64]
    peak_times_s: NDArray[np.float64]
    peak_values: NDArray[np.float64]

    @property
    def n_cycles(self) -> int:
        return len(self.periods_s)

    def frequency_rad_s(self, last: int = 2) -> float:
        if self.n_cycles == 0:
            raise TrajectoryError("no complete oscillation cycle to measure")
        return 2.0 * math.pi / float(np.mean(self.periods_s[-last:]))

    def amplitude(self, last: int = 2) -> float:
        if self.n_cycles == 0:
            raise TrajectoryError("no complete oscillation cycle to measure")
        return float(np.mean(self.amplitudes[-last:]))

    def cycles_to_settle(self, omega_rad_s: float, amplitude: float, frequency_tolerance: float,
                         amplitude_tolerance: float, start_time_s: float = 0.0) -> float:
        """Nominal cycles from ``start_time_s`` until every later cycle has its frequency and amplitude
        within the relative tolerances of the given values (inf if the last cycle is still outside)."""
        freq_err = np.abs(2.0 * math.pi / self.periods_s / omega_rad_s - 1.0)
        amp_err = np.abs(self.amplitudes / amplitude - 1.0)
        good = (freq_err <= frequency_tolerance) & (amp_err <= amplitude_tolerance)
        if not good.size or not good[-1]:
            return math.inf
        bad = np.nonzero(~good)[0]
        first = 0 if bad.size == 0 else int(bad[-1]) + 1
        if first == 0:
            return 0.0
        return float((self.crossing_times_s[first] - start_time_s) * omega_rad_s / (2.0 * math.pi))


def measure_cycles(times_s: NDArray[np.float64], states: NDArray[np.float64]) -> CycleMeasurement:
    """Periods and amplitudes of x3 from a sampled trajectory (states: (N, 3) rows x1, x2, x3)."""
    x1, x2, x3 = states[:, 0], states[:, 1], states[:, 2]
    crossings, _, _ = _roots(times_s, x3, x2, rising=True)
    peak_t, peak_i, peak_s = _roots(times_s, x2, x1, rising=False)
    trough_t, trough_i, trough_s = _roots(times_s, x2, x1, rising=True)

    def value_at(i: NDArray[np.intp], s: NDArray[np.float64]) -> NDArray[np.float64]:
        h = times_s[i + 1] - times_s[i]
        return _hermite(x3[i], x3[i + 1], x2[i], x2[i + 1], h, s)

    peak_v, trough_v = value_at(peak_i, peak_s), value_at(trough_i, trough_s)
    amplitudes = []
    for a, b in itertools.pairwise(crossings):
        pk = peak_v[(peak_t > a) & (peak_t <= b)]
        tr = trough_v[(trough_t > a) & (trough_t <= b)]
        amplitudes.append(0.5 * (pk.max() - tr.min()) if pk.size and tr.size else math.nan)
    return CycleMeasurement(crossings, np.diff(crossings), np.asarray(amplitudes), peak_t, peak_v)


def _peak_state(osc: RelayOscillator, state: NDArray[np.float64], s0: float) -> NDArray[np.float64]:
    """The state where x2 = 0 (x3 peak) reached from ``state`` by a partial RK4 step near s0 (Newton)."""
    s = s0
    for _ in range(6):
        x = osc.rk4_step(state, s, osc.relay_input)
        s -= x[1] / x[0]  # x2' = x1
    x = osc.rk4_step(state, s, osc.relay_input)
    x[1] = 0.0
    return x


def settle(osc: RelayOscillator, state: NDArray[np.float64], substep_s: float, max_cycles: int = 80
           ) -> tuple[NDArray[np.float64], CycleMeasurement, float]:
    """Run the relay loop until successive cycles agree to SETTLE_TOLERANCE.

    Returns the state at the last x3 peak, the measurement of the last chunk, and the simulated time.
    """
    period_guess = 2.0 * math.pi / osc.omega_plant_rad_s
    chunk = max(math.ceil(3.2 * period_guess / substep_s), 8)
    simulated = 0.0
    while True:
        states = osc.simulate_relay(state, chunk, substep_s)
        times = np.arange(chunk + 1, dtype=float) * substep_s
        simulated += chunk * substep_s
        meas = measure_cycles(times, states)
        if meas.n_cycles >= 2:
            dp = abs(meas.periods_s[-1] / meas.periods_s[-2] - 1.0)
            da = abs(meas.amplitudes[-1] / meas.amplitudes[-2] - 1.0)
            period_guess = float(meas.periods_s[-1])
            chunk = max(math.ceil(3.2 * period_guess / substep_s), 8)
            if dp < SETTLE_TOLERANCE and da < SETTLE_TOLERANCE:
                _, idx, s = _roots(times, states[:, 1], states[:, 0], rising=False)
                return _peak_state(osc, states[idx[-1]], float(s[-1])), meas, simulated
        if simulated * osc.omega_plant_rad_s / (2.0 * math.pi) > max_cycles:
            raise TrajectoryError("oscillator cycle did not settle", omega_plant_rad_s=osc.omega_plant_rad_s,
                                  gain_k=osc.gain_k, cycles=max_cycles)
        state = states[-1]


@dataclass(frozen=True)
class LimitCycle:
    """One settled period of the relay loop, sampled every substep from the x3 peak (θ = 0)."""

    times_s: NDArray[np.float64]
    states: NDArray[np.float64]
    period_s: float
    amplitude: float

    @property
    def omega_rad_s(self) -> float:
        return 2.0 * math.pi / self.period_s

    @property
    def initial_state(self) -> NDArray[np.float64]:
        return np.array(self.states[0], dtype=float)

    @property
    def phases_rad(self) -> NDArray[np.float64]:
        return self.omega_rad_s * self.times_s


def record_cycle(osc: RelayOscillator, peak_state: NDArray[np.float64], substep_s: float) -> LimitCycle:
    """Simulate one period from a peak state on the settled cycle; samples cover [0, T)."""
    n = math.ceil(1.05 * 2.0 * math.pi / osc.omega_plant_rad_s / substep_s) + 2
    while True:
        states = osc.simulate_relay(peak_state, n, substep_s)
        times = np.arange(n + 1, dtype=float) * substep_s
        peak_t, _, _ = _roots(times, states[:, 1], states[:, 0], rising=False)
        if peak_t.size:
            break
        n *= 2
    period = float(peak_t[0])
    _, trough_i, trough_s = _roots(times, states[:, 1], states[:, 0], rising=True)
    i = int(trough_i[0])
    trough = _hermite(states[i, 2], states[i + 1, 2], states[i, 1], states[i + 1, 1], substep_s, trough_s[0])
    keep = times < period
    return LimitCycle(times[keep], states[keep], period, 0.5 * (float(peak_state[2]) - float(trough)))


@dataclass(frozen=True)
class Calibration:
    """Outcome of :func:`calibrate`: the oscillator to run, its cycle, and the errors before/after."""

    omega_request_rad_s: float
    amplitude_request: float
    oscillator: RelayOscillator
    cycle: LimitCycle
    uncalibrated_frequency_error: float  # relative, signed: ω_meas/ω_req - 1 of the eq. 4.1 design
    uncalibrated_amplitude_error: float
    frequency_error: float
    amplitude_error: float
    evaluations: int
    history: list[dict[str, float]] = field(default_factory=list)

    def report(self) -> dict[str, float | int | list[dict[str, float]]]:
        return {
            "omega_request_rad_s": self.omega_request_rad_s, "amplitude_request": self.amplitude_request,
            "omega_plant_rad_s": self.oscillator.omega_plant_rad_s, "gain_k": self.oscillator.gain_k,
            "relay_d": self.oscillator.relay_d, "relay_sharpness": self.oscillator.sharpness,
            "measured_omega_rad_s": self.cycle.omega_rad_s, "measured_amplitude": self.cycle.amplitude,
            "uncalibrated_frequency_error": self.uncalibrated_frequency_error,
            "uncalibrated_amplitude_error": self.uncalibrated_amplitude_error,
            "frequency_error": self.frequency_error, "amplitude_error": self.amplitude_error,
            "evaluations": self.evaluations, "history": self.history,
        }


def calibrate(omega_rad_s: float, amplitude: float, relay_d: float, sharpness: float, substep_s: float,
              enabled: bool = True, frequency_tolerance: float = 1e-7, amplitude_tolerance: float = 1e-6,
              max_evaluations: int = 20) -> Calibration:
    """Design the oscillator for the requested cycle frequency (rad/s) and x3 amplitude; see module doc."""
    osc = RelayOscillator.from_describing_function(omega_rad_s, amplitude, relay_d, sharpness)
    state = describing_function_state(amplitude, omega_rad_s)
    target = np.array([math.log(omega_rad_s), math.log(amplitude)])
    p = np.array([math.log(osc.omega_plant_rad_s), math.log(osc.gain_k)])
    jac = np.eye(2)
    history: list[dict[str, float]] = []
    residual_prev = p_prev = None
    uncal: tuple[float, float] | None = None
    for _evaluation in range(1, max_evaluations + 1):
        osc = RelayOscillator(math.exp(p[0]), math.exp(p[1]), relay_d, sharpness)
        state, meas, _ = settle(osc, state, substep_s)
        measured = np.array([math.log(meas.frequency_rad_s()), math.log(meas.amplitude())])
        residual = measured - target
        freq_err, amp_err = math.expm1(residual[0]), math.expm1(residual[1])
        history.append({"omega_plant_rad_s": osc.omega_plant_rad_s, "gain_k": osc.gain_k,
                        "frequency_error": freq_err, "amplitude_error": amp_err})
        if uncal is None:
            uncal = (freq_err, amp_err)
        converged = abs(freq_err) < frequency_tolerance and abs(amp_err) < amplitude_tolerance
        if not enabled or converged:
            break
        if residual_prev is not None and p_prev is not None:  # Broyden update of the 2x2 Jacobian
            dp, dr = p - p_prev, residual - residual_prev
            jac = jac + np.outer(dr - jac @ dp, dp) / float(dp @ dp)
        p_prev, residual_prev = p.copy(), residual
        step = np.linalg.solve(jac, residual)
        p = p - step
        state = state * math.exp(-step[1])  # warm start: the cycle scales roughly with K
    else:
        raise TrajectoryError("oscillator calibration did not converge", omega_rad_s=omega_rad_s,
                              amplitude=amplitude, frequency_error=freq_err, amplitude_error=amp_err)
    cycle = record_cycle(osc, state, substep_s)
    assert uncal is not None
    return Calibration(omega_rad_s, amplitude, osc, cycle, uncal[0], uncal[1],
                       cycle.omega_rad_s / omega_rad_s - 1.0, cycle.amplitude / amplitude - 1.0,
                       len(history), history)


def shaping_input_matrix(amplitude: float, omega_rad_s: float) -> NDArray[np.float64]:
    """N with o = N x = (x3/A, x2/(Aω)): the normalised state fed to the shaping nets (o' = N x', o'' = N x'')."""
    return np.array([[0.0, 0.0, 1.0 / amplitude], [0.0, 1.0 / (amplitude * omega_rad_s), 0.0]])


class PhaseMap:
    """θ(o) for the normalised state o = (x3/A, x2/(Aω)) ≈ (cos θ, -sin θ): the geometric angle
    φ = atan2(-o2, o1) corrected by a periodic table θ - φ sampled on the settled cycle."""

    def __init__(self, grid_rad: NDArray[np.float64], correction_rad: NDArray[np.float64]) -> None:
        self.grid_rad = np.asarray(grid_rad, dtype=float)
        self.correction_rad = np.asarray(correction_rad, dtype=float)
        n = self.grid_rad.size
        if n < 4 or self.correction_rad.shape != (n,) or not np.allclose(self.grid_rad, np.arange(n) * 2 * math.pi / n):
            raise TrajectoryError("phase map needs a uniform grid over [0, 2π) and one correction per point", n_grid=n)

    @classmethod
    def from_cycle(cls, cycle: LimitCycle, matrix: NDArray[np.float64], n_grid: int = 720) -> PhaseMap:
        o = cycle.states @ matrix.T
        phi = np.unwrap(np.arctan2(-o[:, 1], o[:, 0]))
        if np.any(np.diff(phi) <= 0.0):
            raise TrajectoryError("the normalised cycle does not turn monotonically about the origin")
        theta = cycle.phases_rad
        phi = np.append(phi, phi[0] + 2 * math.pi)  # close the loop
        theta = np.append(theta, 2 * math.pi)
        grid = np.linspace(0.0, 2 * math.pi, n_grid, endpoint=False)
        unwrapped_grid = grid + 2 * math.pi * (grid < phi[0])
        correction = np.interp(unwrapped_grid, phi, theta) - unwrapped_grid
        correction = (correction + math.pi) % (2 * math.pi) - math.pi
        return cls(grid, correction)

    def phase(self, o: NDArray[np.float64]) -> float:
        """θ in [0, 2π) of a normalised state (linear interpolation on the uniform grid)."""
        phi = math.atan2(-o[1], o[0]) % (2 * math.pi)
        n = self.grid_rad.size
        u = phi / (2 * math.pi) * n
        i = int(u) % n
        f = u - int(u)
        c = self.correction_rad
        return float((phi + (1.0 - f) * c[i] + f * c[(i + 1) % n]) % (2 * math.pi))
