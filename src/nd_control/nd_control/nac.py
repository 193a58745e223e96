"""Neuro-adaptive control (thesis ch. 7; Lewis, Yesildirek & Liu 1996): a two-layer network learns
the robot's nonlinear dynamics f(x) online, without a model.

    e = q_d - q,  r = e' + Lambda e                                        eq. 7.2-7.3
    x = [1, e, e', q_d, q_d', q_d'']          (1 + 5N; eq. 7.5 plus the bias input)
    sigma_hat = [1, s(V^T x)]                 (L sigmoids plus the hidden bias unit; eq. 7.10)
    tau = W^T sigma_hat + K_v r - v,  v = -K_z (||Z||_F + Z_b) r            eq. 7.11-7.12
    W' = F sigma_hat r^T - F sigma_hat' V^T x r^T - kappa F ||r|| W          eq. 7.25
    V' = G x (sigma_hat'^T W r)^T - kappa G ||r|| V                          eq. 7.26

Shapes for one network of N joints and L hidden neurons: x (1+5N), V (1+5N) x L, W (L+1) x N,
sigma_hat' = d sigma_hat / d(V^T x), (L+1) x L, whose first row (the bias unit) is zero
(DESIGN 7). Z = diag(W, V), ||Z||_F^2 = ||W||_F^2 + ||V||_F^2. F = f I and G = g I (scalars).

Sign of the robustifying term: with tau = ... - v and v = -K_z(||Z|| + Z_b) r, tau gets
+K_z(||Z|| + Z_b) r: extra damping on r in the closed loop M r' = -(V_m + K_v) r + ... + v
(eq. 7.13). The thesis prints eq. 7.25 with "V x" and eq. 7.26 with "sigma^T"; the forms above
(V^T x, sigma'^T) are the ones its Lyapunov proof (eq. 7.27) needs.

Integrator: the weights are integrated at the control rate, dt = t_k - t_{k-1} from the stamps.
``euler`` (default) is explicit Euler: the derivative evaluated at call k-1 (weights and signals
of k-1) advances the weights to t_k before the output of call k. ``heun`` (RK2) averages it with
the derivative at the predicted weights and the signals of call k.

Guards: torque limits (base class); a per-network bound ||Z||_F <= weight_bound, enforced by
projection onto the ball (scale W and V) or by a reset to the initial weights, counted; if the
weights or the network output go non-finite the network's joints fall back to PD (tau = K_v r),
an error is logged and ``fallback`` = 1 in the diagnostics until :meth:`reset`.

Walking (optional, ``stance_gate``): a leg's network is faded out, W^T sigma and (W', V') scaled by
1 - w_foot, while its foot is on the ground (nd_control.stance_gate); K_v r - v stays.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nd_control.controller import ControlError, Controller, ControllerDiagnostics, GravityModel, InverseDynamicsModel, per_joint
from nd_control.stance_gate import StanceGate

LOG = logging.getLogger("nd_control.nac")

INTEGRATORS = ("euler", "heun")
WEIGHT_GUARDS = ("project", "reset")
#: fused: the numba kernels of ``nd_control.nac_kernels`` (two calls per network and tick); numpy: the
#: functions of this module (the reference the kernels are tested against).
KERNELS = ("fused", "numpy")


def sigmoid(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """1 / (1 + exp(-z)), as tanh (no overflow)."""
    return 0.5 * (1.0 + np.tanh(0.5 * z))


def network_input(e: NDArray[np.float64], edot: NDArray[np.float64], q_d: NDArray[np.float64], qdot_d: NDArray[np.float64],
                  qddot_d: NDArray[np.float64]) -> NDArray[np.float64]:
    """x = [1, e, e', q_d, q_d', q_d'']  (eq. 7.5 plus the bias input)."""
    return np.concatenate(([1.0], e, edot, q_d, qdot_d, qddot_d))


def hidden_layer(v_hat: NDArray[np.float64], x: NDArray[np.float64]) -> tuple[NDArray[np.float64], np.ndarray]:
    """sigma_hat = [1, s(V^T x)] (L+1) and the diagonal s (1 - s) (L) of sigma_hat' below its zero row."""
    s = sigmoid(v_hat.T @ x)
    return np.concatenate(([1.0], s)), s * (1.0 - s)


