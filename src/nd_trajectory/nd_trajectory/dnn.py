"""The dynamic neural network of thesis ch. 4: oscillator -> shaping FFNNs (-> feedback FFNN -> oscillator).

One relay-feedback RNN (:mod:`~nd_trajectory.oscillator`) drives one shaping network per task
(ch. 8: COM and feet share one RNN). The shaping input is the normalised state
o = (x3/A, x2/(Aω)) = N x of the settled cycle (amplitude A and frequency ω measured on it).

Exact derivatives (chain rule, no finite differences): with x' from the state derivative,
o' = N x' = (x2/A, x1/(Aω)) depends on the state only, o'' = N x'' = (x1/A, x1'/(Aω)), and each
task publishes y = g(o), y' = J(o) o', y'' = J(o) o'' + D²g(o)[o', o'].

Without feedback the oscillator input is the relay e = f*(w_RN x3). With the intelligent
feedback of ch. 4.2 a second FFNN *replaces* the relay: it reads the output of one shaping
task (``FeedbackNetwork.task``; its position, or position and velocity y'/ω) and returns e.
Its ``relay`` output mode computes e = f*(ẑ) with the net trained on ẑ ≈ w_RN x3 (the relay's
own sharp nonlinearity on a smooth learned map, so the switch stays sharp); ``linear`` is the
thesis's plain linear output trained on e_d = f*(w_RN x3) directly (a smooth net smears the
switch). Because the feedback net reads only state-dependent quantities (y and y' = J N x' do
not involve e), there is no algebraic loop.

The phase θ of an output (for the desired curve) is read from the state by
:class:`~nd_trajectory.limit_cycle.PhaseMap` (exact on the settled cycle), so desired-vs-learned
comparisons stay phase-aligned even when the feedback loop runs at a slightly different frequency.
"""

from __future__ import annotations

import hashlib
import json
import math
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.curves import Curve, curve_from_dict, curve_to_dict
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.ffnn import FeedForwardNetwork
from nd_trajectory.limit_cycle import PhaseMap, shaping_input_matrix
from nd_trajectory.oscillator import RelayOscillator, relay_activation

if TYPE_CHECKING:
    from nd_trajectory.dnn_kernels import FusedDnn

FEEDBACK_INPUTS = ("position", "position_velocity")
FEEDBACK_OUTPUTS = ("relay", "linear")
FILE_FORMAT = "nd_trajectory.dnn/1"
#: fused: the numba kernels of ``nd_trajectory.dnn_kernels`` (two calls per step); numpy: the methods of
#: this module (the reference the kernels are tested against).
KERNELS = ("fused", "numpy")


@dataclass
class DnnOutput:
    """The DNN at one instant: per task (value, rate, acceleration) in the task's coordinates."""

    time_s: float
    tasks: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]
    oscillator_state: NDArray[np.float64]
    feedback_input: float  # the e applied to the RNN (relay or feedback net)
    relay_input: float  # f*(w_RN x3): the feedback net's training target
    phase_rad: float
    desired: dict[str, NDArray[np.float64]] = field(default_factory=dict)


@dataclass
class ShapingTask:
    """One task: its desired curve and the network that learned it (None for a constant curve)."""

    name: str
    curve: Curve
    network: FeedForwardNetwork | None


def feedback_features(inputs: str, value: NDArray[np.float64], rate: NDArray[np.float64] | None,
                      omega_rad_s: float) -> NDArray[np.float64]:
    """Feedback net input from the task output: y (``position``) or (y, y'/ω) (``position_velocity``);
    (n,) or (N, n)."""
    if inputs == "position":
        return value
    if rate is None:
        raise TrajectoryError("velocity feedback inputs need the task rate")
    return np.concatenate([value, rate / omega_rad_s], axis=-1)


