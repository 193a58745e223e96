"""The DNN end to end: shaping accuracy, the feedback loop, exact derivatives, storage, cache, determinism.

Acceptance numbers of issue 4 are printed (run with -s) and asserted.
"""

import math

import numpy as np
import pytest

from nd_trajectory import training
from nd_trajectory.dnn import DynamicNeuralNetwork
from nd_trajectory.limit_cycle import measure_cycles
from nd_trajectory.spec import DnnSpec
from nd_trajectory.training import build_dnn, load_or_train, summarise

SPECS = {
    "circle": {"tasks": ["ee"], "task.ee.curve": "circle", "task.ee.diameter": 0.5},
    "figure_eight": {"tasks": ["ee"], "task.ee.curve": "figure_eight"},
    "circle_2pi": {"oscillator.omega_rad_s": 2 * math.pi, "tasks": ["ee"], "task.ee.curve": "circle"},
    "com_z": {"oscillator.omega_rad_s": math.pi / 6, "oscillator.substep_s": 0.004, "tasks": ["com", "foot"],
              "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7], "task.com.amplitude": [0.0, 0.0, 0.1],
              "task.foot.curve": "constant", "task.foot.value": [0.0, -0.27, 0.0]},
}
# (relay-loop RMS, feedback RMS, feedback frequency tolerance) from the issue
LIMITS = {"circle": (3e-3, 3e-3, 5e-3), "figure_eight": (5e-3, 5e-3, 2e-2), "circle_2pi": (3e-3, 3e-3, 5e-3),
          "com_z": (3e-3, 3e-3, 5e-3)}
CYCLES = {"circle": 20, "figure_eight": 20, "circle_2pi": 20, "com_z": 3}


@pytest.fixture(scope="module")
def trained():
    return {name: build_dnn(DnnSpec.from_mapping(params), evaluation_cycles=0) for name, params in SPECS.items()}


def _run(dnn: DynamicNeuralNetwork, cycles: float):
    dnn.reset()
    return dnn.run(cycles * 2 * math.pi / dnn.cycle_omega_rad_s, dnn.substep_s)


def _moving_task(dnn):
    return next(t for t in dnn.tasks if t.network is not None)


@pytest.mark.parametrize("name", list(SPECS))
def test_shaping_alone_relay_loop(trained, name):
    dnn = trained[name][0].with_relay()
    outputs = _run(dnn, CYCLES[name])
    summary = summarise(dnn, outputs)
    task = _moving_task(dnn)
    rms = summary["tasks"][task.name]["position_rms"]
    # no drift: against the curve at the *time* phase ω t, first and last cycle alike
    times = np.array([o.time_s for o in outputs])
    values = np.array([o.tasks[task.name][0] for o in outputs])
    err = np.linalg.norm(values - task.curve.value(dnn.cycle_omega_rad_s * times), axis=1)
    per_cycle = len(outputs) // CYCLES[name]
    first, last = (float(np.sqrt(np.mean(err[s] ** 2))) for s in (slice(0, per_cycle), slice(-per_cycle, None)))
    acc = summary["tasks"][task.name]
    acc = summary["tasks"][task.name]
    print(f"\n{name} relay loop, {CYCLES[name]} cycles: RMS {rms * 1e3:.4f} mm (state phase); vs ω t: first cycle "
          f"{first * 1e3:.4f} mm, last {last * 1e3:.4f} mm; acceleration RMS "
          f"{acc['acceleration_rms']:.4f} m/s² (max {acc['acceleration_max']:.3f})")
    assert rms <= LIMITS[name][0]
    assert last <= LIMITS[name][0] and abs(last - first) < 1e-4
    assert abs(summary["frequency_error"]) < 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SPECS))
def test_feedback_loop_keeps_the_limit_cycle(trained, name):
    dnn = trained[name][0]
    assert dnn.feedback is not None
    outputs = _run(dnn, CYCLES[name])
    summary = summarise(dnn, outputs)
    task = _moving_task(dnn)
    rms = summary["tasks"][task.name]["position_rms"]
    meas = measure_cycles(np.array([o.time_s for o in outputs]), np.array([o.oscillator_state for o in outputs]))
    print(f"\n{name} feedback loop, {CYCLES[name]} cycles: RMS {rms * 1e3:.4f} mm, frequency {summary['frequency_error']:+.4%},"
          f" amplitude {summary['amplitude_error']:+.4%}, e RMS vs relay {summary['feedback_input_rms']:.2e}")
    assert meas.n_cycles >= CYCLES[name] - 1
    assert abs(summary["max_cycle_frequency_error"]) <= LIMITS[name][2]
    assert abs(meas.amplitudes[-1] / meas.amplitudes[0] - 1.0) < 1e-3  # neither decays nor grows
    assert rms <= LIMITS[name][1]


@pytest.mark.parametrize("name", ["circle", "figure_eight"])
def test_feedback_loop_recovers_from_a_perturbed_start(trained, name):
    dnn = trained[name][0]
    dnn.reset()
    dnn.state = 0.7 * dnn.state + np.array([0.0, 0.1, 0.0])
    period = 2 * math.pi / dnn.cycle_omega_rad_s
    outputs = dnn.run(8 * period, dnn.substep_s)
    tail = summarise(dnn, outputs[-round(3 * period / dnn.substep_s):])
    print(f"\n{name}: after 8 cycles from a perturbed start: frequency {tail['frequency_error']:+.4%}, "
          f"amplitude {tail['amplitude_error']:+.4%}")
    assert abs(tail["frequency_error"]) < 5e-3 and abs(tail["amplitude_error"]) < 1e-2


