"""Controller interface, torque limits, PD, computed torque and the neuro-adaptive guards."""

import logging

import numpy as np
import pytest

from nd_control.arm_model import three_link_arm
from nd_control.computed_torque import ComputedTorqueController
from nd_control.controller import ControlError, JointOrderedModel, TorqueLimiter, urdf_torque_limits
from nd_control.nac import NacGains, NetworkGroup, NeuroAdaptiveController, hidden_layer, network_input, tuning_laws
from nd_control.pd import PDController
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF
NAMES = ("joint1", "joint2", "joint3")
LIMITS = np.array([400.0, 250.0, 120.0])
STATE = dict(q=np.array([0.1, 1.9, -2.0]), qdot=np.array([0.5, -0.3, 0.2]),
             q_d=np.array([0.12, 1.85, -1.97]), qdot_d=np.array([0.4, -0.2, 0.25]), qddot_d=np.array([2.0, -3.0, 5.0]))


def nac(integrator="euler", weight_bound=1e3, weight_guard="project", f=200.0, groups=None, **kwargs):
    gains = NacGains(kv=np.array([50.0]), lam=np.array([5.0]), kz=0.01, zb=10.0, f=f, g=50.0, kappa=0.01)
    groups = groups or [NetworkGroup("arm", NAMES, 10)]
    return NeuroAdaptiveController(NAMES, LIMITS, groups, gains, integrator=integrator, weight_bound=weight_bound,
                                   weight_guard=weight_guard, **kwargs)


def call(controller, t, **override):
    s = {**STATE, **override}
    return controller.compute(t, s["q"], s["qdot"], s["q_d"], s["qdot_d"], s["qddot_d"])


def filtered_error(lam=5.0):
    return (STATE["qdot_d"] - STATE["qdot"]) + lam * (STATE["q_d"] - STATE["q"])


def test_limiter_clamps_counts_and_zeroes_non_finite():
    limiter = TorqueLimiter(np.array([10.0, 5.0]))
    assert np.array_equal(limiter.clamp(np.array([3.0, -4.0])), [3.0, -4.0])
    assert np.array_equal(limiter.clamp(np.array([30.0, -6.0])), [10.0, -5.0])
    assert np.array_equal(limiter.clamp(np.array([np.nan, np.inf])), [0.0, 0.0])
    assert (limiter.saturations, limiter.saturated_calls, limiter.non_finite) == (2, 1, 2)
    assert limiter.peak_abs_n_m == 10.0
    with pytest.raises(ControlError):
        TorqueLimiter(np.array([1.0, 0.0]))


def test_urdf_limits_in_the_controller_joint_order():
    model = RobotModel(URDF)
    limits = urdf_torque_limits(model.effort_limit, model.joint_names, ("joint3", "joint1"), scale=0.5)
    assert np.array_equal(limits, [60.0, 200.0])
    assert np.array_equal(urdf_torque_limits(np.array([0.0, np.inf]), ("a", "b"), ("a", "b"), fallback_n_m=7.0),
                          [7.0, 7.0])
    with pytest.raises(ControlError, match="not in the robot model"):
        urdf_torque_limits(model.effort_limit, model.joint_names, ("joint4",))