@dataclass
class FeedbackNetwork:
    """The intelligent feedback element g_e (ch. 4.2.1) and how its input and output are formed."""

    network: FeedForwardNetwork
    task: str
    inputs: str = "position"
    output: str = "relay"
    sharpness: float = 50.0  # r of f* in the relay output mode
    omega_rad_s: float = 1.0  # velocity inputs are y'/ω

    def __post_init__(self) -> None:
        if self.inputs not in FEEDBACK_INPUTS:
            raise TrajectoryError("unknown feedback inputs", inputs=self.inputs, known=FEEDBACK_INPUTS)
        if self.output not in FEEDBACK_OUTPUTS:
            raise TrajectoryError("unknown feedback output", output=self.output, known=FEEDBACK_OUTPUTS)

    @property
    def uses_velocity(self) -> bool:
        return self.inputs == "position_velocity"

    def features(self, value: NDArray[np.float64], rate: NDArray[np.float64] | None) -> NDArray[np.float64]:
        return feedback_features(self.inputs, value, rate, self.omega_rad_s)

    def raw(self, features: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.network.forward(features)[..., 0]

    def input(self, features: NDArray[np.float64]) -> NDArray[np.float64]:
        """e = f*(ẑ) (relay mode) or the net's output (linear mode)."""
        z = self.raw(features)
        return relay_activation(z, self.sharpness) if self.output == "relay" else z


HASH_KEY = "content_sha256"


def content_hash(arrays: dict[str, NDArray[np.float64]]) -> str:
    """SHA-256 over every array's name, dtype, shape and bytes, in name order."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}|{array.dtype.str}|{array.shape}|".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


class DynamicNeuralNetwork:
    """Oscillator + shaping nets (+ feedback net), stepped with RK4 at a fixed maximum substep."""

    def __init__(self, oscillator: RelayOscillator, substep_s: float, cycle_amplitude: float, cycle_omega_rad_s: float,
                 initial_state: NDArray[np.float64], phase_map: PhaseMap, tasks: list[ShapingTask],
                 feedback: FeedbackNetwork | None = None, info: dict[str, Any] | None = None,
                 kernel: str = "fused") -> None:
        if substep_s <= 0:
            raise TrajectoryError("substep must be positive", substep_s=substep_s)
        names = [t.name for t in tasks]
        if len(set(names)) != len(names):
            raise TrajectoryError("duplicate task names", tasks=names)
        if feedback is not None and feedback.task not in names:
            raise TrajectoryError("feedback reads an unknown task", task=feedback.task, tasks=names)
        self.oscillator = oscillator
        self.substep_s = float(substep_s)
        self.cycle_amplitude = float(cycle_amplitude)
        self.cycle_omega_rad_s = float(cycle_omega_rad_s)
        self.initial_state = np.array(initial_state, dtype=float)
        self.phase_map = phase_map
        self.tasks = list(tasks)
        self.feedback = feedback
        self.info = dict(info or {})
        self.input_matrix = shaping_input_matrix(self.cycle_amplitude, self.cycle_omega_rad_s)
        self._o_scale = (float(self.input_matrix[0, 2]), float(self.input_matrix[1, 1]))
        self._feedback_net = None
        if feedback is not None:
            task = next(t for t in tasks if t.name == feedback.task)
            if task.network is None:
                raise TrajectoryError("feedback cannot read a constant task", task=task.name)
            self._feedback_net = task.network
        self.kernel = kernel
        self.reset()

    @property
    def kernel(self) -> str:
        """One of KERNELS: how ``step`` and ``output`` compute (the same equations either way)."""
        return self._kernel

    @kernel.setter
    def kernel(self, kernel: str) -> None:
        if kernel not in KERNELS:
            raise TrajectoryError("unknown DNN kernel", kernel=kernel, known=KERNELS)
        self._kernel = kernel
        self._fused = self._fused_kernels() if kernel == "fused" else None

    def _fused_kernels(self) -> FusedDnn:
        from nd_trajectory import dnn_kernels  # numba: compiled once, then loaded from its on-disk cache

        dnn_kernels.warm_up()
        fb, layout = self.feedback, None
        if fb is not None:
            index = [t.name for t in self.tasks].index(fb.task)
            layout = dnn_kernels.FeedbackLayout(fb.network, index, fb.uses_velocity, fb.output == "relay",
                                                fb.sharpness, fb.omega_rad_s)
        osc = self.oscillator
        return dnn_kernels.FusedDnn(osc.omega_plant_rad_s, osc.gain_k * osc.relay_d,
                                    0.5 * osc.sharpness * osc.w_rn, self._o_scale, [t.network for t in self.tasks],
                                    layout)

    # ----------------------------------------------------------------- simulation
    def reset(self) -> None:
        """Back to the initial state (on the settled cycle at θ = 0) and t = 0."""
        self.state = self.initial_state.copy()
        self.time_s = 0.0

    def shaping_input(self, state: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """o = N x and o' = N x' (x' without the input term: x3' = x2, x2' = x1)."""
        a, b = self._o_scale
        return np.array([a * state[2], b * state[1]]), np.array([a * state[1], b * state[0]])

    def oscillator_input(self, state: NDArray[np.float64]) -> float:
        """e applied to the RNN in this state: the relay, or the feedback net on the shaping output."""
        fb = self.feedback
        if fb is None:
            return self.oscillator.relay_input(state)
        net = self._feedback_net
        assert net is not None
        o, o_rate = self.shaping_input(state)
        if fb.uses_velocity:
            value, rate = net.jet1_rate(o, o_rate)
            features = np.concatenate((value, rate / fb.omega_rad_s))
        else:
            features = net.forward(o)
        z = float(fb.network.forward(features)[0])
        return math.tanh(0.5 * fb.sharpness * z) if fb.output == "relay" else z

    def step(self, dt_s: float) -> DnnOutput:
        """Advance by dt_s (ceil(dt/substep) equal RK4 substeps) and return the output at the new time."""
        if not dt_s > 0.0:
            raise TrajectoryError("step needs a positive dt", dt_s=dt_s)
        n = max(1, math.ceil(dt_s / self.substep_s - 1e-9))
        h = dt_s / n
        state = self.state
        if self._fused is not None:
            state = self._fused.advance(state, n, h)
        elif self.feedback is None:
            state = self.oscillator.simulate_relay(state, n, h)[-1]
        else:
            for _ in range(n):
                state = self.oscillator.rk4_step(state, h, self.oscillator_input)
        self.state = state
        self.time_s += dt_s
        return self.output()

    def output(self) -> DnnOutput:
        """Tasks with exact rates and accelerations at the current state."""
        if self._fused is not None:
            return self._fused_output()
        state = self.state
        e = self.oscillator_input(state)
        x_rate = self.oscillator.derivative(state, e)
        o, o_rate = self.shaping_input(state)
        o_acc = np.array([self._o_scale[0] * x_rate[1], self._o_scale[1] * x_rate[0]])
        phase = self.phase_map.phase(o)
        tasks: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]] = {}
        for task in self.tasks:
            if task.network is None:
                value = task.curve.value_at(0.0)
                tasks[task.name] = (value, np.zeros_like(value), np.zeros_like(value))
            else:
                tasks[task.name] = task.network.jet1(o, o_rate, o_acc)
        return DnnOutput(self.time_s, tasks, state.copy(), e, self.oscillator.relay_input(state), phase,
                         self.desired_at(phase))

    def desired_at(self, phase_rad: float) -> dict[str, NDArray[np.float64]]:
        """Each task's desired curve at a phase (an output's ``desired``)."""
        return {task.name: task.curve.value_at(phase_rad) for task in self.tasks}

    def _fused_output(self) -> DnnOutput:
        """:meth:`output` from the fused kernel's rows y, y', y'' of all shaping networks."""
        state, fused = self.state, self._fused
        assert fused is not None
        e, jets = fused.outputs(state)
        a, b = self._o_scale
        phase = self.phase_map.phase(np.array([a * state[2], b * state[1]]))
        tasks: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]] = {}
        for task, columns in zip(self.tasks, fused.slices, strict=True):
            if columns is None:
                value = task.curve.value_at(0.0)
                tasks[task.name] = (value, np.zeros_like(value), np.zeros_like(value))
            else:
                tasks[task.name] = (jets[0, columns], jets[1, columns], jets[2, columns])
        return DnnOutput(self.time_s, tasks, state.copy(), e, self.oscillator.relay_input(state), phase,
                         self.desired_at(phase))

    def with_relay(self) -> DynamicNeuralNetwork:
        """The same oscillator and shaping nets driven by the relay (the open-loop DNN of ch. 4.1)."""
        return DynamicNeuralNetwork(self.oscillator, self.substep_s, self.cycle_amplitude, self.cycle_omega_rad_s,
                                    self.initial_state, self.phase_map, self.tasks, None, self.info, self.kernel)

    def run(self, duration_s: float, dt_s: float) -> list[DnnOutput]:
        """Step for ``duration_s`` from the current state; the outputs after each step."""
        return [self.step(dt_s) for _ in range(round(duration_s / dt_s))]

    # ----------------------------------------------------------------- storage (.npz, no pickle)
    def to_arrays(self) -> dict[str, NDArray[np.float64]]:
        osc = self.oscillator
        meta = {
            "format": FILE_FORMAT,
            "oscillator": {"omega_plant_rad_s": osc.omega_plant_rad_s, "gain_k": osc.gain_k, "relay_d": osc.relay_d,
                           "sharpness": osc.sharpness, "w_rn": osc.w_rn},
            "substep_s": self.substep_s, "cycle_amplitude": self.cycle_amplitude,
            "cycle_omega_rad_s": self.cycle_omega_rad_s,
            "tasks": [{"name": t.name, "curve": curve_to_dict(t.curve), "has_network": t.network is not None}
                      for t in self.tasks],
            "feedback": None if self.feedback is None else {
                "task": self.feedback.task, "inputs": self.feedback.inputs, "output": self.feedback.output,
                "sharpness": self.feedback.sharpness, "omega_rad_s": self.feedback.omega_rad_s},
            "info": self.info,
        }
        arrays = {"meta_json": np.array(json.dumps(meta)), "initial_state": self.initial_state,
                  "phase_grid_rad": self.phase_map.grid_rad, "phase_correction_rad": self.phase_map.correction_rad}
        for i, task in enumerate(self.tasks):
            if task.network is not None:
                arrays.update(task.network.to_arrays(f"task{i}."))
        if self.feedback is not None:
            arrays.update(self.feedback.network.to_arrays("feedback."))
        return arrays

    @classmethod
    def from_arrays(cls, arrays: dict[str, NDArray[np.float64]]) -> DynamicNeuralNetwork:
        try:
            meta = json.loads(str(arrays["meta_json"]))
        except (KeyError, ValueError) as exc:
            raise TrajectoryError("not a DNN file (no readable meta_json)") from exc
        if meta.get("format") != FILE_FORMAT:
            raise TrajectoryError("unsupported DNN file format", format=meta.get("format"), expected=FILE_FORMAT)
        o = meta["oscillator"]
        osc = RelayOscillator(o["omega_plant_rad_s"], o["gain_k"], o["relay_d"], o["sharpness"], o["w_rn"])
        tasks = [ShapingTask(t["name"], curve_from_dict(t["curve"]),
                             FeedForwardNetwork.from_arrays(arrays, f"task{i}.") if t["has_network"] else None)
                 for i, t in enumerate(meta["tasks"])]
        fb = meta["feedback"]
        feedback = None if fb is None else FeedbackNetwork(
            FeedForwardNetwork.from_arrays(arrays, "feedback."), fb["task"], fb["inputs"], fb["output"],
            fb["sharpness"], fb["omega_rad_s"])
        return cls(osc, meta["substep_s"], meta["cycle_amplitude"], meta["cycle_omega_rad_s"], arrays["initial_state"],
                   PhaseMap(arrays["phase_grid_rad"], arrays["phase_correction_rad"]), tasks, feedback, meta["info"])

    def save(self, path: Path | str) -> Path:
        """Write the DNN as an .npz (numbers and a JSON string; loads without pickle), with the SHA-256
        of its arrays in ``content_sha256`` so a damaged or altered file is detected on load."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp.npz")
        arrays = self.to_arrays()
        np.savez(tmp, allow_pickle=False, **arrays, **{HASH_KEY: np.array(content_hash(arrays))})
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: Path | str) -> DynamicNeuralNetwork:
        """Read a file written by ``save``: no pickle, and its arrays must match their stored hash."""
        try:
            with np.load(Path(path), allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as exc:
            raise TrajectoryError("cannot read DNN file", path=str(path), reason=str(exc)) from exc
        stored = arrays.pop(HASH_KEY, None)
        if stored is None:
            raise TrajectoryError("DNN file has no content hash (written by an older version)", path=str(path))
        if stored.shape != () or str(stored) != content_hash(arrays):
            raise TrajectoryError("DNN file does not match its content hash (damaged or altered)", path=str(path))
        try:
            return cls.from_arrays(arrays)
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise TrajectoryError("DNN file is not a valid network", path=str(path), reason=str(exc)) from exc
