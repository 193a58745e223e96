"""DNN spec: flat ROS-style keys, defaults, and ConfigError naming the bad key."""

import math

import pytest

from nd_common.errors import ConfigError
from nd_common.params import Schema
from nd_trajectory.config import TrajectoryConfig
from nd_trajectory.curves import Circle, FigureEight, PiecewiseCurve, Sinusoid
from nd_trajectory.spec import SPEC_PARAMS, DnnSpec

BASE = {"tasks": ["ee"], "task.ee.curve": "circle"}


def test_defaults_and_parsing():
    spec = DnnSpec.from_mapping(BASE)
    assert spec.oscillator.omega_rad_s == math.pi and spec.oscillator.calibrate
    assert spec.feedback.enabled and spec.feedback.task == "ee" and spec.feedback.output == "relay"
    (task,) = spec.tasks
    assert isinstance(task.curve, Circle) and task.curve.diameter == 0.5 and task.activation == ("tanh",)


def test_multi_task_spec_and_ignored_foreign_keys():
    spec = DnnSpec.from_mapping({
        "mode": "lockstep", "stats_path": "",  # the node's own keys are not the spec's business
        "oscillator.omega_rad_s": math.pi / 6, "tasks": ["com", "foot", "eight", "gait"],
        "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7], "task.com.amplitude": [0.0, 0.0, 0.1],
        "task.foot.curve": "constant", "task.foot.value": [0.0, -0.27, 0.0],
        "task.eight.curve": "figure_eight", "task.eight.hidden": [15],
        "task.gait.curve": "piecewise", "task.gait.keyframe_phases_rad": [0.0, 2.0, 4.0],
        "task.gait.keyframes": [0.0, 0.0, 0.1, 0.05, 0.0, 0.0],
        "feedback.hidden": [15, 8], "feedback.activation": "tanh,logsig",
    })
    assert [t.name for t in spec.tasks] == ["com", "foot", "eight", "gait"]
    assert isinstance(spec.task("com").curve, Sinusoid) and spec.task("foot").curve.is_constant
    assert isinstance(spec.task("eight").curve, FigureEight)
    gait = spec.task("gait").curve
    assert isinstance(gait, PiecewiseCurve) and gait.dimension == 2
    assert spec.feedback.task == "com" and spec.feedback.activation == ("tanh", "logsig")


def test_digest_changes_with_the_spec_and_the_code_version():
    a = DnnSpec.from_mapping(BASE)
    assert a.digest("1") == DnnSpec.from_mapping(dict(BASE)).digest("1")
    assert a.digest("1") != a.digest("2")
    assert a.digest("1") != DnnSpec.from_mapping({**BASE, "task.ee.diameter": 0.6}).digest("1")


@pytest.mark.parametrize("extra, key", [
    ({"oscillator.omega": 1.0}, "oscillator.omega"),
    ({"oscillator.omega_rad_s": -1.0}, "oscillator.omega_rad_s"),
    ({"oscillator.calibrate": "yes"}, "oscillator.calibrate"),
    ({"feedback.inputs": "everything"}, "feedback.inputs"),
    ({"feedback.activation": "relu"}, "feedback.activation"),
    ({"feedback.activation": "tanh,logsig"}, "feedback.activation"),  # 2 names, 1 hidden layer
    ({"feedback.task": "arm"}, "feedback.task"),
    ({"feedback.tube": 1.5}, "feedback.tube"),
    ({"training.method": "adam"}, "training.method"),
    ({"training.max_iterations": 0}, "training.max_iterations"),
    ({"task.ee.diameter": -0.5}, "task.ee.diameter"),
    ({"task.ee.center": [1.0]}, "task.ee.center"),
    ({"task.ee.hidden": [0]}, "task.ee.hidden"),
    ({"task.ee.mean": [0.0]}, "task.ee.mean"),  # not a circle key
    ({"task.ee.curve": "spiral"}, "task.ee.curve"),
    ({"task.arm.curve": "circle"}, "task.arm.curve"),  # task not listed
    ({"tasks": []}, "tasks"),
    ({"tasks": ["ee", "ee"]}, "tasks"),
])
def test_bad_key_raises_config_error_naming_it(extra, key):
    with pytest.raises(ConfigError) as info:
        DnnSpec.from_mapping({**BASE, **extra})
    assert info.value.key == key
    assert key in str(info.value)


