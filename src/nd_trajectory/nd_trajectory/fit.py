"""Supervised training of a :class:`~nd_trajectory.ffnn.FeedForwardNetwork` on samples.

Loss: the mean of the squared residuals (MSE) of the values and, optionally, of the rates
y' = J o' and accelerations y'' = J o'' + D²g[o', o'] (weighted, so the shaping nets can be
asked for a smooth reference as well as the right positions). Inputs and targets are
standardised for training and the affine maps folded back into the first and last layers.

Optimisers, both deterministic:
- ``lm``: Levenberg-Marquardt (what MATLAB's trainlm, the thesis-era toolbox default, does):
  (JᵀJ + μI) δ = Jᵀr with μ ×0.1 after a successful step and ×10 after a failed one; J is the
  per-sample parameter Jacobian from backpropagation through the jet.
- ``gd``: batch gradient descent with momentum on the backpropagated gradient.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.errors import TrajectoryError
from nd_trajectory.ffnn import FeedForwardNetwork, Jet

METHODS = ("lm", "gd")


@dataclass(frozen=True)
class Samples:
    """Training set: inputs (N, n_in) -> targets (N, n_out), optionally with rates and accelerations.

    ``rate_scale`` / ``acceleration_scale`` multiply those residuals (0 leaves them out), e.g.
    sqrt(weight)/ω and sqrt(weight)/ω² to compare per radian of phase with the positions.
    """

    inputs: NDArray[np.float64]
    targets: NDArray[np.float64]
    input_rates: NDArray[np.float64] | None = None
    input_accelerations: NDArray[np.float64] | None = None
    target_rates: NDArray[np.float64] | None = None
    target_accelerations: NDArray[np.float64] | None = None
    rate_scale: float = 0.0
    acceleration_scale: float = 0.0
    weights: NDArray[np.float64] | None = None  # per-sample weight of the squared residuals (N,)

    @property
    def order(self) -> int:
        if self.acceleration_scale > 0.0 and self.target_accelerations is not None:
            return 2
        if self.rate_scale > 0.0 and self.target_rates is not None:
            return 1
        return 0


@dataclass
class FitResult:
    network: FeedForwardNetwork
    losses: list[float] = field(default_factory=list)
    iterations: int = 0
    stop_reason: str = ""
    rms: dict[str, list[float]] = field(default_factory=dict)  # per output component, physical units

    def report(self) -> dict[str, Any]:
        return {"iterations": self.iterations, "stop_reason": self.stop_reason,
                "initial_loss": self.losses[0] if self.losses else None,
                "final_loss": self.losses[-1] if self.losses else None, "rms": self.rms}


def _scale(std: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.where(std > 1e-12, std, 1.0)


class _Problem:
    """Standardised residuals r(θ) and their Jacobian for one network and sample set."""

    def __init__(self, net: FeedForwardNetwork, samples: Samples) -> None:
        x, y = np.asarray(samples.inputs, float), np.asarray(samples.targets, float)
        if x.ndim != 2 or y.ndim != 2 or x.shape[0] != y.shape[0]:
            raise TrajectoryError("samples need inputs (N, n_in) and targets (N, n_out)", inputs=x.shape, targets=y.shape)
        if x.shape[1] != net.n_inputs or y.shape[1] != net.n_outputs:
            raise TrajectoryError("samples do not fit the network", inputs=x.shape, targets=y.shape, sizes=net.sizes)
        self.net = net
        self.order = samples.order
        self.in_offset, self.in_scale = x.mean(axis=0), _scale(x.std(axis=0))
        self.out_offset, self.out_scale = y.mean(axis=0), _scale(y.std(axis=0))
        self.x = (x - self.in_offset) / self.in_scale
        self.y = (y - self.out_offset) / self.out_scale
        self.v = self.w = self.yd = self.ydd = None
        self.scales = [1.0, samples.rate_scale, samples.acceleration_scale]
        self.root_weights = None if samples.weights is None else np.sqrt(np.asarray(samples.weights, float))[:, None]
        if self.order >= 1:
            self.v = np.asarray(samples.input_rates, float) / self.in_scale
            self.yd = np.asarray(samples.target_rates, float) / self.out_scale
        if self.order >= 2:
            self.w = np.asarray(samples.input_accelerations, float) / self.in_scale
            self.ydd = np.asarray(samples.target_accelerations, float) / self.out_scale

    def jet(self) -> Jet:
        return self.net.jet(self.x, self.v, self.w)

    def residuals(self, jet: Jet) -> list[NDArray[np.float64]]:
        res = [jet.value - self.y]
        if self.order >= 1:
            assert jet.rate is not None and self.yd is not None  # order 1 has both
            res.append(self.scales[1] * (jet.rate - self.yd))
        if self.order >= 2:
            assert jet.acceleration is not None and self.ydd is not None  # order 2 has both
            res.append(self.scales[2] * (jet.acceleration - self.ydd))
        if self.root_weights is not None:
            res = [r * self.root_weights for r in res]
        return res

    def jacobian(self, jet: Jet) -> NDArray[np.float64]:
        """d r / dθ with rows ordered as :meth:`flat`: channel, output component, sample."""
        n, m = self.x.shape[0], self.net.n_outputs
        zero = np.zeros((n, m))
        blocks = []
        for channel in range(self.order + 1):
            for k in range(m):
                onehot = zero.copy()
                onehot[:, k] = self.scales[channel] * (1.0 if self.root_weights is None else self.root_weights[:, 0])
                grads: list[NDArray[np.float64] | None] = [zero] * channel + [onehot] + [None] * (2 - channel)
                blocks.append(self.net.backprop(jet, onehot if channel == 0 else zero, grads[1], grads[2], per_sample=True))
        return np.concatenate(blocks, axis=0)

    @staticmethod
    def flat(residuals: list[NDArray[np.float64]]) -> NDArray[np.float64]:
        return np.concatenate([r.T.ravel() for r in residuals])

    def loss(self, residuals: list[NDArray[np.float64]]) -> float:
        r = self.flat(residuals)
        return float(r @ r) / r.size

    def gradient(self, jet: Jet, residuals: list[NDArray[np.float64]]) -> NDArray[np.float64]:
        """d(Σ r²/2)/dθ by one summed backprop pass."""
        w = 1.0 if self.root_weights is None else self.root_weights
        value_grad = residuals[0] * self.scales[0] * w
        grads: list[NDArray[np.float64] | None] = [r * s * w for r, s in zip(residuals[1:], self.scales[1:], strict=False)]
        grads += [None] * (2 - len(grads))
        return self.net.backprop(jet, value_grad, grads[0], grads[1])

    def physical_network(self) -> FeedForwardNetwork:
        return self.net.with_affine_io(self.in_offset, self.in_scale, self.out_offset, self.out_scale)


def fit_network(net: FeedForwardNetwork, samples: Samples, method: str = "lm", max_iterations: int = 300,
                min_gradient: float = 1e-12, learning_rate: float = 0.05, momentum: float = 0.9,
                mu: float = 1e-3, mu_max: float = 1e10) -> FitResult:
    """Train a copy of ``net`` (initialised for standardised data) on ``samples``; see module doc."""
    if method not in METHODS:
        raise TrajectoryError("unknown training method", method=method, known=METHODS)
    problem = _Problem(net.copy(), samples)
    params = problem.net.get_params()
    jet = problem.jet()
    residuals = problem.residuals(jet)
    loss = problem.loss(residuals)
    result = FitResult(problem.net, [loss])
    velocity = np.zeros_like(params)
    stop = "max_iterations"
    for iteration in range(1, max_iterations + 1):
        result.iterations = iteration
        if method == "lm":
            jac = problem.jacobian(jet)
            r = problem.flat(residuals)
            grad = np.einsum("ij,i->j", jac, r)  # einsum, not BLAS: no thread spin-up, deterministic
            if np.max(np.abs(grad)) < min_gradient:
                stop = "min_gradient"
                break
            hess = np.einsum("ij,ik->jk", jac, jac)
            eye = np.eye(hess.shape[0])
            while True:
                step = np.linalg.solve(hess + mu * eye, grad)
                problem.net.set_params(params - step)
                trial_jet = problem.jet()
                trial_res = problem.residuals(trial_jet)
                trial_loss = problem.loss(trial_res)
                if trial_loss < loss:
                    params, jet, residuals, loss = params - step, trial_jet, trial_res, trial_loss
                    mu = max(mu * 0.1, 1e-20)
                    break
                mu *= 10.0
                if mu > mu_max:
                    break
            if mu > mu_max:
                problem.net.set_params(params)
                stop = "mu_max"
                break
        else:
            grad = problem.gradient(jet, residuals) / problem.flat(residuals).size
            if np.max(np.abs(grad)) < min_gradient:
                stop = "min_gradient"
                break
            velocity = momentum * velocity - learning_rate * grad
            params = params + velocity
            problem.net.set_params(params)
            jet = problem.jet()
            residuals = problem.residuals(jet)
            loss = problem.loss(residuals)
        result.losses.append(loss)
        if not np.isfinite(loss):
            raise TrajectoryError("training diverged", method=method, iteration=iteration)
    problem.net.set_params(params)
    result.stop_reason = stop
    result.network = problem.physical_network()
    final = problem.jet()
    channels = {"value": final.value - problem.y}
    if problem.order >= 1:
        assert final.rate is not None and problem.yd is not None  # order 1 has both
        channels["rate"] = final.rate - problem.yd
    if problem.order >= 2:
        assert final.acceleration is not None and problem.ydd is not None  # order 2 has both
        channels["acceleration"] = final.acceleration - problem.ydd
    for name, res in channels.items():
        result.rms[name] = np.sqrt(np.mean((res * problem.out_scale) ** 2, axis=0)).tolist()
    return result
