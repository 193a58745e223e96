"""Fused kernels of the DNN step (numba, compiled once and cached on disk): the RK4 substeps of the
oscillator under the relay or the feedback FFNN (:func:`rk4_steps`), and the shaping FFNNs' forward pass with their
first and second time derivatives at the new state (:func:`shaping_outputs`).

The same arithmetic as the numpy methods of ``nd_trajectory.dnn.DynamicNeuralNetwork`` (the
reference the tests compare these with, to ~1e-12), without the ~40 numpy calls and small arrays
per substep. The matrix-vector products are summed in column order where numpy's BLAS may block
them differently, hence rounding-level differences, not bit-identity (the relay path, scalar
arithmetic on both sides, is the same expression for expression).

Networks are packed into one table (:class:`PackedNetworks`): ``params`` holds every network's
W0 (row-major), b0, W1, b1, ... one after the other; row k of ``nets`` is network k's
(parameter offset, number of layers, offset into ``sizes``, offset into ``tanh``); ``sizes``
its layer widths [n_in, hidden..., n_out]; ``tanh`` 1 for a tanh hidden layer, 0 for logsig.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numba import njit
from numpy.typing import NDArray

from nd_trajectory.errors import TrajectoryError

NET_COLUMNS = 4  # nets[k] = (parameter offset, layers, sizes offset, activations offset)


class PackableNetwork(Protocol):
    """What :func:`pack` reads of a network (``nd_trajectory.ffnn.FeedForwardNetwork``)."""

    @property
    def sizes(self) -> list[int]: ...
    activations: list[str]

    def get_params(self) -> NDArray[np.float64]: ...


@dataclass(frozen=True)
class PackedNetworks:
    """Networks in the flat layout the kernels read (module docstring)."""

    params: NDArray[np.float64]
    nets: NDArray[np.int64]
    sizes: NDArray[np.int64]
    tanh: NDArray[np.int64]
    width: int  # the widest layer: the kernels' work vectors


def pack(networks: Sequence[PackableNetwork]) -> PackedNetworks:
    """The networks' parameters and shapes in one table, network k in row k."""
    params: list[NDArray[np.float64]] = []
    nets: list[tuple[int, int, int, int]] = []
    sizes: list[int] = []
    tanh: list[int] = []
    offset = 0
    for net in networks:
        flat = np.asarray(net.get_params(), dtype=float)
        nets.append((offset, len(net.sizes) - 1, len(sizes), len(tanh)))
        params.append(flat)
        offset += flat.size
        sizes.extend(net.sizes)
        tanh.extend(1 if name == "tanh" else 0 for name in net.activations)
    tanh.append(0)  # never read: keeps the array non-empty for networks without hidden layers
    return PackedNetworks(np.concatenate(params) if params else np.zeros(0),
                          np.array(nets, dtype=np.int64).reshape(-1, NET_COLUMNS), np.array(sizes, dtype=np.int64),
                          np.array(tanh, dtype=np.int64), max(sizes, default=1))


@njit(cache=True)
def _affine(params: NDArray[np.float64], p: int, rows: int, cols: int, x: NDArray[np.float64],
            out: NDArray[np.float64], bias: bool) -> None:
    """out[:rows] = W x (+ b) for W the rows x cols block of ``params`` at p (row-major), b after it."""
    for i in range(rows):
        acc = 0.0
        base = p + i * cols
        for j in range(cols):
            acc += params[base + j] * x[j]
        out[i] = acc + params[p + rows * cols + i] if bias else acc