@pytest.mark.parametrize("params, key", [
    ({"tasks": ["ee"]}, "task.ee.curve"),
    ({"tasks": ["com"], "task.com.curve": "sinusoid", "task.com.mean": [0.7]}, "task.com.amplitude"),
    ({"tasks": ["com"], "task.com.curve": "sinusoid", "task.com.mean": [0.7], "task.com.amplitude": [0.1, 0.0]},
     "task.com.amplitude"),
    ({"tasks": ["p"], "task.p.curve": "constant", "task.p.value": [1.0]}, "feedback.enabled"),
    ({"tasks": ["g"], "task.g.curve": "piecewise", "task.g.keyframe_phases_rad": [0.0, 3.0, 2.0],
      "task.g.keyframes": [0.0, 1.0, 2.0]}, "task.g.keyframe_phases_rad"),
    ({"tasks": ["g"], "task.g.curve": "piecewise", "task.g.keyframe_phases_rad": [0.0, 2.0, 4.0],
      "task.g.keyframes": [0.0, 1.0]}, "task.g.keyframes"),
])
def test_missing_or_inconsistent_curve_keys(params, key):
    with pytest.raises(ConfigError) as info:
        DnnSpec.from_mapping(params)
    assert info.value.key == key


def test_spec_params_form_a_node_schema():
    schema = Schema("nd_trajectory", SPEC_PARAMS)
    snapshot = schema.validate({**BASE, "task.ee.center": [1.2, 0.0], "oscillator.omega_rad_s": 2 * math.pi})
    spec = DnnSpec.from_mapping(snapshot)
    assert spec.oscillator.omega_rad_s == 2 * math.pi and spec.tasks[0].curve.center == (1.2, 0.0)
    with pytest.raises(ConfigError) as info:
        schema.validate({**BASE, "task.ee.centre": [0.0, 0.0]})
    assert info.value.key == "nd_trajectory.task.ee.centre"


# The cache keys of three specs as the flat-key parser computed them before the spec became records:
# trained networks are cached by this digest, so a change would silently retrain every cached network.
PINNED_DIGESTS = {
    "circle": (BASE, "8a0a642bce56918b"),
    "four_tasks": ({"oscillator.omega_rad_s": math.pi / 6, "tasks": ["com", "foot", "eight", "gait"],
                    "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7], "task.com.amplitude": [0.0, 0.0, 0.1],
                    "task.foot.curve": "constant", "task.foot.value": [0.0, -0.27, 0.0],
                    "task.eight.curve": "figure_eight", "task.eight.hidden": [15],
                    "task.gait.curve": "piecewise", "task.gait.keyframe_phases_rad": [0.0, 2.0, 4.0],
                    "task.gait.keyframes": [0.0, 0.0, 0.1, 0.05, 0.0, 0.0],
                    "feedback.hidden": [15, 8], "feedback.activation": "tanh,logsig", "training.seed": 3},
                   "7de77c55a3ac4b2c"),
    "walk": ({"tasks": ["left_foot", "com"], "task.left_foot.curve": "gait", "task.left_foot.gait_curve": "left_foot",
              "task.com.curve": "gait", "task.com.gait_curve": "com", "gait.step_period_s": 2.0, "gait.steps": 4},
             "0e0075c4807de901"),
}


@pytest.mark.parametrize("name", PINNED_DIGESTS)
def test_the_cache_key_is_unchanged(name):
    params, digest = PINNED_DIGESTS[name]
    assert DnnSpec.from_mapping(params).digest("1") == digest
    assert TrajectoryConfig.from_params(params).spec().digest("1") == digest  # the node's route


def test_the_node_config_holds_the_spec_as_records():
    config = TrajectoryConfig.from_params({**BASE, "oscillator.substep_s": 0.002, "feedback.hidden": [8, 4],
                                           "feedback.activation": "tanh,logsig", "task.ee.diameter": 0.4,
                                           "gait.steps": 3})
    dnn = config.dnn
    assert dnn.oscillator.substep_s == 0.002 and dnn.feedback.hidden == (8, 4) and dnn.tasks == ("ee",)
    assert dnn.task["ee"].diameter == 0.4 and dnn.task["ee"].direction == "ccw" and dnn.training.seed == 0
    assert config.gait().steps == 3 and config.spec().feedback.activation == ("tanh", "logsig")


@pytest.mark.parametrize("key, value", [
    ("oscillator.substep_s", 0.5),  # OscillatorParams
    ("feedback.tube", -0.1),  # FeedbackParams
    ("training.seed", 1.5),  # TrainingParams
    ("tasks", "ee"),  # DnnParams
    ("task.ee.direction", "up"),  # ShapingTaskParams
    ("gait.first_support", "middle"),  # GaitParams
])
def test_a_malformed_key_of_each_record_is_named(key, value):
    with pytest.raises(ConfigError) as info:
        TrajectoryConfig.from_params({**BASE, key: value})
    assert info.value.key == f"nd_trajectory.{key}"


@pytest.mark.parametrize("extra, key", [
    ({"task.ee.mean": [0.0]}, "task.ee.mean"),  # not a circle key
    ({"task.arm.curve": "circle"}, "task.arm.curve"),  # task not listed
    ({"tasks": ["ee", "com"]}, "task.com.curve"),  # a listed task without a curve
])
def test_the_node_config_checks_the_task_keys(extra, key):
    with pytest.raises(ConfigError) as info:
        TrajectoryConfig.from_params({**BASE, **extra})
    assert info.value.key == key
