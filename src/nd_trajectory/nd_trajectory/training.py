"""Build a trained :class:`~nd_trajectory.dnn.DynamicNeuralNetwork` from a :class:`~nd_trajectory.spec.DnnSpec`.

1. Calibrate the oscillator and record its settled cycle (:func:`~nd_trajectory.limit_cycle.calibrate`).
2. Sample the cycle uniformly in time (``training.samples_per_cycle``); phase θ_i = ω t_i from the x3 peak.
   Shaping inputs o = N x with exact o', o'' from the state derivative under the relay.
3. Shaping nets (one per non-constant task): targets curve(θ_i), ω curve'(θ_i), ω² curve''(θ_i);
   loss = MSE of positions + rate_weight·(velocity/ω)² + acceleration_weight·(acceleration/ω²)².
4. Feedback net (ch. 4.2.1): inputs = the *learned* outputs of its task (and y'/ω), target w_RN x3
   (``relay`` output) or e_d = f*(w_RN x3) (``linear`` output), on the cycle samples and on relay-loop
   transients near the cycle (``feedback.tube``), so that off the cycle it acts like the relay and pulls
   the closed loop back. Weights: ``feedback.cycle_weight`` for cycle samples; in ``relay`` mode every
   sample also gets 1 + switch_weight (f*'(z)/f*'(0))²: the error in e is f*'(z) times the error in z,
   so the switch, where the timing of the cycle is decided, dominates the loss.
5. Evaluate: run the DNN for a few cycles and record frequency, amplitude and phase-aligned RMS.

``train`` writes ``dnn-<hash>.npz`` (weights, no pickle) and ``dnn-<hash>.json`` (the training
report) into a folder; ``load_or_train`` does the same through a cache folder keyed by the hash of
the spec and ``TRAINING_CODE_VERSION``.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.dnn import DnnOutput, DynamicNeuralNetwork, FeedbackNetwork, ShapingTask, feedback_features
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.ffnn import FeedForwardNetwork
from nd_trajectory.fit import FitResult, Samples, fit_network
from nd_trajectory.limit_cycle import Calibration, PhaseMap, calibrate, measure_cycles, shaping_input_matrix
from nd_trajectory.oscillator import relay_activation
from nd_trajectory.spec import DnnSpec
from nd_trajectory.spec_params import TrainingParams

TRAINING_CODE_VERSION = "1"  # bump when calibration, sampling or training changes the result
EVALUATION_CYCLES = 3


def cycle_samples(cal: Calibration, n_samples: int) -> dict[str, NDArray[np.float64]]:
    """Uniform-in-time samples of the settled cycle: state, its rate, phase, shaping input o, o', o''."""
    cycle, osc = cal.cycle, cal.oscillator
    idx = np.unique(np.round(np.linspace(0, len(cycle.times_s), n_samples, endpoint=False)).astype(int))
    states = cycle.states[idx]
    relay = np.array([osc.relay_input(x) for x in states])
    rates = np.array([osc.derivative(x, e) for x, e in zip(states, relay, strict=True)])
    n = shaping_input_matrix(cycle.amplitude, cycle.omega_rad_s)
    zeros = np.zeros(len(idx))
    return {
        "states": states, "relay_input": relay, "phases_rad": cycle.phases_rad[idx],
        "o": states @ n.T,
        "o_rate": np.c_[zeros, states[:, 0], states[:, 1]] @ n.T,  # x2' = x1, x3' = x2 (N ignores x1)
        "o_acc": np.c_[zeros, rates[:, 0], rates[:, 1]] @ n.T,  # x2'' = x1', x3'' = x1
    }