def sigma_prime_matrix(slope: NDArray[np.float64]) -> NDArray[np.float64]:
    """sigma_hat' = d sigma_hat / d(V^T x), (L+1) x L: zero row for the bias unit, then diag(slope) (eq. 7.17)."""
    return np.vstack([np.zeros(len(slope)), np.diag(slope)])


def robustifying_term(z_norm: float, r: NDArray[np.float64], kz: float, zb: float) -> NDArray[np.float64]:
    """v = -K_z (||Z_hat||_F + Z_b) r  (eq. 7.12)."""
    return -kz * (z_norm + zb) * r


def control_law(f_hat: NDArray[np.float64], r: NDArray[np.float64], kv: NDArray[np.float64],
                v: NDArray[np.float64]) -> NDArray[np.float64]:
    """tau = W^T sigma(V^T x) + K_v r - v  (eq. 7.11)."""
    return f_hat + kv * r - v


def tuning_laws(w_hat: NDArray[np.float64], v_hat: NDArray[np.float64], x: NDArray[np.float64], r: NDArray[np.float64],
                sigma: NDArray[np.float64],
                slope: NDArray[np.float64], f: float, g: float, kappa: float) -> tuple[NDArray[np.float64], np.ndarray]:
    """(W_hat', V_hat') of eq. 7.25-7.26, with sigma_hat' = sigma_prime_matrix(slope) applied without
    building it: sigma_hat' V^T x = [0, slope o V^T x], sigma_hat'^T W r = slope o (W r)[1:]."""
    r_norm = float(np.sqrt(r @ r))
    linearised = sigma.copy()  # sigma_hat - sigma_hat' V_hat^T x
    linearised[1:] -= slope * (v_hat.T @ x)
    w_dot = f * (np.outer(linearised, r) - kappa * r_norm * w_hat)  # eq. 7.25
    back = slope * (w_hat[1:] @ r)  # sigma_hat'^T W_hat r
    v_dot = g * (np.outer(x, back) - kappa * r_norm * v_hat)  # eq. 7.26
    return w_dot, v_dot


@dataclass(frozen=True)
class NetworkGroup:
    """One network: a name (a limb), its joints, its hidden-layer size L, and optionally its own
    learning rates F = f I, G = g I (None: the controller's)."""

    name: str
    joints: tuple[str, ...]
    hidden: int
    f: float | None = None
    g: float | None = None


@dataclass(frozen=True)
class NacGains:
    """Design parameters shared by the networks (K_v, Lambda per joint of the whole controller)."""

    kv: NDArray[np.float64]  # N m s/rad
    lam: NDArray[np.float64]  # 1/s
    kz: float
    zb: float
    f: float
    g: float
    kappa: float


class NetworkGroupError(ControlError):
    """The networks do not fit the joints; ``group`` and ``field`` name the offending entry (``group``
    None: the set as a whole)."""

    def __init__(self, message: str, group: str | None, field: str, **context: object) -> None:
        super().__init__(message, **context)
        self.group = group
        self.field = field


