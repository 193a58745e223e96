"""The fused DNN kernels (nd_trajectory.dnn_kernels) against the numpy reference (kernel numpy): the
same states, task values, rates, accelerations, inputs and phases over a few thousand steps, for
both feedback input kinds and output modes, two hidden layers with logsig, a constant task, several
substeps per step, and the relay loop (whose scalar RK4 is the same arithmetic: bit-identical)."""

import copy
import math

import numpy as np
import pytest

from nd_trajectory.dnn import DynamicNeuralNetwork
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.spec import DnnSpec
from nd_trajectory.training import build_dnn

SPECS = {
    "circle": {"tasks": ["ee"], "task.ee.curve": "circle", "task.ee.diameter": 0.5},
    "eight_two_layers": {"tasks": ["ee"], "task.ee.curve": "figure_eight", "task.ee.hidden": [15],
                         "feedback.hidden": [15, 8], "feedback.activation": "tanh,logsig"},
    "position_linear": {"tasks": ["ee"], "task.ee.curve": "circle", "task.ee.activation": "logsig",
                        "feedback.inputs": "position",
                        "feedback.output": "linear"},
    "com_and_constant": {"oscillator.omega_rad_s": math.pi / 6, "oscillator.substep_s": 0.004,
                         "tasks": ["foot", "com"], "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7],
                         "task.com.amplitude": [0.0, 0.0, 0.1], "task.foot.curve": "constant",
                         "task.foot.value": [0.0, -0.27, 0.0], "feedback.task": "com"},
}
STEPS = 3000
# The oscillator input e = tanh(r z / 2) of the feedback net, compared in the same state. In
# com_and_constant the trained feedback net weighs the COM's constant x and y (rounding noise of the
# shaping net, ~1e-17) by up to 3e5 in its first layer, and the relay's slope r/2 = 25 follows: the
# two kernels' last-bit differences in those inputs show as ~4e-10 in e (the states stay within 2e-13).
INPUT_TOLERANCE = {"com_and_constant": 2e-9}


@pytest.fixture(scope="module")
def trained():
    return {name: build_dnn(DnnSpec.from_mapping(params), evaluation_cycles=0)[0] for name, params in SPECS.items()}


def both(dnn: DynamicNeuralNetwork) -> tuple[DynamicNeuralNetwork, DynamicNeuralNetwork]:
    reference, fused = copy.deepcopy(dnn), copy.deepcopy(dnn)
    reference.kernel, fused.kernel = "numpy", "fused"
    return reference, fused


def relative(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(a)))))


def run_both(dnn: DynamicNeuralNetwork) -> dict[str, float]:
    """Worst relative differences over STEPS steps of 1 ms, every 7th of 9.5 ms (several substeps)."""
    reference, fused = both(dnn)
    worst = dict.fromkeys(("state", "tasks", "input", "relay", "phase", "desired"), 0.0)
    for k in range(STEPS):
        dt_s = 9.5e-3 if k % 7 == 0 else 1e-3
        a, b = reference.step(dt_s), fused.step(dt_s)
        assert a.time_s == b.time_s and a.tasks.keys() == b.tasks.keys()
        worst["state"] = max(worst["state"], relative(a.oscillator_state, b.oscillator_state))
        for name, values in a.tasks.items():
            for x, y in zip(values, b.tasks[name], strict=True):
                assert x.shape == y.shape
                worst["tasks"] = max(worst["tasks"], relative(x, y))
            worst["desired"] = max(worst["desired"], relative(a.desired[name], b.desired[name]))
        # e passes the relay's sharp switch (slope r/2 = 25): compared in the same state, the fused one
        worst["input"] = max(worst["input"], abs(reference.oscillator_input(b.oscillator_state) - b.feedback_input))
        worst["relay"] = max(worst["relay"], abs(a.relay_input - b.relay_input))
        phase = abs(a.phase_rad - b.phase_rad)
        worst["phase"] = max(worst["phase"], min(phase, 2 * math.pi - phase))
    return worst


@pytest.mark.parametrize("name", list(SPECS))
def test_fused_feedback_loop_matches_the_numpy_reference(trained, name):
    worst = run_both(trained[name])
    print(f"\n{name} feedback loop, worst relative difference: {worst}")
    assert trained[name].feedback is not None
    assert worst.pop("input") < INPUT_TOLERANCE.get(name, 1e-11)
    assert max(worst.values()) < 1e-11, worst


@pytest.mark.parametrize("name", list(SPECS))
def test_fused_relay_loop_matches_the_numpy_reference(trained, name):
    worst = run_both(trained[name].with_relay())
    assert worst["state"] == 0.0  # the relay RK4 is the same scalar arithmetic on both sides
    assert max(worst.values()) < 1e-12, worst


def test_outputs_at_the_start_match(trained):
    reference, fused = both(trained["com_and_constant"])
    a, b = reference.output(), fused.output()
    assert a.tasks["foot"][0].tolist() == b.tasks["foot"][0].tolist() == [0.0, -0.27, 0.0]
    assert not b.tasks["foot"][1].any() and not b.tasks["foot"][2].any()
    for x, y in zip(a.tasks["com"], b.tasks["com"], strict=True):
        assert relative(x, y) < 1e-13


def test_a_fused_step_differs_from_a_wrong_network(trained):
    """The comparison can fail: one changed weight in the fused copy shows in its outputs."""
    reference, fused = both(trained["circle"])
    net = fused.tasks[0].network
    net.weights[0][0, 0] += 1e-6
    fused.kernel = "fused"  # repack the changed network
    a, b = reference.step(1e-3), fused.step(1e-3)
    assert relative(a.tasks["ee"][0], b.tasks["ee"][0]) > 1e-9


def test_kernel_choice(trained):
    dnn = copy.deepcopy(trained["circle"])
    assert dnn.kernel == "fused"
    assert dnn.with_relay().kernel == "fused"
    dnn.kernel = "numpy"
    assert dnn.with_relay().kernel == "numpy"
    with pytest.raises(TrajectoryError, match="unknown DNN kernel"):
        dnn.kernel = "cuda"
