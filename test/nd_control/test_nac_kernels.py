"""The fused NAC kernels (nd_control.nac_kernels) against the numpy reference (nac.kernel numpy):
the same torques and weights to ~1e-12 over a few thousand random ticks, with both integrators,
one network and Atlas's five, and through the guards (projection, reset, non-finite fallback)."""

import numpy as np
import pytest

from nd_control.nac import NacGains, NeuroAdaptiveController
from nd_control.network_table import ARM_NETWORKS, ATLAS_NETWORKS, numbered_networks


def controller(networks, kernel: str, integrator: str, f: float = 200.0, **kwargs) -> NeuroAdaptiveController:
    names, groups = numbered_networks(networks)
    n = len(names)
    gains = NacGains(kv=np.linspace(5.0, 50.0, n), lam=np.linspace(5.0, 20.0, n), kz=0.01, zb=10.0, f=f, g=50.0,
                     kappa=0.3)
    return NeuroAdaptiveController(names, np.full(n, 1e4), groups, gains, integrator=integrator, kernel=kernel,
                                   **kwargs)


def run_both(networks, integrator, ticks, scale=0.1, **kwargs):
    reference = controller(networks, "numpy", integrator, **kwargs)
    fused = controller(networks, "fused", integrator, **kwargs)
    rng = np.random.default_rng(7)
    worst = 0.0
    for k in range(ticks):
        signals = rng.normal(scale=scale, size=(5, reference.n_joints))
        expected = reference.compute(k * 1e-3, *signals)
        got = fused.compute(k * 1e-3, *signals)
        worst = max(worst, float(np.max(np.abs(expected - got)) / max(1.0, float(np.max(np.abs(expected))))))
    return reference, fused, worst


@pytest.mark.parametrize("integrator", ["euler", "heun"])
@pytest.mark.parametrize("networks", [ARM_NETWORKS, ATLAS_NETWORKS], ids=["arm", "atlas"])
def test_fused_kernels_match_the_numpy_reference(networks, integrator):
    reference, fused, worst = run_both(networks, integrator, 2000)
    assert worst < 1e-12
    for a, b in zip(reference.networks, fused.networks, strict=True):
        scale = max(1.0, float(np.abs(a.w_hat).max()), float(np.abs(a.v_hat).max()))
        assert np.abs(a.w_hat - b.w_hat).max() < 1e-12 * scale
        assert np.abs(a.v_hat - b.v_hat).max() < 1e-12 * scale
    assert reference.diagnostics().as_dict() == pytest.approx(fused.diagnostics().as_dict(), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("guard", ["project", "reset"])
def test_fused_kernels_take_the_same_guards(guard):
    reference, fused, worst = run_both(ARM_NETWORKS, "euler", 300, scale=3.0, f=5e4, weight_bound=5.0, weight_guard=guard)
    counts = ("weight_projections", "weight_resets", "fallback")
    assert {c: getattr(reference.diagnostics(), c) for c in counts} == {c: getattr(fused.diagnostics(), c) for c in counts}
    assert reference.weight_projections + reference.weight_resets > 0  # the guard did act
    assert worst < 1e-9


def test_fused_non_finite_weights_fall_back_to_pd():
    fused = controller(ARM_NETWORKS, "fused", "euler")
    signals = np.full((5, 3), 0.1)
    fused.compute(0.0, *signals)
    fused.networks[0].w_hat[2, 1] = np.nan
    r = (signals[3] - signals[1]) + fused.gains.lam * (signals[2] - signals[0])
    assert np.allclose(fused.compute(0.001, *signals), fused.gains.kv * r)
    assert fused.diagnostics().fallback is True