def tube_states(cal: Calibration, spread: float, n_samples: int, n_scales: int = 4, n_phases: int = 4) -> NDArray[np.float64]:
    """States near the cycle: relay-loop transients over one period from cycle states scaled by 1 ± spread
    (n_scales scales, n_phases start phases), n_samples in total. The feedback net learns the relay there too,
    so the closed loop is pulled back to the cycle like the relay loop (a net trained on the cycle alone
    extrapolates arbitrarily off it)."""
    cycle, osc = cal.cycle, cal.oscillator
    h = float(cycle.times_s[1] - cycle.times_s[0])
    scales = np.concatenate([np.linspace(1 - spread, 1, n_scales // 2, endpoint=False),
                             np.linspace(1 + spread, 1, n_scales - n_scales // 2, endpoint=False)])
    runs = len(scales) * n_phases
    per_run = max(n_samples // runs, 4)
    out = []
    for scale in scales:
        for j in range(n_phases):
            start = cycle.states[j * len(cycle.states) // n_phases] * scale
            states = osc.simulate_relay(start, len(cycle.states), h)
            out.append(states[np.linspace(0, len(states) - 1, per_run).astype(int)])
    return np.vstack(out)


def _fit_best(sizes: list[int], activation: tuple[str, ...], samples: Samples, training: TrainingParams, salt: int) -> FitResult:
    best: FitResult | None = None
    for restart in range(training.restarts):
        rng = np.random.default_rng([training.seed, salt, restart])
        net = FeedForwardNetwork.initialise(sizes, list(activation), rng)
        result = fit_network(net, samples, training.method, training.max_iterations, learning_rate=training.learning_rate)
        if best is None or result.losses[-1] < best.losses[-1]:
            best = result
    assert best is not None
    return best


def build_dnn(spec: DnnSpec, evaluation_cycles: float = EVALUATION_CYCLES) -> tuple[DynamicNeuralNetwork, dict[str, Any]]:
    """Calibrate, train every network and evaluate (``evaluation_cycles``, 0 to skip); returns the DNN and the
    training report."""
    started = time.perf_counter()
    o_spec, tr = spec.oscillator, spec.training
    cal = calibrate(o_spec.omega_rad_s, o_spec.amplitude, o_spec.relay_d, o_spec.relay_sharpness, o_spec.substep_s,
                    enabled=o_spec.calibrate)
    calibrated = time.perf_counter()
    data = cycle_samples(cal, tr.samples_per_cycle)
    omega = cal.cycle.omega_rad_s
    report: dict[str, Any] = {"code_version": TRAINING_CODE_VERSION, "spec": spec.to_dict(),
                              "calibration": cal.report(), "networks": {}}
    tasks: list[ShapingTask] = []
    for salt, task in enumerate(spec.tasks, start=1):
        if task.curve.is_constant:
            tasks.append(ShapingTask(task.name, task.curve, None))
            continue
        y, y_theta, y_theta2 = task.curve.evaluate(data["phases_rad"])
        samples = Samples(data["o"], y, data["o_rate"], data["o_acc"], omega * y_theta, omega**2 * y_theta2,
                          math.sqrt(tr.rate_weight) / omega, math.sqrt(tr.acceleration_weight) / omega**2)
        result = _fit_best([2, *task.hidden, y.shape[1]], task.activation, samples, tr, salt)
        report["networks"][f"task.{task.name}"] = result.report()
        tasks.append(ShapingTask(task.name, task.curve, result.network))

    feedback = None
    fb = spec.feedback
    if fb.enabled:
        shaping = next(t for t in tasks if t.name == fb.task)
        assert shaping.network is not None
        n = shaping_input_matrix(cal.cycle.amplitude, omega)
        states = data["states"]
        if fb.tube > 0.0:
            states = np.vstack([states, tube_states(cal, fb.tube, tr.samples_per_cycle)])
        zeros = np.zeros(len(states))
        jet = shaping.network.jet(states @ n.T, np.c_[zeros, states[:, 0], states[:, 1]] @ n.T)
        features = feedback_features(fb.inputs, jet.value, jet.rate, omega)
        w_rn_x3 = cal.oscillator.w_rn * states[:, 2]
        target = w_rn_x3 if fb.output == "relay" else relay_activation(w_rn_x3, o_spec.relay_sharpness)
        weights = np.ones(len(states))
        weights[: len(data["states"])] = fb.cycle_weight
        if fb.output == "relay":  # the e error is f*'(z) times the z error: weight the switch
            slope = 1.0 - np.tanh(0.5 * o_spec.relay_sharpness * w_rn_x3) ** 2
            weights *= 1.0 + fb.switch_weight * slope**2
        samples = Samples(features, target[:, None], weights=weights)
        result = _fit_best([features.shape[1], *fb.hidden, 1], fb.activation, samples, tr, salt=0)
        feedback = FeedbackNetwork(result.network, fb.task, fb.inputs, fb.output, o_spec.relay_sharpness, omega)
        learned = feedback.input(features)
        relay = relay_activation(w_rn_x3, o_spec.relay_sharpness)
        on_cycle = slice(0, len(data["states"]))
        entry = result.report()
        entry["samples"] = {"cycle": len(data["states"]), "tube": len(states) - len(data["states"])}
        entry["feedback_input_rms_cycle"] = float(np.sqrt(np.mean((learned[on_cycle] - relay[on_cycle]) ** 2)))
        entry["feedback_input_rms"] = float(np.sqrt(np.mean((learned - relay) ** 2)))
        report["networks"]["feedback"] = entry
    trained = time.perf_counter()

    info = {"spec_digest": spec.digest(TRAINING_CODE_VERSION), "code_version": TRAINING_CODE_VERSION}
    dnn = DynamicNeuralNetwork(cal.oscillator, o_spec.substep_s, cal.cycle.amplitude, omega, cal.cycle.initial_state,
                               PhaseMap.from_cycle(cal.cycle, shaping_input_matrix(cal.cycle.amplitude, omega)),
                               tasks, feedback, info)
    if evaluation_cycles > 0:
        report["evaluation"] = evaluate(dnn, evaluation_cycles)
    dnn.reset()
    report["timing_s"] = {"calibration": calibrated - started, "training": trained - calibrated,
                          "evaluation": time.perf_counter() - trained}
    return dnn, report


def evaluate(dnn: DynamicNeuralNetwork, cycles: float, dt_s: float | None = None) -> dict[str, Any]:
    """Run ``cycles`` periods from reset; cycle frequency/amplitude errors vs the calibrated cycle and the
    per-task RMS error against the desired curve at the state's phase (positions; rates and accelerations
    against ω curve' and ω² curve'' at that phase)."""
    dnn.reset()
    dt = dt_s or dnn.substep_s
    outputs = dnn.run(cycles * 2.0 * math.pi / dnn.cycle_omega_rad_s, dt)
    return summarise(dnn, outputs)


def summarise(dnn: DynamicNeuralNetwork, outputs: list[DnnOutput]) -> dict[str, Any]:
    times = np.array([o.time_s for o in outputs])
    states = np.array([o.oscillator_state for o in outputs])
    meas = measure_cycles(times, states)
    result: dict[str, Any] = {"duration_s": float(times[-1]) if len(times) else 0.0, "cycles": meas.n_cycles}
    if meas.n_cycles:
        result["frequency_error"] = float(2 * math.pi / np.mean(meas.periods_s) / dnn.cycle_omega_rad_s - 1.0)
        result["amplitude_error"] = float(np.mean(meas.amplitudes) / dnn.cycle_amplitude - 1.0)
        result["max_cycle_frequency_error"] = float(np.max(np.abs(2 * math.pi / meas.periods_s / dnn.cycle_omega_rad_s - 1)))
    omega = dnn.cycle_omega_rad_s
    phases = np.array([o.phase_rad for o in outputs])
    tasks = {}
    for task in dnn.tasks:
        value = np.array([o.tasks[task.name][0] for o in outputs])
        rate = np.array([o.tasks[task.name][1] for o in outputs])
        acc = np.array([o.tasks[task.name][2] for o in outputs])
        dv, d1, d2 = task.curve.evaluate(phases)
        err = np.linalg.norm(value - dv, axis=1)
        tasks[task.name] = {
            "position_rms": float(np.sqrt(np.mean(err**2))), "position_max": float(err.max()),
            "velocity_rms": float(np.sqrt(np.mean(np.sum((rate - omega * d1) ** 2, axis=1)))),
            "acceleration_rms": float(np.sqrt(np.mean(np.sum((acc - omega**2 * d2) ** 2, axis=1)))),
            "acceleration_max": float(np.max(np.linalg.norm(acc - omega**2 * d2, axis=1))),
        }
    result["tasks"] = tasks
    e = np.array([o.feedback_input for o in outputs])
    relay = np.array([o.relay_input for o in outputs])
    result["feedback_input_rms"] = float(np.sqrt(np.mean((e - relay) ** 2)))
    return result


def _paths(spec: DnnSpec, folder: Path) -> tuple[Path, Path]:
    digest = spec.digest(TRAINING_CODE_VERSION)
    return folder / f"dnn-{digest}.npz", folder / f"dnn-{digest}.json"


def train(spec: DnnSpec, out_dir: Path | str) -> Path:
    """Train (always) and write ``dnn-<hash>.npz`` + ``dnn-<hash>.json`` into ``out_dir``; returns the .npz path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    dnn, report = build_dnn(spec)
    npz, js = _paths(spec, out)
    dnn.save(npz)
    tmp = js.with_name(js.name + ".tmp")
    tmp.write_text(json.dumps(report, indent=2, default=float))
    tmp.replace(js)
    return npz


def load_or_train(spec: DnnSpec, cache_dir: Path | str,
                  warn: Callable[[str], object] | None = None) -> DynamicNeuralNetwork:
    """The cached DNN for this spec (and code version), training and caching it if missing; a cache
    file that cannot be read or does not match its content hash is never used: ``warn`` (default
    ``warnings.warn``) says so, and the network is trained again and the file replaced."""
    npz, _ = _paths(spec, Path(cache_dir))
    if npz.exists():
        try:
            return DynamicNeuralNetwork.load(npz)
        except TrajectoryError as error:
            (warn or _warn)(f"DNN cache entry rejected, training again: {error}")
    return DynamicNeuralNetwork.load(train(spec, cache_dir))


def _warn(message: str) -> None:
    warnings.warn(message, RuntimeWarning, stacklevel=3)