@njit(cache=True)
def _jet(params: NDArray[np.float64], nets: NDArray[np.int64], sizes: NDArray[np.int64], tanh: NDArray[np.int64],
         k: int, order: int, x: NDArray[np.float64], xd: NDArray[np.float64], xdd: NDArray[np.float64],
         out: NDArray[np.float64], out_d: NDArray[np.float64], out_dd: NDArray[np.float64]) -> None:
    """Network k at x: value (order 0), and J xd (order 1), and J xdd + D²g[xd, xd] (order 2), into
    out, out_d, out_dd; the same per-layer formulas as ``FeedForwardNetwork.jet1`` / ``jet1_rate``."""
    p, layers, s0, a0 = nets[k, 0], nets[k, 1], nets[k, 2], nets[k, 3]
    width = x.size
    a, ad, add = x.copy(), xd.copy(), xdd.copy()
    h, hd, hdd = np.empty(width), np.empty(width), np.empty(width)
    for layer in range(layers - 1):
        cols, rows = sizes[s0 + layer], sizes[s0 + layer + 1]
        _affine(params, p, rows, cols, a, h, True)
        if order >= 1:
            _affine(params, p, rows, cols, ad, hd, False)
        if order >= 2:
            _affine(params, p, rows, cols, add, hdd, False)
        is_tanh = tanh[a0 + layer] == 1
        for i in range(rows):
            if is_tanh:
                ai = math.tanh(h[i])
                s1 = 1.0 - ai * ai
                s2 = -2.0 * ai * s1
            else:
                ai = 0.5 * (1.0 + math.tanh(0.5 * h[i]))
                s1 = ai * (1.0 - ai)
                s2 = s1 * (1.0 - 2.0 * ai)
            a[i] = ai
            if order >= 1:
                ad[i] = s1 * hd[i]
            if order >= 2:
                add[i] = s2 * hd[i] * hd[i] + s1 * hdd[i]
        p += rows * cols + rows
    cols, rows = sizes[s0 + layers - 1], sizes[s0 + layers]
    _affine(params, p, rows, cols, a, out, True)
    if order >= 1:
        _affine(params, p, rows, cols, ad, out_d, False)
    if order >= 2:
        _affine(params, p, rows, cols, add, out_dd, False)


@njit(cache=True)
def _input(x1: float, x2: float, x3: float, params: NDArray[np.float64], nets: NDArray[np.int64],
           sizes: NDArray[np.int64], tanh: NDArray[np.int64], width: int, fb_mode: int, shaping: int, feedback: int,
           o_scale_a: float, o_scale_b: float, relay_c: float, fb_sharpness: float, fb_omega: float) -> float:
    """e in state x: the relay tanh(relay_c x3) (fb_mode 0), or the feedback net on the shaping task's
    position (bit 1 of fb_mode) or position and velocity / ω (bit 2), relay output if bit 4 is set."""
    if fb_mode == 0:
        return math.tanh(relay_c * x3)
    o = np.zeros(width)
    o_rate = np.zeros(width)
    o[0], o[1] = o_scale_a * x3, o_scale_b * x2
    o_rate[0], o_rate[1] = o_scale_a * x2, o_scale_b * x1
    n_out = sizes[nets[shaping, 2] + nets[shaping, 1]]
    value, rate, unused = np.zeros(width), np.zeros(width), np.zeros(width)
    _jet(params, nets, sizes, tanh, shaping, 1 if fb_mode & 2 else 0, o, o_rate, unused, value, rate, unused)
    features = np.zeros(width)
    for i in range(n_out):
        features[i] = value[i]
        if fb_mode & 2:
            features[n_out + i] = rate[i] / fb_omega
    z = np.zeros(width)
    _jet(params, nets, sizes, tanh, feedback, 0, features, unused, unused, z, unused, unused)
    return math.tanh(0.5 * fb_sharpness * z[0]) if fb_mode & 4 else z[0]


