"""PD, computed torque and the neuro-adaptive controller closing the loop on the numpy arm (no ROS):
the circle of the three-link scenarios (0.5 m diameter, 2 pi rad/s), 1 ms steps, started on the
reference. Short runs; the 50 s acceptance numbers come from bench/track_control.py."""

import numpy as np
import pytest

from nd_control.arm_model import three_link_arm
from nd_control.computed_torque import ComputedTorqueController
from nd_control.nac import NacGains, NetworkGroup, NeuroAdaptiveController
from nd_control.pd import PDController
from nd_control.planar_reference import CircleReference, RandomSmoothReference
from nd_control.tracking_sim import run_tracking

NAMES = ("joint1", "joint2", "joint3")
LIMITS = np.array([400.0, 250.0, 120.0])
KV, LAMBDA = 50.0, 5.0
ARM = three_link_arm()
# the model-uncertainty plant: masses +30 %, 1 kg at the tip, viscous + Coulomb joint friction
TRUE_ARM = ARM.with_mass_scale(1.3).with_payload(1.0, inertia_kg_m2=0.001).with_joint_friction(0.5, 1.0)
CIRCLE = CircleReference()


def nac():
    gains = NacGains(kv=np.array([KV]), lam=np.array([LAMBDA]), kz=0.01, zb=10.0, f=200.0, g=50.0, kappa=0.01)
    return NeuroAdaptiveController(NAMES, LIMITS, [NetworkGroup("arm", NAMES, 10)], gains, integrator="heun")


def circle_rms(plant, controller, duration_s, window_s=3.0):
    run = run_tracking(plant, controller, CIRCLE, duration_s, period_s=1.0)
    assert run.diagnostics.saturations == 0
    return run.rms_rad(duration_s - window_s)


@pytest.fixture(scope="module")
def baselines():
    pd = PDController.from_filtered_error_gains(NAMES, LIMITS, KV, LAMBDA)
    return {
        "pd": circle_rms(ARM, pd, 3.0, 2.0),
        "ct_exact": circle_rms(ARM, ComputedTorqueController(NAMES, LIMITS, ARM, 100.0, 20.0), 3.0, 2.0),
        "ct_heavy_model": circle_rms(ARM, ComputedTorqueController(NAMES, LIMITS, ARM.with_mass_scale(1.3), 100.0, 20.0),
                                     3.0, 2.0),
        "ct_on_true_arm": circle_rms(TRUE_ARM, ComputedTorqueController(NAMES, LIMITS, ARM, 100.0, 20.0), 3.0, 2.0),
    }


def test_baselines_order(baselines):
    # exact computed torque is the floor; a 30 % heavier model and PD are far worse
    assert baselines["ct_exact"] < 1e-3
    assert baselines["ct_heavy_model"] > 10 * baselines["ct_exact"]
    assert baselines["pd"] > 0.05


def test_nac_learns_the_dynamics_on_the_nominal_arm(baselines):
    rms = circle_rms(ARM, nac(), 10.0)
    assert rms < 3e-3
    assert rms < baselines["pd"] / 30  # same K_v and Lambda, without the network
    assert rms < baselines["ct_heavy_model"] / 5  # and still improving at 10 s (bench: 50 s)


def test_nac_needs_no_model_where_computed_torque_fails(baselines):
    rms = circle_rms(TRUE_ARM, nac(), 10.0)
    assert rms < baselines["ct_on_true_arm"] / 10
    assert rms < 1e-2


def test_filtered_error_and_weights_stay_bounded_on_a_random_reference():
    """UUB (eq. 7.34-7.35): started 0.2 rad off a random smooth reference, ||r|| falls into a small
    ball and ||Z_hat||_F stays bounded (no projection needed) and finite."""
    reference = RandomSmoothReference.draw(np.random.default_rng(5), 3, amplitude_rad=0.6, max_omega_rad_s=4.0,
                                           q0=[0.2, 1.0, -0.5])
    controller = nac()
    run = run_tracking(ARM, controller, reference, 8.0, q0=reference(0.0).q + 0.2, qdot0=np.zeros(3))
    r_norm, z_norm, t = run.filtered_error_norm, run.weight_norm, run.diagnostics_t_s
    assert np.all(np.isfinite(r_norm)) and np.all(np.isfinite(z_norm))
    assert r_norm[t >= 4.0].max() < 0.5 < r_norm[0]
    assert z_norm.max() < 200.0
    assert z_norm[t >= 6.0].max() < 1.2 * z_norm[(t >= 4.0) & (t < 6.0)].max()  # not drifting up
    assert run.diagnostics.weight_projections == 0 and not run.diagnostics.fallback
    assert run.rms_rad(6.0) < 0.02