@pytest.mark.parametrize("name", ["circle", "figure_eight"])
def test_published_derivatives_match_finite_differences(trained, name):
    dnn = trained[name][0]
    dnn.reset()
    dt = 5e-4
    outputs = [dnn.output(), *dnn.run(1.0, dt)]
    task = _moving_task(dnn).name
    y = np.array([o.tasks[task][0] for o in outputs])
    yd = np.array([o.tasks[task][1] for o in outputs])
    ydd = np.array([o.tasks[task][2] for o in outputs])
    fd_rate = (y[2:] - y[:-2]) / (2 * dt)
    fd_acc = (yd[2:] - yd[:-2]) / (2 * dt)
    rate_err = np.max(np.abs(fd_rate - yd[1:-1])) / np.max(np.abs(yd))
    acc_err = np.max(np.abs(fd_acc - ydd[1:-1])) / np.max(np.abs(ydd))
    print(f"\n{name}: max relative difference to central differences: velocity {rate_err:.2e}, acceleration {acc_err:.2e}")
    assert rate_err < 1e-5 and acc_err < 1e-3


def test_step_with_several_substeps_equals_single_substeps(trained):
    dnn = trained["circle"][0]
    dnn.reset()
    a = dnn.step(2 * dnn.substep_s)
    dnn.reset()
    dnn.step(dnn.substep_s)
    b = dnn.step(dnn.substep_s)
    assert a.time_s == pytest.approx(b.time_s)
    assert np.allclose(a.oscillator_state, b.oscillator_state, rtol=0, atol=1e-12)


def test_output_contract(trained):
    dnn = trained["com_z"][0]
    dnn.reset()
    first = dnn.output()
    assert first.time_s == 0.0 and first.phase_rad == pytest.approx(0.0, abs=1e-6)
    out = dnn.step(0.01)
    assert out.time_s == pytest.approx(0.01)
    assert set(out.tasks) == {"com", "foot"} == set(out.desired)
    value, rate, acc = out.tasks["foot"]
    assert np.array_equal(value, [0.0, -0.27, 0.0]) and not rate.any() and not acc.any()
    value, rate, acc = out.tasks["com"]
    assert value.shape == rate.shape == acc.shape == (3,)
    assert value[2] == pytest.approx(0.8, abs=2e-3) and abs(value[0]) < 1e-3
    assert out.oscillator_state.shape == (3,) and -1.0 <= out.relay_input <= 1.0
    assert out.feedback_input == pytest.approx(out.relay_input, abs=0.05)


def test_dnn_npz_round_trip(trained, tmp_path):
    dnn = trained["figure_eight"][0]
    path = dnn.save(tmp_path / "dnn.npz")
    with np.load(path, allow_pickle=False) as data:
        assert "meta_json" in data.files
    loaded = DynamicNeuralNetwork.load(path)
    dnn.reset()
    a = dnn.run(0.2, 1e-3)
    b = loaded.run(0.2, 1e-3)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.oscillator_state, y.oscillator_state)
        assert np.array_equal(x.tasks["ee"][2], y.tasks["ee"][2])
        assert x.phase_rad == y.phase_rad and np.array_equal(x.desired["ee"], y.desired["ee"])


SMALL = {"tasks": ["ee"], "task.ee.curve": "figure_eight", "training.max_iterations": 25,
         "training.samples_per_cycle": 120, "oscillator.substep_s": 0.004}


def test_training_is_deterministic_for_a_seed():
    a, _ = build_dnn(DnnSpec.from_mapping(SMALL))
    b, _ = build_dnn(DnnSpec.from_mapping(SMALL))
    c, _ = build_dnn(DnnSpec.from_mapping({**SMALL, "training.seed": 1}))
    arrays_a, arrays_b, arrays_c = a.to_arrays(), b.to_arrays(), c.to_arrays()
    assert arrays_a.keys() == arrays_b.keys()
    for key in arrays_a:
        assert np.array_equal(arrays_a[key], arrays_b[key]), key
    assert not np.array_equal(arrays_a["task0.W0"], arrays_c["task0.W0"])


def test_load_or_train_caches_by_spec_hash(tmp_path, monkeypatch):
    spec = DnnSpec.from_mapping(SMALL)
    first = load_or_train(spec, tmp_path)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == [f"dnn-{spec.digest(training.TRAINING_CODE_VERSION)}.{ext}" for ext in ("json", "npz")]

    def no_training(_spec):
        raise AssertionError("should have loaded from the cache")

    monkeypatch.setattr(training, "build_dnn", no_training)
    again = load_or_train(spec, tmp_path)
    assert np.array_equal(first.to_arrays()["task0.W1"], again.to_arrays()["task0.W1"])
    with pytest.raises(AssertionError, match="cache"):
        load_or_train(DnnSpec.from_mapping({**SMALL, "training.seed": 3}), tmp_path)