@njit(cache=True)
def rk4_steps(state: NDArray[np.float64], n_steps: int, h: float, a: float, b: float, kd: float,
              params: NDArray[np.float64], nets: NDArray[np.int64], sizes: NDArray[np.int64], tanh: NDArray[np.int64],
              width: int, fb_mode: int, shaping: int, feedback: int, o_scale_a: float, o_scale_b: float,
              relay_c: float, fb_sharpness: float, fb_omega: float) -> None:
    """``n_steps`` RK4 steps of size h of x1' = a x1 + b x2 + kd e, x2' = x1, x3' = x2, in place.

    fb_mode 0 (the relay): the expressions of ``RelayOscillator.simulate_relay``; otherwise those of
    ``RelayOscillator.rk4_step`` with e from :func:`_input` at every stage."""
    x1, x2, x3 = state[0], state[1], state[2]
    hh = 0.5 * h
    h6 = h / 6.0
    for _ in range(n_steps):
        if fb_mode == 0:
            k11 = a * x1 + b * x2 + kd * math.tanh(relay_c * x3)
            y1, y2, y3 = x1 + hh * k11, x2 + hh * x1, x3 + hh * x2
            k21 = a * y1 + b * y2 + kd * math.tanh(relay_c * y3)
            z1, z2, z3 = x1 + hh * k21, x2 + hh * y1, x3 + hh * y2
            k31 = a * z1 + b * z2 + kd * math.tanh(relay_c * z3)
            v1, v2, _v3 = x1 + h * k31, x2 + h * z1, x3 + h * z2
            k41 = a * v1 + b * v2 + kd * math.tanh(relay_c * _v3)
            x1, x2, x3 = (x1 + h6 * (k11 + 2.0 * k21 + 2.0 * k31 + k41),
                          x2 + h6 * (x1 + 2.0 * y1 + 2.0 * z1 + v1),
                          x3 + h6 * (x2 + 2.0 * y2 + 2.0 * z2 + v2))
            continue
        k = np.empty((4, 3))  # the stages' derivatives (x1', x2' = x1, x3' = x2), as in rk4_step
        s1, s2, s3 = x1, x2, x3
        for stage in range(4):
            e = _input(s1, s2, s3, params, nets, sizes, tanh, width, fb_mode, shaping, feedback, o_scale_a,
                       o_scale_b, relay_c, fb_sharpness, fb_omega)
            k[stage, 0], k[stage, 1], k[stage, 2] = a * s1 + b * s2 + kd * e, s1, s2
            c = h if stage == 2 else hh
            s1, s2, s3 = x1 + c * k[stage, 0], x2 + c * k[stage, 1], x3 + c * k[stage, 2]
        x1, x2, x3 = (x1 + h6 * (k[0, 0] + 2.0 * k[1, 0] + 2.0 * k[2, 0] + k[3, 0]),
                      x2 + h6 * (k[0, 1] + 2.0 * k[1, 1] + 2.0 * k[2, 1] + k[3, 1]),
                      x3 + h6 * (k[0, 2] + 2.0 * k[1, 2] + 2.0 * k[2, 2] + k[3, 2]))
    state[0], state[1], state[2] = x1, x2, x3


@njit(cache=True)
def shaping_outputs(state: NDArray[np.float64], tasks: NDArray[np.int64], columns: NDArray[np.int64],
                    out: NDArray[np.float64], a: float, b: float, kd: float, params: NDArray[np.float64],
                    nets: NDArray[np.int64], sizes: NDArray[np.int64], tanh: NDArray[np.int64], width: int,
                    fb_mode: int, shaping: int, feedback: int, o_scale_a: float, o_scale_b: float, relay_c: float,
                    fb_sharpness: float, fb_omega: float) -> float:
    """The shaping networks ``tasks`` at the state: y, y' = J o', y'' = J o'' + D²g[o', o'] of network
    tasks[i] into out[0 / 1 / 2, columns[i]:columns[i] + n_out], as ``DynamicNeuralNetwork.output``
    (o = (A x3, B x2), o' = (A x2, B x1), o'' = (A x1, B x1')); returns the oscillator input e."""
    x1, x2, x3 = state[0], state[1], state[2]
    e = _input(x1, x2, x3, params, nets, sizes, tanh, width, fb_mode, shaping, feedback, o_scale_a, o_scale_b,
               relay_c, fb_sharpness, fb_omega)
    x1_rate = a * x1 + b * x2 + kd * e
    o, o_rate, o_acc = np.zeros(width), np.zeros(width), np.zeros(width)
    o[0], o[1] = o_scale_a * x3, o_scale_b * x2
    o_rate[0], o_rate[1] = o_scale_a * x2, o_scale_b * x1
    o_acc[0], o_acc[1] = o_scale_a * x1, o_scale_b * x1_rate
    value, rate, acc = np.zeros(width), np.zeros(width), np.zeros(width)
    for i in range(tasks.size):
        k = tasks[i]
        _jet(params, nets, sizes, tanh, k, 2, o, o_rate, o_acc, value, rate, acc)
        c = columns[i]
        for j in range(sizes[nets[k, 2] + nets[k, 1]]):
            out[0, c + j], out[1, c + j], out[2, c + j] = value[j], rate[j], acc[j]
    return e


#: fb_mode bits of the kernels: the feedback net replaces the relay, it reads y'/ω too, its output is relayed
FEEDBACK_ON, FEEDBACK_VELOCITY, FEEDBACK_RELAY_OUTPUT = 1, 2, 4


