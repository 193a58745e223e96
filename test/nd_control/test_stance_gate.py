"""The stance gate (nd_control.stance_gate): a leg's NAC network fades out, output and learning, while its
foot is on the ground, and comes back in the swing; the other networks are untouched; the fused kernels
and the numpy reference agree with the gate on."""

import numpy as np
import pytest

from nd_control.controller import ControlError
from nd_control.nac import NacGains, NetworkGroupError, NeuroAdaptiveController
from nd_control.network_table import ATLAS_NETWORKS, numbered_networks
from nd_control.stance_gate import StanceGate

GATED = {"left_leg": "l_foot", "right_leg": "r_foot"}


def test_the_weight_ramps_to_the_contact_and_back():
    gate = StanceGate(GATED, ramp_s=0.1)
    assert gate.network_share("left_leg") == 1.0  # before any contact: swinging
    for k in range(51):  # 50 ms on the ground
        gate.update_contacts(k * 1e-3, {"l_foot": True, "r_foot": False})
    assert gate.network_share("left_leg") == pytest.approx(0.5)
    assert gate.network_share("right_leg") == 1.0
    assert gate.network_share("body") == 1.0  # not gated
    for k in range(51, 200):
        gate.update_contacts(k * 1e-3, {"l_foot": True, "r_foot": False})
    assert gate.network_share("left_leg") == 0.0
    for k in range(200, 230):  # lifted for 30 ms
        gate.update_contacts(k * 1e-3, {"l_foot": False, "r_foot": False})
    assert gate.network_share("left_leg") == pytest.approx(0.3)


def test_a_bad_gate_is_refused():
    with pytest.raises(ControlError):
        StanceGate(GATED, ramp_s=-0.1)
    with pytest.raises(ControlError):
        StanceGate({}, ramp_s=0.1)
    with pytest.raises(NetworkGroupError) as error:
        controller("numpy", StanceGate({"tail": "l_foot"}, 0.1))
    assert error.value.group == "tail" and error.value.field == "stance_contact"


def controller(kernel: str, gate: StanceGate | None, integrator: str = "euler") -> NeuroAdaptiveController:
    names, groups = numbered_networks(ATLAS_NETWORKS)
    n = len(names)
    gains = NacGains(kv=np.linspace(5.0, 50.0, n), lam=np.linspace(5.0, 20.0, n), kz=0.01, zb=10.0, f=200.0, g=50.0,
                     kappa=0.3)
    return NeuroAdaptiveController(names, np.full(n, 1e4), groups, gains, integrator=integrator, kernel=kernel,
                                   stance_gate=gate)


def drive(nac: NeuroAdaptiveController, ticks: int, contacts: dict[str, bool], start: int = 0, seed: int = 3):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(start, start + ticks):
        nac.update_contacts(k * 1e-3, contacts)
        out.append(nac.compute(k * 1e-3, *rng.normal(scale=0.1, size=(5, nac.n_joints))))
    return np.array(out)


@pytest.mark.parametrize("integrator", ["euler", "heun"])
@pytest.mark.parametrize("kernel", ["numpy", "fused"])
def test_a_grounded_leg_is_pd_and_keeps_its_weights_while_the_others_learn(kernel, integrator):
    nac = controller(kernel, StanceGate(GATED, ramp_s=0.0), integrator)
    drive(nac, 200, {"l_foot": False, "r_foot": False})  # both legs swing: every network learns
    left = next(net for net in nac.networks if net.group.name == "left_leg")
    right = next(net for net in nac.networks if net.group.name == "right_leg")
    assert np.abs(left.w_hat).max() > 0
    w_right = right.w_hat.copy()
    rng = np.random.default_rng(11)
    for k in range(200, 300):  # the left foot down: its network neither acts nor learns
        nac.update_contacts(k * 1e-3, {"l_foot": True, "r_foot": False})
        signals = rng.normal(scale=0.1, size=(5, nac.n_joints))
        tau = nac.compute(k * 1e-3, *signals)
        i = left.index
        q, qdot, q_d, qdot_d = signals[0][i], signals[1][i], signals[2][i], signals[3][i]
        r = (qdot_d - qdot) + nac.gains.lam[i] * (q_d - q)
        pd_part = (nac.gains.kv[i] + nac.gains.kz * (left.z_norm() + nac.gains.zb)) * r  # K_v r - v
        np.testing.assert_allclose(tau[i], pd_part, rtol=1e-12, atol=1e-12)
        if k == 200:  # the first grounded call applies the derivative stored in the swing, then nothing
            w_grounded = left.w_hat.copy()
    np.testing.assert_array_equal(left.w_hat, w_grounded)
    assert np.abs(right.w_hat - w_right).max() > 0  # the swinging leg went on learning


@pytest.mark.parametrize("integrator", ["euler", "heun"])
def test_the_fused_kernels_match_the_numpy_reference_through_touchdowns(integrator):
    reference, fused = (controller(kernel, StanceGate(GATED, ramp_s=0.02), integrator) for kernel in ("numpy", "fused"))
    phases = [{"l_foot": False, "r_foot": True}, {"l_foot": True, "r_foot": True}, {"l_foot": True, "r_foot": False}]
    start = 0
    for seed, contacts in enumerate(phases * 3):
        a = drive(reference, 40, contacts, start, seed)
        b = drive(fused, 40, contacts, start, seed)
        start += 40
        assert np.abs(a - b).max() < 1e-10 * max(1.0, float(np.abs(a).max()))


def test_without_a_gate_the_contacts_change_nothing():
    a, b = controller("fused", None), controller("fused", None)
    assert not a.uses_contacts
    np.testing.assert_array_equal(drive(a, 100, {"l_foot": True, "r_foot": True}),
                                  drive(b, 100, {"l_foot": False, "r_foot": False}))