def test_wrong_lengths_raise_and_non_finite_inputs_give_zero_effort():
    controller = nac()
    with pytest.raises(ControlError, match="q has the wrong length"):
        controller.compute(0.0, np.zeros(2), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    call(controller, 0.0)
    call(controller, 0.001)
    w_before = controller.networks[0].w_hat.copy()
    tau = call(controller, 0.002, q=np.array([np.nan, 0.0, 0.0]))
    assert np.array_equal(tau, np.zeros(3))
    assert controller.diagnostics().invalid_inputs == 1
    assert np.array_equal(controller.networks[0].w_hat, w_before)  # the bad sample did not train the network


def test_pd_with_filtered_error_gains_is_kv_r():
    pd = PDController.from_filtered_error_gains(NAMES, LIMITS, kv=50.0, lam=5.0)
    assert np.allclose(call(pd, 0.0), 50.0 * filtered_error())
    gravity = PDController(NAMES, LIMITS, kp=0.0, kd=1e-9, gravity_model=three_link_arm())
    assert np.allclose(call(gravity, 0.0, qdot=STATE["qdot_d"]), three_link_arm().gravity_torques(STATE["q"]))


def test_diagnostics_are_typed_records_and_a_law_without_weights_says_none():
    pd = PDController.from_filtered_error_gains(NAMES, LIMITS, kv=50.0, lam=5.0)
    call(pd, 0.0)
    diagnostics = pd.diagnostics()
    assert diagnostics.filtered_error_norm == pytest.approx(np.linalg.norm(filtered_error()))
    assert diagnostics.weight_norm is None and diagnostics.fallback is None  # a PD law has no networks
    with pytest.raises(AttributeError):
        diagnostics.saturations = 3  # frozen
    # the statistics file keeps its keys and values: no weights read as 0
    assert pd.diagnostics().as_dict()["weight_norm"] == 0.0 and pd.diagnostics().as_dict()["fallback"] == 0.0
    adaptive = nac(groups=[NetworkGroup("a", NAMES[:2], 5), NetworkGroup("b", NAMES[2:], 5)])
    call(adaptive, 0.0)
    flat = adaptive.diagnostics().as_dict()
    assert list(flat) == ["error_norm", "filtered_error_norm", "saturations", "saturated_calls", "non_finite_efforts",
                          "invalid_inputs", "peak_abs_effort_n_m", "weight_norm", "fallback", "weight_projections",
                          "weight_resets", "fallback_networks", "step_clips", "time_regressions", "weight_norm.a",
                          "weight_norm.b"]
    assert flat["weight_norm"] == pytest.approx(np.hypot(flat["weight_norm.a"], flat["weight_norm.b"]))


def test_computed_torque_with_the_exact_model_imposes_the_error_dynamics():
    arm = three_link_arm()
    ct = ComputedTorqueController(NAMES, np.full(3, 1e4), arm, kp=100.0, kd=20.0)
    tau = call(ct, 0.0)
    qddot = arm.forward_dynamics(STATE["q"], STATE["qdot"], tau)
    e, edot = STATE["q_d"] - STATE["q"], STATE["qdot_d"] - STATE["qdot"]
    assert np.allclose(qddot, STATE["qddot_d"] + 20.0 * edot + 100.0 * e)  # e'' + K_d e' + K_p e = 0


def test_computed_torque_with_torque_feedback_is_pd_plus_the_models_feedforward():
    arm = three_link_arm()
    kp, kd = np.array([300.0, 200.0, 100.0]), np.array([30.0, 20.0, 10.0])
    ct = ComputedTorqueController(NAMES, np.full(3, 1e4), arm, kp=100.0, kd=20.0, torque_gains=(kp, kd))
    tau = call(ct, 0.0)
    e, edot = STATE["q_d"] - STATE["q"], STATE["qdot_d"] - STATE["qdot"]
    feedforward = arm.mass_matrix(STATE["q"]) @ STATE["qddot_d"] + arm.bias_forces(STATE["q"], STATE["qdot"])
    assert np.allclose(tau, feedforward + kp * e + kd * edot)
    # the motion it gives: M q'' = M q_d'' + K_p e + K_d e' (the PD's stiffness, not scaled by M)
    qddot = arm.forward_dynamics(STATE["q"], STATE["qdot"], tau)
    assert np.allclose(arm.mass_matrix(STATE["q"]) @ (qddot - STATE["qddot_d"]), kp * e + kd * edot)
    with pytest.raises(ControlError, match="torque feedback"):
        ComputedTorqueController(NAMES, np.full(3, 1e4), arm, kp=100.0, kd=20.0, torque_gains=(kp, np.zeros(3)))


def test_joint_order_adapter_permutes_the_pinocchio_model():
    model = RobotModel(URDF)
    order = ("joint3", "joint1", "joint2")
    perm = [2, 0, 1]
    ct_model = ComputedTorqueController(NAMES, LIMITS, JointOrderedModel(model, model.joint_names, NAMES), 100.0, 20.0)
    ct_perm = ComputedTorqueController(order, LIMITS[perm], JointOrderedModel(model, model.joint_names, order),
                                       100.0, 20.0)
    tau = call(ct_model, 0.0)
    tau_perm = call(ct_perm, 0.0, **{k: v[perm] for k, v in STATE.items()})
    assert np.allclose(tau_perm, tau[perm])
    with pytest.raises(ControlError, match="not in the dynamics model"):
        JointOrderedModel(model, model.joint_names, ("joint9",))


def test_nac_starts_as_pd_plus_robust_term_with_zero_output_weights():
    controller = nac()
    r = filtered_error()
    z0 = np.linalg.norm(controller.networks[0].v_hat)
    assert np.allclose(call(controller, 0.0), (50.0 + 0.01 * (z0 + 10.0)) * r)
    assert controller.diagnostics().weight_norm == pytest.approx(z0)


def test_euler_step_uses_the_derivative_of_the_previous_sample():
    controller = nac("euler")
    net = controller.networks[0]
    w0, v0 = net.w_hat.copy(), net.v_hat.copy()
    call(controller, 0.0)
    e, edot = STATE["q_d"] - STATE["q"], STATE["qdot_d"] - STATE["qdot"]
    x = network_input(e, edot, STATE["q_d"], STATE["qdot_d"], STATE["qddot_d"])
    sigma, slope = hidden_layer(v0, x)
    w_dot, v_dot = tuning_laws(w0, v0, x, filtered_error(), sigma, slope, 200.0, 50.0, 0.01)
    call(controller, 0.002, q=STATE["q"] + 0.01)  # new signals do not enter this step
    assert np.allclose(net.w_hat, w0 + 0.002 * w_dot)
    assert np.allclose(net.v_hat, v0 + 0.002 * v_dot)


def weights_after(controller, dt, duration):
    for k in range(round(duration / dt) + 1):
        call(controller, k * dt)
    return controller.networks[0].w_hat.copy()


def test_heun_is_second_order_and_euler_first_order():
    """Signals held fixed, the weight ODE integrated over 0.2 s; reference: Heun at a 20x finer step."""
    exact = weights_after(nac("heun"), 5e-4, 0.2)
    errors = {(name, dt): np.abs(weights_after(nac(name), dt, 0.2) - exact).max()
              for name in ("euler", "heun") for dt in (1e-2, 5e-3)}
    assert errors["euler", 1e-2] / errors["euler", 5e-3] == pytest.approx(2.0, rel=0.25)
    assert errors["heun", 1e-2] / errors["heun", 5e-3] == pytest.approx(4.0, rel=0.25)
    assert errors["heun", 5e-3] < 0.1 * errors["euler", 5e-3]


def test_non_finite_weights_fall_back_to_pd_and_log(caplog):
    controller = nac()
    call(controller, 0.0)
    controller.networks[0].w_hat[3, 1] = np.nan
    with caplog.at_level(logging.ERROR, logger="nd_control.nac"):
        tau = call(controller, 0.001)
    assert np.allclose(tau, 50.0 * filtered_error())
    assert controller.diagnostics().fallback is True
    assert controller.diagnostics().weight_norm == 0.0
    assert any("fall back to PD" in record.message for record in caplog.records)
    assert np.allclose(call(controller, 0.002), 50.0 * filtered_error())  # latched
    controller.reset()
    assert controller.diagnostics().fallback is False
    assert np.all(np.isfinite(controller.networks[0].w_hat))


def test_diverging_weights_never_reach_the_output():
    """A learning rate that makes explicit Euler explode: the weights overflow, the output stays
    finite and within the limits (fallback to PD), nothing unbounded leaves."""
    controller = nac(f=1e9, weight_bound=1e308)
    taus = []
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(400):
            taus.append(call(controller, k * 0.01, q=STATE["q"] + 0.05 * np.sin(k)))
    taus = np.array(taus)
    assert np.all(np.isfinite(taus)) and np.all(np.abs(taus) <= LIMITS)
    assert controller.diagnostics().fallback is True


def test_weight_bound_projection_and_reset_are_counted():
    projected = nac(weight_bound=3.0)
    for k in range(50):
        call(projected, k * 0.001)
        assert projected.networks[0].z_norm() <= 3.0 + 1e-9
    assert projected.diagnostics().weight_projections > 0
    reset = nac(weight_bound=3.0, weight_guard="reset")
    for k in range(50):
        call(reset, k * 0.001)
    assert reset.diagnostics().weight_resets > 0 and reset.diagnostics().weight_projections == 0


def test_step_clips_and_time_regressions_are_counted():
    controller = nac(max_step_s=0.01)
    for t in (0.0, 0.001, 0.5, 0.3):
        call(controller, t)
    diagnostics = controller.diagnostics()
    assert diagnostics.step_clips == 1 and diagnostics.time_regressions == 1


def test_networks_are_independent_per_group():
    groups = [NetworkGroup("shoulder", ("joint1", "joint2"), 8), NetworkGroup("wrist", ("joint3",), 4)]
    controller = nac(groups=groups)
    assert [net.v_hat.shape for net in controller.networks] == [(11, 8), (6, 4)]
    assert [net.w_hat.shape for net in controller.networks] == [(9, 2), (5, 1)]
    for k in range(20):
        call(controller, k * 0.001)
    other = nac(groups=groups)
    for k in range(20):
        call(other, k * 0.001, q_d=STATE["q_d"] + np.array([0.0, 0.0, 0.1]))  # only the wrist's signals differ
    assert np.array_equal(controller.networks[0].w_hat, other.networks[0].w_hat)
    assert not np.allclose(controller.networks[1].w_hat, other.networks[1].w_hat)


def test_each_network_can_have_its_own_learning_rates():
    """W' = F sigma r^T - ... is linear in F at the first step (W = 0): a network with f = 20 moves its
    output weights a tenth as far as one with the controller's f = 200, the other network unchanged."""
    shared = nac(groups=[NetworkGroup("shoulder", ("joint1", "joint2"), 8), NetworkGroup("wrist", ("joint3",), 4)])
    slow = nac(groups=[NetworkGroup("shoulder", ("joint1", "joint2"), 8), NetworkGroup("wrist", ("joint3",), 4, f=20.0)])
    for controller in (shared, slow):
        call(controller, 0.0)
        call(controller, 0.001)
    assert np.array_equal(shared.networks[0].w_hat, slow.networks[0].w_hat)
    assert np.allclose(slow.networks[1].w_hat, 0.1 * shared.networks[1].w_hat)
    with pytest.raises(ControlError, match="learning rates"):
        nac(groups=[NetworkGroup("arm", NAMES, 5, g=0.0)])


def test_a_model_prior_is_added_to_the_law_and_gets_the_contacts():
    class Prior:
        def __init__(self):
            self.contacts = None

        def gravity_torques(self, q):
            return np.array([10.0, -20.0, 5.0]) + q

        def update_contacts(self, t_s, in_contact):
            self.contacts = (t_s, in_contact)

    prior = Prior()
    with_prior, without = nac(prior=prior), nac()
    assert with_prior.uses_contacts and not without.uses_contacts
    assert np.allclose(call(with_prior, 0.0) - call(without, 0.0), prior.gravity_torques(STATE["q"]))
    with_prior.update_contacts(0.5, {"l_foot": True})
    assert prior.contacts == (0.5, {"l_foot": True})


@pytest.mark.parametrize("groups, match", [
    ([NetworkGroup("a", ("joint1", "joint2"), 5), NetworkGroup("b", ("joint2", "joint3"), 5)], "two networks"),
    ([NetworkGroup("a", ("joint1", "joint2"), 5)], "no network"),
    ([NetworkGroup("a", ("joint1", "joint2", "joint3", "joint4"), 5)], "not a controlled joint"),
    ([NetworkGroup("a", NAMES, 0)], "hidden neuron"),
])
def test_bad_groups_are_rejected(groups, match):
    with pytest.raises(ControlError, match=match):
        nac(groups=groups)
