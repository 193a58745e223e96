"""The relay-feedback RNN oscillator of thesis ch. 4.1.1 (table 4.1, eq. 4.1-4.2).

Three neurons (eq. 2.14 with the weights of table 4.1, linear activations, no leak term; DESIGN 7)
realise G(s) = K / (s (s+1) (s+ω²)):

    x1' = -(ω²+1) x1 - ω² x2 + K u,   x2' = x1,   x3' = x2,

driven by the smooth relay u = d e with e = f*(w_RN x3), f*(z) = 2/(1+e^(-rz)) - 1 = tanh(rz/2)
and w_RN = -1. The describing function puts the cycle at the phase crossover ω with amplitude
A = 4dK / (π ω² (1+ω²)), i.e. K = Aπω²(1+ω²)/(4d) (eq. 4.1). The real cycle is a few per cent
slow and large (harmonics), so :mod:`nd_trajectory.limit_cycle` calibrates ω and K.

Here ``omega_plant_rad_s`` is the ω written into the plant; it equals the requested cycle
frequency only before calibration. Only the product K d matters; d is kept for the thesis's form.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import overload

import numpy as np
from numpy.typing import NDArray

W_RN = -1.0  # relay feedback weight w_RN (ch. 4.1.1)


@overload
def relay_activation(z: float, sharpness: float) -> float: ...
@overload
def relay_activation(z: NDArray[np.float64], sharpness: float) -> NDArray[np.float64]: ...
def relay_activation(z: NDArray[np.float64] | float, sharpness: float) -> NDArray[np.float64] | float:
    """f*(z) = 2/(1+exp(-r z)) - 1, written as tanh(r z / 2) (no overflow; DESIGN 7)."""
    value: NDArray[np.float64] | float = np.tanh(0.5 * sharpness * z)
    return value


def relay_activation_derivative(z: NDArray[np.float64] | float, sharpness: float) -> NDArray[np.float64] | float:
    """d f*/dz = (r/2) (1 - tanh²(r z / 2))."""
    t = np.tanh(0.5 * sharpness * z)
    slope: NDArray[np.float64] | float = 0.5 * sharpness * (1.0 - t * t)
    return slope


def describing_function_gain(amplitude: float, omega_rad_s: float, relay_d: float) -> float:
    """K = A π ω² (1+ω²) / (4 d): the describing-function estimate of eq. 4.1."""
    return amplitude * math.pi * omega_rad_s**2 * (1.0 + omega_rad_s**2) / (4.0 * relay_d)


def describing_function_state(amplitude: float, omega_rad_s: float) -> NDArray[np.float64]:
    """State (x1, x2, x3) of the ideal cycle x3 = A cos ωt at t = 0 (its peak): (-Aω², 0, A)."""
    return np.array([-amplitude * omega_rad_s**2, 0.0, amplitude])


@dataclass(frozen=True)
class RelayOscillator:
    """The three-neuron RNN of table 4.1 with its smooth relay (eq. 4.2 with f* for the sign)."""

    omega_plant_rad_s: float
    gain_k: float
    relay_d: float = 1.0
    sharpness: float = 50.0
    w_rn: float = W_RN

    @classmethod
    def from_describing_function(cls, omega_rad_s: float, amplitude: float, relay_d: float = 1.0,
                                 sharpness: float = 50.0) -> RelayOscillator:
        """The uncalibrated design: plant ω = the request, K from eq. 4.1."""
        return cls(omega_rad_s, describing_function_gain(amplitude, omega_rad_s, relay_d), relay_d, sharpness)

    def relay_input(self, state: NDArray[np.float64]) -> float:
        """e = f*(w_RN x3): what the relay feeds the RNN (and the feedback net's training target)."""
        return float(relay_activation(self.w_rn * state[2], self.sharpness))

    def derivative(self, state: NDArray[np.float64], e: float) -> NDArray[np.float64]:
        """Exact state derivative for oscillator input e (u = d e); table 4.1 in eq. 2.14."""
        w2 = self.omega_plant_rad_s**2
        x1, x2, _ = state
        return np.array([-(w2 + 1.0) * x1 - w2 * x2 + self.gain_k * self.relay_d * e, x1, x2])

    def rk4_step(self, state: NDArray[np.float64], h: float,
                 input_fn: Callable[[NDArray[np.float64]], float]) -> NDArray[np.float64]:
        """One classical Runge-Kutta step of size h with the input e = input_fn(state) (relay or feedback net)."""
        k1 = self.derivative(state, input_fn(state))
        s = state + 0.5 * h * k1
        k2 = self.derivative(s, input_fn(s))
        s = state + 0.5 * h * k2
        k3 = self.derivative(s, input_fn(s))
        s = state + h * k3
        k4 = self.derivative(s, input_fn(s))
        return state + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def rk4_relay_step(self, state: NDArray[np.float64], h: float) -> NDArray[np.float64]:
        """:meth:`rk4_step` under the relay, in the scalar form of :meth:`simulate_relay` (same numbers)."""
        return np.array(self.simulate_relay(state, 1, h)[1], dtype=float)

    def simulate_relay(self, state: NDArray[np.float64], n_steps: int, h: float) -> NDArray[np.float64]:
        """RK4 under the relay, every step recorded: (n_steps+1, 3). Same arithmetic as :meth:`rk4_step`
        with :meth:`relay_input`, in scalar form (about 1 µs per step) for calibration."""
        a = -(self.omega_plant_rad_s**2 + 1.0)
        b = -self.omega_plant_rad_s**2
        kd = self.gain_k * self.relay_d
        c = 0.5 * self.sharpness * self.w_rn
        tanh = math.tanh
        x1, x2, x3 = (float(v) for v in state)
        out = np.empty((n_steps + 1, 3))
        out[0] = x1, x2, x3
        hh = 0.5 * h
        h6 = h / 6.0
        for i in range(1, n_steps + 1):
            k11 = a * x1 + b * x2 + kd * tanh(c * x3)
            y1, y2, y3 = x1 + hh * k11, x2 + hh * x1, x3 + hh * x2
            k21 = a * y1 + b * y2 + kd * tanh(c * y3)
            z1, z2, z3 = x1 + hh * k21, x2 + hh * y1, x3 + hh * y2
            k31 = a * z1 + b * z2 + kd * tanh(c * z3)
            v1, v2, v3 = x1 + h * k31, x2 + h * z1, x3 + h * z2
            k41 = a * v1 + b * v2 + kd * tanh(c * v3)
            x1, x2, x3 = (x1 + h6 * (k11 + 2.0 * k21 + 2.0 * k31 + k41),
                          x2 + h6 * (x1 + 2.0 * y1 + 2.0 * z1 + v1),
                          x3 + h6 * (x2 + 2.0 * y2 + 2.0 * z2 + v2))
            out[i] = x1, x2, x3
        return out
