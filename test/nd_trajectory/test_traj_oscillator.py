"""Relay RNN oscillator (table 4.1, eq. 4.1-4.2), cycle measurement and calibration."""

import math

import numpy as np
import pytest

from nd_trajectory.limit_cycle import PhaseMap, calibrate, measure_cycles, shaping_input_matrix
from nd_trajectory.oscillator import (
    RelayOscillator,
    describing_function_gain,
    describing_function_state,
    relay_activation,
)

OMEGAS = [math.pi / 6, 0.5, 0.8, math.pi, 2 * math.pi]


def test_relay_activation_is_the_printed_f_star():
    z = np.linspace(-3, 3, 41)
    r = 7.0
    assert np.allclose(relay_activation(z, r), 2.0 / (1.0 + np.exp(-r * z)) - 1.0)
    assert relay_activation(1e6, 50.0) == 1.0  # no overflow


def test_linear_part_realises_g_of_s():
    """Poles of the state matrix are those of G(s) = K / (s (s+1) (s+ω²)); K enters x1' only."""
    w = 0.8
    osc = RelayOscillator(w, 2.0, relay_d=0.5)
    a = np.column_stack([osc.derivative(np.eye(3)[i], 0.0) for i in range(3)])
    assert np.allclose(sorted(np.linalg.eigvals(a).real), sorted([0.0, -1.0, -w * w]), atol=1e-12)
    assert np.allclose(osc.derivative(np.zeros(3), 1.0), [2.0 * 0.5, 0.0, 0.0])
    # eq. 4.1: K = A π ω² (1+ω²) / (4d)
    assert describing_function_gain(1.0, w, 0.5) == pytest.approx(math.pi * w * w * (1 + w * w) / 2.0)


def test_scalar_relay_simulation_matches_generic_rk4():
    osc = RelayOscillator.from_describing_function(math.pi, 1.0)
    x = describing_function_state(1.0, math.pi)
    fast = osc.simulate_relay(x, 200, 1e-3)
    slow = [x]
    for _ in range(200):
        slow.append(osc.rk4_step(slow[-1], 1e-3, osc.relay_input))
    assert np.allclose(fast, np.array(slow), rtol=0, atol=1e-12)


def test_measure_cycles_recovers_a_sinusoid():
    w, a = 1.7, 0.3
    t = np.arange(0, 20, 0.01)
    states = np.column_stack([-a * w * w * np.cos(w * t + 0.4), -a * w * np.sin(w * t + 0.4), a * np.cos(w * t + 0.4)])
    meas = measure_cycles(t, states)
    assert meas.n_cycles >= 4
    assert np.allclose(2 * math.pi / meas.periods_s, w, rtol=1e-8)
    assert np.allclose(meas.amplitudes, a, rtol=1e-8)


@pytest.fixture(scope="module")
def calibrations():
    return {w: calibrate(w, 1.0, 1.0, 50.0, 1e-3) for w in OMEGAS}


@pytest.mark.parametrize("omega", OMEGAS)
def test_calibrated_cycle_matches_request(calibrations, omega):
    cal = calibrations[omega]
    # independent check: simulate 8 cycles from the recorded initial state and measure again
    osc, h = cal.oscillator, 1e-3
    n = math.ceil(8 * 2 * math.pi / omega / h)
    states = osc.simulate_relay(cal.cycle.initial_state, n, h)
    meas = measure_cycles(np.arange(n + 1) * h, states)
    freq_err = meas.frequency_rad_s(last=6) / omega - 1.0
    amp_err = meas.amplitude(last=6) - 1.0
    print(f"\nω={omega:.4f}: eq. 4.1 uncalibrated: frequency {cal.uncalibrated_frequency_error:+.3%}, amplitude "
          f"{cal.uncalibrated_amplitude_error:+.3%}; calibrated: frequency {freq_err:+.2e}, amplitude {amp_err:+.2e} "
          f"({cal.evaluations} evaluations, plant ω {osc.omega_plant_rad_s:.5f}, K {osc.gain_k:.5g})")
    assert abs(freq_err) <= 1e-3, f"frequency error {freq_err:+.3e} at ω={omega}"
    assert abs(amp_err) <= 1e-2, f"amplitude error {amp_err:+.3e} at ω={omega}"
    # the printed formula is off by several per cent (slow and large)
    assert cal.uncalibrated_frequency_error < -0.01 and cal.uncalibrated_amplitude_error > 0.02


@pytest.mark.parametrize("omega", OMEGAS)
def test_cycle_settles_within_six_cycles(calibrations, omega):
    """From the recorded initial state (what the DNN uses) and from the describing-function state."""
    cal = calibrations[omega]
    osc, h = cal.oscillator, 1e-3
    n = math.ceil(10 * 2 * math.pi / omega / h)
    for name, x0 in (("cycle", cal.cycle.initial_state), ("describing function", describing_function_state(1.0, omega))):
        meas = measure_cycles(np.arange(n + 1) * h, osc.simulate_relay(x0, n, h))
        cycles = meas.cycles_to_settle(omega, 1.0, 1e-3, 1e-2)
        print(f"\nω={omega:.4f}, start on the {name}: settled after {cycles:.2f} cycles")
        assert cycles <= 6.0, f"start on the {name}: not settled after {cycles} cycles"


def test_phase_map_is_exact_on_the_cycle(calibrations):
    cal = calibrations[math.pi]
    n = shaping_input_matrix(cal.cycle.amplitude, cal.cycle.omega_rad_s)
    pm = PhaseMap.from_cycle(cal.cycle, n)
    idx = np.arange(0, len(cal.cycle.times_s), 37)
    phases = np.array([pm.phase(n @ x) for x in cal.cycle.states[idx]])
    err = np.angle(np.exp(1j * (phases - cal.cycle.phases_rad[idx])))
    assert np.max(np.abs(err)) < 1e-4
    # the geometric angle alone would be off (x2/ω is not the exact cosine partner of x3)
    o = cal.cycle.states[idx] @ n.T
    raw = np.angle(np.exp(1j * (np.arctan2(-o[:, 1], o[:, 0]) - cal.cycle.phases_rad[idx])))
    assert np.max(np.abs(raw)) > 10 * np.max(np.abs(err))


def test_uncalibrated_design_keeps_eq_4_1(calibrations):
    cal = calibrate(math.pi, 1.0, 2.0, 50.0, 1e-3, enabled=False)
    assert cal.oscillator.omega_plant_rad_s == math.pi
    assert cal.oscillator.gain_k == pytest.approx(describing_function_gain(1.0, math.pi, 2.0))
    assert cal.frequency_error == pytest.approx(cal.uncalibrated_frequency_error, abs=1e-6)
