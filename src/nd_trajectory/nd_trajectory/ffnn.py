"""Feedforward neural network (eq. 2.12-2.13, stacked): hidden layers a = σ(W a_prev + b), linear output.

Besides the forward map y = g(o) the network evaluates *jets*: for an input curve o(t) with
rate o' and acceleration o'' it returns

    y' = J(o) o',    y'' = J(o) o'' + D²g(o)[o', o']

exactly (forward-mode chain rule), which is how the DNN publishes the reference velocity and
acceleration. :meth:`FeedForwardNetwork.backprop` is the reverse pass through that jet, so the
parameter gradient (or the per-sample parameter Jacobian for Levenberg-Marquardt) of a loss on
values *and* derivatives comes from one code path.

Hidden activations: ``tanh`` (MATLAB's tansig, what the thesis calls "sigmoid") and ``logsig``
(1/(1+e^-x); ``sigmoid`` is accepted as its alias). Parameters are ordered W0 (row-major), b0, W1, b1, ...
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.errors import TrajectoryError

ACTIVATIONS = ("tanh", "logsig", "sigmoid")


def activation_derivatives(name: str, h: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                           NDArray[np.float64], NDArray[np.float64]]:
    """σ(h) and its first three derivatives."""
    if name == "tanh":
        t = np.tanh(h)
        d1 = 1.0 - t * t
        return t, d1, -2.0 * t * d1, d1 * (6.0 * t * t - 2.0)
    if name in ("logsig", "sigmoid"):
        s = 0.5 * (1.0 + np.tanh(0.5 * h))  # 1/(1+e^-h) without overflow
        d1 = s * (1.0 - s)
        return s, d1, d1 * (1.0 - 2.0 * s), d1 * (1.0 - 6.0 * s + 6.0 * s * s)
    raise TrajectoryError("unknown activation", activation=name, known=ACTIVATIONS)


@dataclass
class Jet:
    """Values and (optionally) first/second directional derivatives of every layer, kept for backprop."""

    inputs: list[tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64] | None]]
    # σ..σ''' per hidden layer
    derivs: list[tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]
    pre: list[tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64] | None]]  # h, h', h'' per hidden layer
    value: NDArray[np.float64]
    rate: NDArray[np.float64] | None
    acceleration: NDArray[np.float64] | None


class FeedForwardNetwork:
    """Multi-layer perceptron with arbitrary hidden layers and a linear output layer."""

    def __init__(self, weights: list[NDArray[np.float64]], biases: list[NDArray[np.float64]], activations: list[str]) -> None:
        if len(weights) != len(biases) or len(activations) != len(weights) - 1:
            raise TrajectoryError("inconsistent network layers", n_weights=len(weights), n_biases=len(biases),
                                  n_activations=len(activations))
        for name in activations:
            activation_derivatives(name, np.zeros(1))
        self.weights = [np.array(w, dtype=float) for w in weights]
        self.biases = [np.array(b, dtype=float) for b in biases]
        self.activations = list(activations)
        self._hidden = [(w, b, name == "tanh") for w, b, name in zip(self.weights[:-1], self.biases[:-1], activations,
                                                                        strict=True)]

    @classmethod
    def initialise(cls, sizes: list[int], activation: str | list[str], rng: np.random.Generator) -> FeedForwardNetwork:
        """Random (Glorot-uniform) weights for layer sizes [n_in, hidden..., n_out]; biases uniform in ±1."""
        n_hidden = len(sizes) - 2
        acts = [activation] * n_hidden if isinstance(activation, str) else list(activation)
        weights, biases = [], []
        for n_in, n_out in itertools.pairwise(sizes):
            limit = np.sqrt(6.0 / (n_in + n_out))
            weights.append(rng.uniform(-limit, limit, size=(n_out, n_in)))
            biases.append(rng.uniform(-1.0, 1.0, size=n_out) if len(weights) <= n_hidden else np.zeros(n_out))
        return cls(weights, biases, acts)

    # ----------------------------------------------------------------- shape and parameters
    @property
    def sizes(self) -> list[int]:
        return [self.weights[0].shape[1]] + [w.shape[0] for w in self.weights]

    @property
    def n_inputs(self) -> int:
        return int(self.weights[0].shape[1])

    @property
    def n_outputs(self) -> int:
        return int(self.weights[-1].shape[0])

    @property
    def n_params(self) -> int:
        return sum(w.size + b.size for w, b in zip(self.weights, self.biases, strict=True))

    def get_params(self) -> NDArray[np.float64]:
        return np.concatenate([p for w, b in zip(self.weights, self.biases, strict=True) for p in (w.ravel(), b)])

    def set_params(self, flat: NDArray[np.float64]) -> None:
        flat = np.asarray(flat, dtype=float)
        if flat.size != self.n_params:
            raise TrajectoryError("parameter vector has the wrong size", expected=self.n_params, got=flat.size)
        i = 0
        for w, b in zip(self.weights, self.biases, strict=True):
            w[...] = flat[i:i + w.size].reshape(w.shape)
            i += w.size
            b[...] = flat[i:i + b.size]
            i += b.size

    def copy(self) -> FeedForwardNetwork:
        return FeedForwardNetwork([w.copy() for w in self.weights], [b.copy() for b in self.biases], self.activations)

    # ----------------------------------------------------------------- evaluation
    def forward(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """y = g(x) for one input (n_in,) or a batch (N, n_in)."""
        a = np.asarray(x, dtype=float)
        if a.ndim == 1:
            return self._forward1(a)
        for w, b, name in zip(self.weights[:-1], self.biases[:-1], self.activations, strict=True):
            h = a @ w.T + b
            a = np.tanh(h) if name == "tanh" else 0.5 * (1.0 + np.tanh(0.5 * h))
        batch: NDArray[np.float64] = a @ self.weights[-1].T + self.biases[-1]
        return batch

    def _forward1(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        for w, b, is_tanh in self._hidden:
            a = np.tanh(w @ a + b) if is_tanh else 0.5 * (1.0 + np.tanh(0.5 * (w @ a + b)))
        out: NDArray[np.float64] = self.weights[-1] @ a + self.biases[-1]
        return out

    def jet1_rate(self, x: NDArray[np.float64], rate: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(y, J v) for one input."""
        a, ad = x, rate
        for w, b, is_tanh in self._hidden:
            h = w @ a + b
            if is_tanh:
                a = np.tanh(h)
                ad = (1.0 - a * a) * (w @ ad)
            else:
                a = 0.5 * (1.0 + np.tanh(0.5 * h))
                ad = a * (1.0 - a) * (w @ ad)
        w = self.weights[-1]
        return w @ a + self.biases[-1], w @ ad

    def jet1(self, x: NDArray[np.float64], rate: NDArray[np.float64], acceleration: NDArray[np.float64]
             ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(y, J v, J w + D²g[v, v]) for one input: the lean path the DNN calls every step."""
        a, ad, add = x, rate, acceleration
        for w, b, is_tanh in self._hidden:
            h, hd, hdd = w @ a + b, w @ ad, w @ add
            if is_tanh:
                a = np.tanh(h)
                s1 = 1.0 - a * a
                s2 = -2.0 * a * s1
            else:
                a = 0.5 * (1.0 + np.tanh(0.5 * h))
                s1 = a * (1.0 - a)
                s2 = s1 * (1.0 - 2.0 * a)
            ad, add = s1 * hd, s2 * hd * hd + s1 * hdd
        w = self.weights[-1]
        return w @ a + self.biases[-1], w @ ad, w @ add

    def jet(self, x: NDArray[np.float64], rate: NDArray[np.float64] | None = None,
            acceleration: NDArray[np.float64] | None = None) -> Jet:
        """Forward pass with the first (J v) and second (J w + D²g[v, v]) directional derivatives.

        ``x``, ``rate`` v, ``acceleration`` w: (N, n_in) or (n_in,). With ``rate`` None only values;
        with ``acceleration`` None (and a rate) values and rates.
        """
        a = np.asarray(x, dtype=float)
        ad = None if rate is None else np.asarray(rate, dtype=float)
        add = None if (rate is None or acceleration is None) else np.asarray(acceleration, dtype=float)
        inputs, derivs, pre = [], [], []
        for w, b, name in zip(self.weights[:-1], self.biases[:-1], self.activations, strict=True):
            inputs.append((a, ad, add))
            h = a @ w.T + b
            hd = None if ad is None else ad @ w.T
            hdd = None if add is None else add @ w.T
            s, s1, s2, s3 = activation_derivatives(name, h)
            derivs.append((s, s1, s2, s3))
            pre.append((h, hd, hdd))
            a = s
            if hd is not None:
                ad = s1 * hd
                if hdd is not None:
                    add = s2 * hd * hd + s1 * hdd
        inputs.append((a, ad, add))
        w, b = self.weights[-1], self.biases[-1]
        return Jet(inputs, derivs, pre, a @ w.T + b, None if ad is None else ad @ w.T,
                   None if add is None else add @ w.T)

    def jacobian(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """dg/dx at one input: (n_out, n_in)."""
        x = np.asarray(x, dtype=float)
        eye = np.eye(self.n_inputs)
        jet = self.jet(np.broadcast_to(x, eye.shape), eye)
        assert jet.rate is not None
        return jet.rate.T

    def second_derivative(self, x: NDArray[np.float64], direction: NDArray[np.float64]) -> NDArray[np.float64]:
        """D²g(x)[v, v] along one direction v: (n_out,)."""
        jet = self.jet(x, direction, np.zeros_like(np.asarray(direction, dtype=float)))
        assert jet.acceleration is not None
        return jet.acceleration

    # ----------------------------------------------------------------- backpropagation
    def backprop(self, jet: Jet, grad_value: NDArray[np.float64], grad_rate: NDArray[np.float64] | None = None,
                 grad_acceleration: NDArray[np.float64] | None = None, per_sample: bool = False) -> NDArray[np.float64]:
        """Reverse pass through :meth:`jet` (batch inputs (N, n_in)).

        ``grad_*`` are dL/dy, dL/dy', dL/dy'' (N, n_out). Returns dL/dθ (P,) summed over the batch,
        or (N, P) per sample if ``per_sample``.
        """
        gv = np.asarray(grad_value, dtype=float)  # gradients w.r.t. the current layer's h, h', h''
        gd = None if grad_rate is None else np.asarray(grad_rate, dtype=float)
        gdd = None if grad_acceleration is None else np.asarray(grad_acceleration, dtype=float)
        grads: list[NDArray[np.float64]] = []  # collected last layer first: b_L, W_L, ..., b_0, W_0
        for layer in range(len(self.weights) - 1, -1, -1):
            a, ad, add = jet.inputs[layer]
            terms = [(gv, a)]
            if gd is not None and ad is not None:
                terms.append((gd, ad))
            if gdd is not None and add is not None:
                terms.append((gdd, add))
            if per_sample:
                gw = np.asarray(sum(g[:, :, None] * x[:, None, :] for g, x in terms), dtype=float)
                grads.extend((gv, gw.reshape(gw.shape[0], -1)))
            else:
                gw = np.asarray(sum(g.T @ x for g, x in terms), dtype=float)
                grads.extend((gv.sum(axis=0), gw.ravel()))
            if layer == 0:
                break
            w = self.weights[layer]
            ga, gad, gadd = gv @ w, None if gd is None else gd @ w, None if gdd is None else gdd @ w
            _, s1, s2, s3 = jet.derivs[layer - 1]
            _, hd, hdd = jet.pre[layer - 1]
            gv = ga * s1
            if gad is not None and hd is not None:
                gv = gv + gad * s2 * hd
                if gadd is not None and hdd is not None:
                    gv = gv + gadd * (s3 * hd * hd + s2 * hdd)
                    gd, gdd = gad * s1 + 2.0 * gadd * s2 * hd, gadd * s1
                else:
                    gd, gdd = gad * s1, None
        grads.reverse()
        return np.concatenate(grads, axis=-1)

    # ----------------------------------------------------------------- transforms and storage
    def with_affine_io(self, input_offset: NDArray[np.float64], input_scale: NDArray[np.float64],
                       output_offset: NDArray[np.float64],
                       output_scale: NDArray[np.float64]) -> FeedForwardNetwork:
        """The network x -> output_offset + output_scale * g((x - input_offset) / input_scale), folded into
        the first and last layers (exact: the output layer is linear)."""
        net = self.copy()
        net.biases[0] = net.biases[0] - net.weights[0] @ (np.asarray(input_offset) / input_scale)
        net.weights[0] = net.weights[0] / np.asarray(input_scale)[None, :]
        net.weights[-1] = np.asarray(output_scale)[:, None] * net.weights[-1]
        net.biases[-1] = np.asarray(output_scale) * net.biases[-1] + np.asarray(output_offset)
        return FeedForwardNetwork(net.weights, net.biases, net.activations)

    def to_arrays(self, prefix: str = "") -> dict[str, NDArray[np.float64]]:
        arrays: dict[str, NDArray[np.float64]] = {f"{prefix}activations": np.array(self.activations, dtype=str)}
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            arrays[f"{prefix}W{i}"] = w
            arrays[f"{prefix}b{i}"] = b
        return arrays

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[Any]], prefix: str = "") -> FeedForwardNetwork:
        try:
            activations = [str(a) for a in arrays[f"{prefix}activations"].reshape(-1)]
            n = len(activations) + 1
            return cls([arrays[f"{prefix}W{i}"] for i in range(n)], [arrays[f"{prefix}b{i}"] for i in range(n)],
                       activations)
        except KeyError as exc:
            raise TrajectoryError("network arrays incomplete", prefix=prefix, missing=str(exc)) from exc

    def save(self, path: Path | str) -> None:
        np.savez(Path(path), allow_pickle=False, **self.to_arrays())

    @classmethod
    def load(cls, path: Path | str) -> FeedForwardNetwork:
        with np.load(Path(path), allow_pickle=False) as data:
            return cls.from_arrays(dict(data))