class _Network:
    """Weights and integrator state of one limb's network."""

    def __init__(self, group: NetworkGroup, index: NDArray[np.intp], v_initial: NDArray[np.float64], f: float, g: float) -> None:
        self.group = group
        self.index = index
        self.v_initial = v_initial
        self.f, self.g = float(f), float(g)  # this network's learning rates (eq. 7.25-7.26)
        n_inputs, hidden = v_initial.shape
        # the fused kernels' buffers: the network input, W', V', the network's torques, work arrays
        self.x = np.empty(n_inputs)
        self.w_dot, self.v_dot = np.zeros((hidden + 1, len(index))), np.zeros_like(v_initial)
        self.tau = np.empty(len(index))
        self.scratch: tuple[NDArray[np.float64], ...] | None = None
        self.reset()

    def reset(self) -> None:
        self.w_hat = np.zeros((self.group.hidden + 1, len(self.index)))
        self.v_hat = self.v_initial.copy()
        self.derivative: tuple[NDArray[np.float64], np.ndarray] | None = None  # (W', V') at the last call
        self.failed = False

    def z_norm(self) -> float:
        """||Z_hat||_F = sqrt(||W_hat||_F^2 + ||V_hat||_F^2); inf or nan if any weight is."""
        w, v = self.w_hat.ravel(), self.v_hat.ravel()
        return math.sqrt(w @ w + v @ v)


@dataclass(frozen=True, slots=True)
class NacDiagnostics(ControllerDiagnostics):
    """The controller's diagnostics plus the networks': the weight guard's projections and resets, the
    networks that failed (``fallback``: any), clipped and backward steps, ||Z_hat||_F per network."""

    weight_projections: int = 0
    weight_resets: int = 0
    fallback_networks: int = 0
    step_clips: int = 0
    time_regressions: int = 0
    network_weight_norms: tuple[tuple[str, float], ...] = ()  # (group name, ||Z_hat||_F; 0 once failed)

    def as_dict(self) -> dict[str, float]:
        values = super(NacDiagnostics, self).as_dict()
        values.update({"weight_projections": float(self.weight_projections), "weight_resets": float(self.weight_resets),
                       "fallback_networks": float(self.fallback_networks), "step_clips": float(self.step_clips),
                       "time_regressions": float(self.time_regressions)})
        values.update((f"weight_norm.{name}", norm) for name, norm in self.network_weight_norms)
        return values


def _no_prior(q: NDArray[np.float64], qdot: NDArray[np.float64], qddot_d: NDArray[np.float64]) -> float:
    """The thesis's model-free law: no model term."""
    return 0.0