@dataclass(frozen=True)
class FeedbackLayout:
    """The feedback element as the kernels see it: which packed network reads which shaping task, how."""

    network: PackableNetwork
    shaping_task: int  # index into the shaping networks
    uses_velocity: bool
    relay_output: bool
    sharpness: float
    omega_rad_s: float


class FusedDnn:
    """One DNN's networks and constants packed for :func:`rk4_steps` and :func:`shaping_outputs`."""

    def __init__(self, omega_plant_rad_s: float, gain_kd: float, relay_c: float, o_scale: tuple[float, float],
                 shaping: Sequence[PackableNetwork | None], feedback: FeedbackLayout | None) -> None:
        w2 = omega_plant_rad_s**2
        networks = [net for net in shaping if net is not None]
        index = [-1] * len(shaping)
        columns: list[int] = []
        column = 0
        for i, net in enumerate(shaping):
            if net is not None:
                index[i] = len(columns)
                columns.append(column)
                column += net.sizes[-1]
        self.n_columns = column
        self.tasks = np.arange(len(networks), dtype=np.int64)
        self.columns = np.array(columns, dtype=np.int64)
        self.slices = [None if k < 0 else slice(columns[k], columns[k] + networks[k].sizes[-1]) for k in index]
        fb_mode, fb_shaping, fb_net, sharpness, omega = 0, 0, 0, 1.0, 1.0
        if feedback is not None:
            fb_shaping = index[feedback.shaping_task]
            if fb_shaping < 0:
                raise TrajectoryError("the feedback net cannot read a constant task")
            fb_net = len(networks)
            networks.append(feedback.network)
            fb_mode = (FEEDBACK_ON | (FEEDBACK_VELOCITY if feedback.uses_velocity else 0)
                       | (FEEDBACK_RELAY_OUTPUT if feedback.relay_output else 0))
            sharpness, omega = feedback.sharpness, feedback.omega_rad_s
        self.packed = pack(networks)
        p = self.packed
        # the kernels' arguments after the state (and the step count and size): plant, networks, feedback
        self._head: tuple[float, float, float] = (-(w2 + 1.0), -w2, gain_kd)
        self._tail: tuple[Any, ...] = (p.params, p.nets, p.sizes, p.tanh, max(p.width, 2), fb_mode, fb_shaping, fb_net,
                      o_scale[0], o_scale[1], relay_c, sharpness, omega)

    def advance(self, state: NDArray[np.float64], n_steps: int, h: float) -> NDArray[np.float64]:
        """The state after ``n_steps`` RK4 steps of size h (a new array)."""
        out = state.copy()
        rk4_steps(out, n_steps, h, *self._head, *self._tail)
        return out

    def outputs(self, state: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        """(e, rows y, y', y'' of every shaping network side by side: (3, columns))."""
        out = np.empty((3, self.n_columns))
        e = shaping_outputs(state, self.tasks, self.columns, out, *self._head, *self._tail)
        return float(e), out


def warm_up() -> None:
    """Compile the kernels (or load them from the on-disk cache; a few seconds once, after an install or
    an edit of this file). ``make setup`` and the test session call it, the DNN on its first fused step."""
    rng = np.random.default_rng(0)
    w0, b0, w1, b1 = rng.normal(size=(3, 2)), rng.normal(size=3), rng.normal(size=(1, 3)), rng.normal(size=1)
    params = np.concatenate([w0.ravel(), b0, w1.ravel(), b1])
    nets = np.array([[0, 2, 0, 0]], dtype=np.int64)
    sizes, tanh = np.array([2, 3, 1], dtype=np.int64), np.array([1, 0], dtype=np.int64)
    state = np.array([-1.0, 0.0, 1.0])
    for fb_mode in (0, 1):  # the relay, the feedback net (one compilation serves every mode)
        rk4_steps(state, 1, 1e-3, -2.0, -1.0, 1.0, params, nets, sizes, tanh, 3, fb_mode, 0, 0, 1.0, 1.0, -25.0,
                  50.0, 1.0)
    out = np.zeros((3, 1))
    shaping_outputs(state, np.array([0], dtype=np.int64), np.array([0], dtype=np.int64), out, -2.0, -1.0, 1.0, params,
                    nets, sizes, tanh, 3, 1, 0, 0, 1.0, 1.0, -25.0, 50.0, 1.0)
