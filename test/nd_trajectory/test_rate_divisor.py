"""The trajectory source at a divisor of the control rate (nd_trajectory.rate_divisor): stepped every
n-th tick over the time since its last step, its output carried forward exactly at constant
acceleration in between; divisor 1 is the source itself."""

import math

import numpy as np
import pytest

from nd_common.errors import ConfigError
from nd_common.extrapolation import constant_acceleration
from nd_tools.scenario import load_scenario
from nd_trajectory.dnn import DnnOutput
from nd_trajectory.rate_divisor import EveryNthTick, extrapolated
from nd_trajectory.sources import AnalyticSource
from nd_trajectory.spec import DnnSpec

SPEC = DnnSpec.from_mapping({"tasks": ["ee", "com"], "task.ee.curve": "circle", "task.ee.diameter": 0.5,
                             "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7],
                             "task.com.amplitude": [0.0, 0.0, 0.1]})


class Recorded(AnalyticSource):
    """The analytic source, recording the steps it is asked for."""

    def __init__(self, spec):
        super().__init__(spec)
        self.steps: list[float] = []

    def advance(self, dt_s):
        self.steps.append(dt_s)
        return super().advance(dt_s)


def run(divisor: int, ticks: int, dt_s: float = 1e-3):
    source = Recorded(SPEC)
    divided = EveryNthTick(source, divisor)
    outputs = [divided.start(0.25)] + [divided.advance(dt_s) for _ in range(ticks)]
    return source, divided, outputs


def test_divisor_one_is_the_source_itself():
    source, divided, outputs = run(1, 20)
    reference = AnalyticSource(SPEC)
    expected = [reference.start(0.25)] + [reference.advance(1e-3) for _ in range(20)]
    assert source.steps == [1e-3] * 20 and divided.extrapolated_ticks == 0
    for a, b in zip(outputs, expected, strict=True):
        assert a.time_s == b.time_s and a.phase_rad == b.phase_rad
        for name in a.tasks:
            assert all(x.tolist() == y.tolist() for x, y in zip(a.tasks[name], b.tasks[name], strict=True))


@pytest.mark.parametrize("divisor", [2, 3, 5])
def test_every_nth_tick_steps_and_the_others_extrapolate_exactly(divisor):
    ticks = 4 * divisor
    source, divided, outputs = run(divisor, ticks)
    assert source.steps == pytest.approx([divisor * 1e-3] * (ticks // divisor), rel=1e-12, abs=0.0)
    assert divided.extrapolated_ticks == ticks - ticks // divisor
    assert divided.statistics()["rate_divisor"] == divisor
    omega = SPEC.oscillator.omega_rad_s
    for k, output in enumerate(outputs):
        solved = outputs[k - k % divisor]
        if k % divisor == 0:
            continue
        h = sum([1e-3] * (k % divisor))  # the time since the solve, summed as the node's ticks are
        assert output.time_s == solved.time_s + h
        for name, (value, rate, acc) in output.tasks.items():
            expected = constant_acceleration(*solved.tasks[name], h)
            assert [value.tolist(), rate.tolist(), acc.tolist()] == [e.tolist() for e in expected]
        phase = (solved.phase_rad + omega * h) % (2 * math.pi)
        assert output.phase_rad == phase
        assert output.desired["ee"].tolist() == SPEC.tasks[0].curve.value_at(phase).tolist()
        assert output.oscillator_state is solved.oscillator_state  # nothing integrates the oscillator in between


def test_the_extrapolation_error_is_the_bound_of_constant_acceleration():
    """Against the exact curve at the same time: circle radius r at ω, |error| ≤ r ω³ h³ / 6 (h ≤ 4 ms)."""
    _, _, outputs = run(5, 50)
    truth = AnalyticSource(SPEC)
    worst = max(float(np.max(np.abs(o.tasks["ee"][0] - truth.start(o.time_s).tasks["ee"][0]))) for o in outputs)
    r, omega, h_max = 0.25, SPEC.oscillator.omega_rad_s, 4e-3
    assert 0.0 < worst <= r * omega**3 * h_max**3 / 6 * (1 + 1e-6)


def test_extrapolated_keeps_the_desired_without_a_curve_source():
    output = DnnOutput(1.0, {"a": (np.array([1.0]), np.array([2.0]), np.array([4.0]))}, np.zeros(3), 0.5, 0.5,
                       2 * math.pi - 0.001, {"a": np.array([9.0])})
    moved = extrapolated(output, 0.5, 0.004)
    assert moved.tasks["a"][0].tolist() == [1.0 + 1.0 + 0.5] and moved.tasks["a"][1].tolist() == [4.0]
    assert moved.phase_rad == pytest.approx(0.001) and moved.desired is output.desired and moved.time_s == 1.5


@pytest.mark.parametrize("scenario", ["atlas_walk_gait1", "three_link_linear"])
def test_walking_and_via_points_refuse_a_divided_rate(scenario):
    with pytest.raises(ConfigError) as caught:
        load_scenario(scenario, ["nd_trajectory.rate_divisor:=2"])
    assert caught.value.key == "nd_trajectory.rate_divisor"


def test_a_divided_rate_loads_and_is_checked():
    assert load_scenario("atlas_com", ["nd_trajectory.rate_divisor:=2"]).sections["nd_trajectory"]["rate_divisor"] == 2
    with pytest.raises(ConfigError) as caught:
        load_scenario("atlas_com", ["nd_trajectory.rate_divisor:=0"])
    assert caught.value.key == "nd_trajectory.rate_divisor"