class NeuroAdaptiveController(Controller):
    """One two-layer network per joint group (limb); every joint in exactly one group."""

    def __init__(self, joint_names: Sequence[str], torque_limits_n_m: NDArray[np.float64], groups: Sequence[NetworkGroup],
                 gains: NacGains, *, integrator: str, seed: int = 0, v_init_scale: float = 0.1,
                 max_step_s: float = 0.01, weight_bound: float = 1e3, weight_guard: str = "project",
                 prior: GravityModel | InverseDynamicsModel | None = None, kernel: str = "fused",
                 stance_gate: StanceGate | None = None) -> None:
        """``prior``: an optional model term added to the control law (``gravity_torques(q)``, and
        ``update_contacts`` for a contact-aware one; an inverse dynamics, ``torques(q, q', a)``, is added
        as the feedforward ID(q, q', q_d'')); None is the thesis's model-free controller.
        ``kernel``: one of KERNELS. ``stance_gate``: fades the named networks' output and learning out
        while their foot is on the ground (nd_control.stance_gate); None: every network always on."""
        super().__init__(joint_names, torque_limits_n_m)
        if integrator not in INTEGRATORS:
            raise ControlError("unknown integrator", integrator=integrator, known=INTEGRATORS)
        if weight_guard not in WEIGHT_GUARDS:
            raise ControlError("unknown weight guard", weight_guard=weight_guard, known=WEIGHT_GUARDS)
        if kernel not in KERNELS:
            raise ControlError("unknown NAC kernel", kernel=kernel, known=KERNELS)
        if not (max_step_s > 0 and weight_bound > 0 and v_init_scale >= 0):
            raise ControlError("max_step_s and weight_bound must be > 0, v_init_scale >= 0",
                               max_step_s=max_step_s, weight_bound=weight_bound, v_init_scale=v_init_scale)
        n = self.n_joints
        self.gains = NacGains(kv=per_joint(gains.kv, n, "kv"), lam=per_joint(gains.lam, n, "lambda"), kz=float(gains.kz),
                              zb=float(gains.zb), f=float(gains.f), g=float(gains.g), kappa=float(gains.kappa))
        if np.any(self.gains.kv <= 0) or np.any(self.gains.lam <= 0):
            raise ControlError("kv and lambda must be positive", kv=self.gains.kv.tolist(), lam=self.gains.lam.tolist())
        self.integrator = integrator
        self.max_step_s = max_step_s
        self.weight_bound = weight_bound
        self.weight_guard = weight_guard
        self.networks = self._build_networks(groups, np.random.default_rng(seed), v_init_scale)
        self.kernel = kernel
        if kernel == "fused":
            from nd_control import nac_kernels  # numba: compiled once, then loaded from its on-disk cache

            nac_kernels.warm_up()
            self._kernels = nac_kernels
            for net in self.networks:
                n_inputs, hidden = net.v_initial.shape
                net.scratch = nac_kernels.scratch_buffers(n_inputs, hidden, len(net.index))
        self.prior = prior
        # the model term, chosen once (a Protocol check per tick is slow): none, g(q) or ID(q, q', q_d'')
        self._prior_torques: Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
                                      NDArray[np.float64] | float] = _no_prior
        if isinstance(prior, InverseDynamicsModel):
            self._prior_torques = prior.torques
        elif prior is not None:
            gravity = prior
            self._prior_torques = lambda q, qdot, qddot_d: gravity.gravity_torques(q)
        self.follow_gravity_contacts(prior)
        if stance_gate is not None:
            known = [net.group.name for net in self.networks]
            unknown = [name for name in stance_gate.contact_of_network if name not in known]
            if unknown:
                raise NetworkGroupError("the stance gate names a network that does not exist", unknown[0],
                                        "stance_contact", known=known)
        self.stance_gate = stance_gate
        self._reset_state()

    @property
    def uses_contacts(self) -> bool:
        return self.stance_gate is not None or super().uses_contacts

    def update_contacts(self, t_s: float, in_contact: dict[str, bool],
                        normal_force_n: Mapping[str, float] | None = None) -> None:
        super().update_contacts(t_s, in_contact, normal_force_n)
        if self.stance_gate is not None:
            self.stance_gate.update_contacts(t_s, in_contact)

    def _share(self, net: _Network) -> float:
        """How much of ``net``'s output and learning applies now (the stance gate; 1 without one)."""
        return 1.0 if self.stance_gate is None else self.stance_gate.network_share(net.group.name)

    def _build_networks(self, groups: Sequence[NetworkGroup], rng: np.random.Generator,
                        v_init_scale: float) -> list[_Network]:
        owner: dict[str, str] = {}
        networks = []
        for group in groups:
            if group.hidden < 1 or not group.joints:
                raise NetworkGroupError("a network needs joints and at least one hidden neuron", group.name,
                                        "joints" if not group.joints else "hidden")
            for joint in group.joints:
                if joint not in self.joint_names:
                    raise NetworkGroupError("network joint is not a controlled joint", group.name, "joints",
                                            joint=joint, known=list(self.joint_names))
                if joint in owner:
                    raise NetworkGroupError("joint is in two networks", group.name, "joints", joint=joint,
                                            groups=(owner[joint], group.name))
                owner[joint] = group.name
            index = np.array([self.joint_names.index(j) for j in group.joints], dtype=int)
            n_inputs = 1 + 5 * len(index)
            v_initial = rng.uniform(-v_init_scale, v_init_scale, (n_inputs, group.hidden))
            f = self.gains.f if group.f is None else group.f
            g = self.gains.g if group.g is None else group.g
            if not (f > 0 and g > 0):
                raise NetworkGroupError("learning rates must be positive", group.name, "f" if not f > 0 else "g",
                                        f=f, g=g)
            networks.append(_Network(group, index, v_initial, f, g))
        orphans = [j for j in self.joint_names if j not in owner]
        if orphans:
            raise NetworkGroupError("joints in no network", None, "joints", joints=orphans)
        return networks

    def _reset_state(self) -> None:
        self._t_prev: float | None = None
        self.weight_projections = self.weight_resets = 0
        self.step_clips = self.time_regressions = 0

    def reset(self) -> None:
        super().reset()
        for net in self.networks:
            net.reset()
        self._reset_state()

    def _step_s(self, t_s: float) -> float:
        if self._t_prev is None:
            dt = 0.0
        else:
            dt = t_s - self._t_prev
            if dt < 0:
                self.time_regressions += 1
                dt = 0.0
            elif dt > self.max_step_s:
                self.step_clips += 1
                dt = self.max_step_s
        self._t_prev = t_s
        return dt

    def _integrate(self, net: _Network, dt: float, x: NDArray[np.float64], r: NDArray[np.float64], share: float) -> None:
        """Advance (W, V) over [t_{k-1}, t_k] from the derivative stored at t_{k-1} (Heun's second stage at
        this call's stance-gate share)."""
        assert net.derivative is not None  # _efforts integrates only after a first derivative
        w_dot, v_dot = net.derivative
        if self.integrator == "euler":
            net.w_hat = net.w_hat + dt * w_dot
            net.v_hat = net.v_hat + dt * v_dot
            return
        g = self.gains
        w_pred, v_pred = net.w_hat + dt * w_dot, net.v_hat + dt * v_dot
        sigma, slope = hidden_layer(v_pred, x)
        w_dot2, v_dot2 = tuning_laws(w_pred, v_pred, x, r, sigma, slope, share * net.f, share * net.g, g.kappa)
        net.w_hat = net.w_hat + 0.5 * dt * (w_dot + w_dot2)
        net.v_hat = net.v_hat + 0.5 * dt * (v_dot + v_dot2)

    def _guard_norm(self, net: _Network, z_norm: float) -> float:
        """Enforce ||Z_hat||_F <= weight_bound; returns the new norm."""
        if self.weight_guard == "project":
            scale = self.weight_bound / z_norm
            net.w_hat *= scale
            net.v_hat *= scale
            self.weight_projections += 1
        else:
            net.reset()
            self.weight_resets += 1
        return net.z_norm()

    def _fail(self, net: _Network, reason: str) -> None:
        net.failed = True
        net.derivative = None
        LOG.error("NAC network '%s' %s; its joints %s fall back to PD (tau = K_v r) until reset",
                  net.group.name, reason, list(net.group.joints))

    def _efforts(self, t_s: float, q: NDArray[np.float64], qdot: NDArray[np.float64], q_d: NDArray[np.float64],
                 qdot_d: NDArray[np.float64],
                 qddot_d: NDArray[np.float64]) -> NDArray[np.float64]:
        g = self.gains
        e, edot = q_d - q, qdot_d - qdot  # eq. 7.3
        r = edot + g.lam * e  # eq. 7.2
        self._record_errors(e, r)
        dt = self._step_s(t_s)
        tau = g.kv * r  # PD part; networks add theirs below
        prior = self._prior_torques(q, qdot, qddot_d)
        if self.kernel == "fused":
            self._networks_fused(dt, e, edot, q_d, qdot_d, qddot_d, r, tau)
            fused: NDArray[np.float64] = tau + prior
            return fused
        for net in self.networks:
            if net.failed:
                continue
            i = net.index
            share = self._share(net)  # the stance gate (1 without one)
            x = network_input(e[i], edot[i], q_d[i], qdot_d[i], qddot_d[i])
            if dt > 0.0 and net.derivative is not None:
                self._integrate(net, dt, x, r[i], share)
            z_norm = net.z_norm()
            if not math.isfinite(z_norm):
                self._fail(net, "has non-finite weights")
                continue
            if z_norm > self.weight_bound:
                z_norm = self._guard_norm(net, z_norm)
            sigma, slope = hidden_layer(net.v_hat, x)
            f_hat = net.w_hat.T @ sigma  # eq. 7.10
            v = robustifying_term(z_norm, r[i], g.kz, g.zb)
            tau_net = control_law(f_hat, r[i], g.kv[i], v)
            if not math.isfinite(tau_net.sum()):
                self._fail(net, "produced a non-finite output")
                continue
            tau[i] = tau_net - (1.0 - share) * f_hat  # the stance gate fades W^T sigma and the learning out
            w_dot, v_dot = tuning_laws(net.w_hat, net.v_hat, x, r[i], sigma, slope, net.f, net.g, g.kappa)
            net.derivative = (share * w_dot, share * v_dot)
        efforts: NDArray[np.float64] = tau + prior
        return efforts

    def _networks_fused(self, dt: float, e: NDArray[np.float64], edot: NDArray[np.float64], q_d: NDArray[np.float64],
                        qdot_d: NDArray[np.float64], qddot_d: NDArray[np.float64], r: NDArray[np.float64],
                        tau: NDArray[np.float64]) -> None:
        """The loop of ``_efforts`` with the fused kernels (same guards, same order)."""
        g, kernels, heun = self.gains, self._kernels, self.integrator == "heun"
        q_d, qdot_d, qddot_d = (np.ascontiguousarray(v) for v in (q_d, qdot_d, qddot_d))  # the compiled layout
        for net in self.networks:
            if net.failed:
                continue
            step = dt if dt > 0.0 and net.derivative is not None else 0.0
            share = self._share(net)  # the stance gate (1 without one); its rates for Heun's second stage:
            z_norm = kernels.advance(net.w_hat, net.v_hat, net.w_dot, net.v_dot, step, heun, net.index, e, edot, q_d,
                                     qdot_d, qddot_d, r, share * net.f, share * net.g, g.kappa, net.x, net.scratch)
            if not math.isfinite(z_norm):
                self._fail(net, "has non-finite weights")
                continue
            if z_norm > self.weight_bound:
                z_norm = self._guard_norm(net, z_norm)
            if not kernels.output_and_tune(net.w_hat, net.v_hat, net.x, net.index, r, g.kv, g.kz, g.zb, z_norm, net.f,
                                           net.g, g.kappa, net.tau, net.w_dot, net.v_dot, net.scratch):
                self._fail(net, "produced a non-finite output")
                continue
            if share < 1.0:  # f_hat = tau - (K_v + K_z (||Z|| + Z_b)) r (eq. 7.11-7.12) faded out, the learning too
                i = net.index
                net.tau -= (1.0 - share) * (net.tau - (g.kv[i] + g.kz * (z_norm + g.zb)) * r[i])
                net.w_dot *= share
                net.v_dot *= share
            tau[net.index] = net.tau
            net.derivative = (net.w_dot, net.v_dot)

    def weight_norm(self) -> float:
        """||Z_hat||_F over all networks (failed networks count as 0)."""
        return float(np.sqrt(sum(net.z_norm() ** 2 for net in self.networks if not net.failed)))

    def diagnostics(self) -> NacDiagnostics:
        base = super().diagnostics()
        failed = sum(net.failed for net in self.networks)
        return NacDiagnostics(
            base.error_norm, base.filtered_error_norm, base.saturations, base.saturated_calls, base.non_finite_efforts,
            base.invalid_inputs, base.peak_abs_effort_n_m, self.weight_norm(), failed > 0, self.weight_projections,
            self.weight_resets, failed, self.step_clips, self.time_regressions,
            tuple((net.group.name, 0.0 if net.failed else net.z_norm()) for net in self.networks))
