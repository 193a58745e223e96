"""The DNN's configuration: flat ROS 2 parameter keys -> a validated :class:`DnnSpec`.

Keys (``SPEC_PARAMS`` declares them, with defaults, for the node; ``*`` is a task name):

| key | default | meaning |
|---|---|---|
| ``oscillator.omega_rad_s`` | π | cycle frequency (rad/s) = the frequency of every task curve |
| ``oscillator.amplitude`` | 1.0 | x3 amplitude A (the shaping input is normalised by it) |
| ``oscillator.relay_d`` | 1.0 | relay level d (eq. 4.2; only K d matters) |
| ``oscillator.relay_sharpness`` | 50.0 | r of f*(z) = tanh(r z / 2), r >> 2 |
| ``oscillator.calibrate`` | true | calibrate plant ω and K on the simulated cycle (false: eq. 4.1 as printed) |
| ``oscillator.substep_s`` | 0.001 | largest RK4 substep (s); calibration and training use exactly this |
| ``feedback.enabled`` | true | close the loop with the feedback FFNN (false: the relay drives the RNN) |
| ``feedback.task`` | "" | shaping task the feedback net reads ("" = the first non-constant task) |
| ``feedback.hidden`` | [10] | hidden layer sizes of the feedback net |
| ``feedback.activation`` | tanh | hidden activation (tanh = MATLAB tansig, logsig), or one per layer: "tanh,logsig" |
| ``feedback.inputs`` | position_velocity | ``position`` (y) or ``position_velocity`` (y, y'/ω) |
| ``feedback.output`` | relay | ``relay``: e = f*(net), net ≈ w_RN x3; ``linear``: e = net ≈ f*(w_RN x3) (thesis) |
| ``feedback.tube`` | 0.3 | also train on relay transients from cycle states scaled by 1 ± tube (0: cycle only) |
| ``feedback.cycle_weight`` | 10.0 | loss weight of a cycle sample relative to an off-cycle (tube) one |
| ``feedback.switch_weight`` | 100.0 | relay output: samples weighted by 1 + switch_weight (f*'(z)/f*'(0))², z = w_RN x3 |
| ``training.seed`` | 0 | seed of the weight initialisation |
| ``training.method`` | lm | ``lm`` Levenberg-Marquardt or ``gd`` gradient descent with momentum |
| ``training.max_iterations`` | 200 | iterations per network |
| ``training.restarts`` | 1 | initialisations per network (seed, seed+1, ...); the lowest loss wins |
| ``training.samples_per_cycle`` | 400 | training samples on the settled cycle, uniform in time |
| ``training.rate_weight`` | 0.1 | weight of the velocity residuals (per radian of phase) in the shaping loss |
| ``training.acceleration_weight`` | 0.01 | weight of the acceleration residuals (per radian²) |
| ``training.learning_rate`` | 0.05 | ``gd`` only |
| ``tasks`` | [ee] | task names, in publishing order |
| ``task.*.curve`` | (required) | circle, figure_eight, sinusoid, constant, piecewise |
| ``task.*.hidden`` | [10] | hidden layer sizes of the shaping net |
| ``task.*.activation`` | tanh | hidden activation(s), as for the feedback net |
| ``task.*.phase_offset_rad`` | 0.0 | the curve is evaluated at θ + offset |
| ``task.*.center`` | [0, 0] | circle, figure_eight: centre (a third value is held constant) |
| ``task.*.diameter`` | 0.5 | circle (m) |
| ``task.*.direction`` | ccw | circle: ccw or cw |
| ``task.*.amplitude`` | [0.5, 0.5] | figure_eight: (ax, ay); sinusoid: per component (required) |
| ``task.*.mean`` | — | sinusoid: per component (required), value = mean + amplitude cos θ |
| ``task.*.value`` | — | constant (required) |
| ``task.*.keyframe_phases_rad`` | — | piecewise: K increasing phases in [0, 2π) (required) |
| ``task.*.keyframes`` | — | piecewise: K x n values, row-major (required) |
| ``task.*.gait_curve`` | — | gait: left_foot, right_foot or com (required; thesis 8.5.2, ``nd_trajectory.gait``) |
| ``gait.*`` | see GaitConfig | the walk of every gait curve (sizes, timing); with gait curves the oscillator |
|  |  | runs at π / ``gait.step_period_s`` (two steps per cycle), ``oscillator.omega_rad_s`` is ignored |

Keys outside these groups are ignored (the node validates its own); a key inside them that
is unknown, malformed, or not used by the task's curve raises ConfigError naming it.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from nd_common.errors import ConfigError
from nd_common.params import Param, Schema
from nd_trajectory.curves import (
    CURVE_KINDS,
    Circle,
    Constant,
    Curve,
    FigureEight,
    PiecewiseCurve,
    Sinusoid,
    curve_to_dict,
)
from nd_trajectory.dnn import FEEDBACK_INPUTS, FEEDBACK_OUTPUTS
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.ffnn import ACTIVATIONS
from nd_trajectory.fit import METHODS
from nd_trajectory.gait import GAIT_CURVES, GaitConfig, GaitCurve

_GAIT_DEFAULTS = GaitConfig()
GAIT_PARAMS: tuple[Param, ...] = (
    Param("gait.step_length_m", _GAIT_DEFAULTS.step_length_m, "gait: step length s (footsteps s apart in x)", minimum=0.0),
    Param("gait.swing_height_m", _GAIT_DEFAULTS.swing_height_m, "gait: swing-foot lift", minimum=0.0),
    Param("gait.foot_separation_m", _GAIT_DEFAULTS.foot_separation_m, "gait: lateral distance of the feet", minimum=0.0),
    Param("gait.step_period_s", _GAIT_DEFAULTS.step_period_s, "gait: time per step (the pace)", minimum=0.1),
    Param("gait.double_support_fraction", _GAIT_DEFAULTS.double_support_fraction,
          "gait: share of a step in double support (the COM shifts only then)", minimum=0.01, maximum=0.99),
    Param("gait.lift_fraction", _GAIT_DEFAULTS.lift_fraction, "gait: share of single support lifting the foot",
          minimum=0.01, maximum=0.98),
    Param("gait.lower_fraction", _GAIT_DEFAULTS.lower_fraction, "gait: share of single support lowering it",
          minimum=0.01, maximum=0.98),
    Param("gait.steps", _GAIT_DEFAULTS.steps, "gait: number of steps", minimum=0),
    Param("gait.first_support", _GAIT_DEFAULTS.first_support, "gait: first support foot (the front foot at the start)",
          choices=("left", "right")),
    Param("gait.com_height_m", _GAIT_DEFAULTS.com_height_m, "gait: COM height above the ground", minimum=0.1),
    Param("gait.com_offset_x_m", _GAIT_DEFAULTS.com_offset_x_m, "gait: COM target ahead of the sole centre"),
    Param("gait.ankle_height_m", _GAIT_DEFAULTS.ankle_height_m, "gait: foot link frame above the sole", minimum=0.0),
    Param("gait.sole_offset_x_m", _GAIT_DEFAULTS.sole_offset_x_m, "gait: sole centre ahead of the foot link frame"),
    Param("gait.arm_swing_gain", _GAIT_DEFAULTS.arm_swing_gain, "gait 2: hand x swing per unit of (x_rf - x_lf) / 2"),
    Param("gait.hand_offset_x_m", _GAIT_DEFAULTS.hand_offset_x_m, "gait 2: the hands' x ahead of the COM at rest"),
)


def gait_config(values: Mapping[str, Any]) -> GaitConfig:
    """The GaitConfig of flat ``gait.*`` keys (defaults for the others)."""
    fields = {p.name[len("gait."):]: p.coerce(p.name, values.get(p.name, p.default)) for p in GAIT_PARAMS}
    return GaitConfig.from_mapping(fields)


def _check_activation(text: str) -> str | None:
    bad = [name for name in text.split(",") if name.strip() not in ACTIVATIONS]
    return f"unknown activation(s) {bad}; known: {', '.join(ACTIVATIONS)}" if bad else None


HiddenSizes = tuple[int, ...]
"""A network's hidden layer sizes, input side first."""
Activations = tuple[str, ...]
"""A network's hidden activations, one per hidden layer."""


def _layers(prefix: str, get: Callable[[str], Any]) -> tuple[HiddenSizes, Activations]:
    """``<prefix>hidden`` (at least one layer) and ``<prefix>activation`` (one name, or one per layer)."""
    hidden = tuple(get(prefix + "hidden"))
    if not hidden:
        raise ConfigError(prefix + "hidden", "needs at least one hidden layer")
    names = tuple(name.strip() for name in get(prefix + "activation").split(","))
    if len(names) == 1:
        return hidden, names * len(hidden)
    if len(names) != len(hidden):
        raise ConfigError(prefix + "activation", f"gives {len(names)} activations for {len(hidden)} hidden layers")
    return hidden, names


SPEC_PARAMS: tuple[Param, ...] = (
    Param("oscillator.omega_rad_s", math.pi, "RNN cycle frequency (rad/s); every task curve has this period", minimum=1e-3),
    Param("oscillator.amplitude", 1.0, "x3 amplitude A of the cycle", minimum=1e-6),
    Param("oscillator.relay_d", 1.0, "relay output level d (eq. 4.2)", minimum=1e-9),
    Param("oscillator.relay_sharpness", 50.0, "r of f*(z) = tanh(r z / 2), r >> 2", minimum=2.0),
    Param("oscillator.calibrate", True, "calibrate plant omega and K on the simulated cycle (false: eq. 4.1 as printed)"),
    Param("oscillator.substep_s", 0.001, "largest RK4 substep (s)", minimum=1e-6, maximum=0.1),
    Param("feedback.enabled", True, "close the loop with the feedback FFNN instead of the relay"),
    Param("feedback.task", "", "shaping task the feedback FFNN reads ('' = first non-constant task)"),
    Param("feedback.hidden", [10], "hidden layer sizes of the feedback FFNN", kind="int[]", minimum=1),
    Param("feedback.activation", "tanh", "hidden activation(s) of the feedback FFNN: one, or one per layer ('tanh,logsig')",
          check=_check_activation),
    Param("feedback.inputs", "position_velocity", "feedback FFNN input: position or position_velocity", choices=FEEDBACK_INPUTS),
    Param("feedback.output", "relay", "relay: e = f*(net), net ~ w_RN x3; linear: e = net ~ f*(w_RN x3)",
          choices=FEEDBACK_OUTPUTS),
    Param("feedback.tube", 0.3, "off-cycle training states: relay transients from cycle states scaled by 1 +- tube",
          minimum=0.0, maximum=0.9),
    Param("feedback.cycle_weight", 10.0, "loss weight of a cycle sample relative to an off-cycle one", minimum=0.0),
    Param("feedback.switch_weight", 100.0, "relay output: extra loss weight (f*'(z)/f*'(0))² at the switch", minimum=0.0),
    Param("training.seed", 0, "seed of the weight initialisation", minimum=0),
    Param("training.method", "lm", "lm (Levenberg-Marquardt) or gd (gradient descent)", choices=METHODS),
    Param("training.max_iterations", 200, "training iterations per network", minimum=1),
    Param("training.restarts", 1, "initialisations per network; the lowest loss wins", minimum=1),
    Param("training.samples_per_cycle", 400, "training samples on the settled cycle", minimum=16),
    Param("training.rate_weight", 0.1, "weight of velocity residuals in the shaping loss", minimum=0.0),
    Param("training.acceleration_weight", 0.01, "weight of acceleration residuals in the shaping loss", minimum=0.0),
    Param("training.learning_rate", 0.05, "gradient-descent step size", minimum=0.0),
    Param("tasks", ["ee"], "task names, in publishing order", kind="str[]"),
    Param("task.*.curve", "circle", "task curve", choices=CURVE_KINDS),
    Param("task.*.hidden", [10], "hidden layer sizes of the shaping FFNN", kind="int[]", minimum=1),
    Param("task.*.activation", "tanh", "hidden activation(s) of the shaping FFNN: one, or one per layer",
          check=_check_activation),
    Param("task.*.phase_offset_rad", 0.0, "curve evaluated at phase + offset"),
    Param("task.*.center", [0.0, 0.0], "circle / figure_eight centre", kind="float[]"),
    Param("task.*.diameter", 0.5, "circle diameter (m)", minimum=0.0),
    Param("task.*.direction", "ccw", "circle direction", choices=("ccw", "cw")),
    Param("task.*.amplitude", [0.5, 0.5], "figure_eight (ax, ay) or sinusoid amplitude per component", kind="float[]"),
    Param("task.*.mean", [0.0], "sinusoid mean per component", kind="float[]"),
    Param("task.*.value", [0.0], "constant value", kind="float[]"),
    Param("task.*.keyframe_phases_rad", [0.0, 2.0, 4.0], "piecewise keyframe phases", kind="float[]"),
    Param("task.*.keyframes", [0.0, 0.0, 0.0], "piecewise keyframes, row-major", kind="float[]"),
    Param("task.*.gait_curve", "com", "gait curve: left_foot, right_foot or com", choices=GAIT_CURVES),
    *GAIT_PARAMS,
)

_SCHEMA = Schema("dnn", SPEC_PARAMS)
_GROUPS = ("oscillator.", "feedback.", "training.", "task.", "gait.")
_COMMON_TASK_KEYS = {"curve", "hidden", "activation", "phase_offset_rad"}
_CURVE_KEYS = {
    "circle": ({"center", "diameter", "direction"}, set()),
    "figure_eight": ({"center", "amplitude"}, set()),
    "sinusoid": ({"mean", "amplitude"}, {"mean", "amplitude"}),
    "constant": ({"value"}, {"value"}),
    "piecewise": ({"keyframe_phases_rad", "keyframes"}, {"keyframe_phases_rad", "keyframes"}),
    "gait": ({"gait_curve"}, {"gait_curve"}),
}  # (allowed, required)


@dataclass(frozen=True)
class OscillatorSpec:
    omega_rad_s: float
    amplitude: float
    relay_d: float
    relay_sharpness: float
    calibrate: bool
    substep_s: float


@dataclass(frozen=True)
class FeedbackSpec:
    enabled: bool
    task: str
    hidden: HiddenSizes
    activation: Activations
    inputs: str
    output: str
    tube: float
    cycle_weight: float
    switch_weight: float


@dataclass(frozen=True)
class TrainingSpec:
    seed: int
    method: str
    max_iterations: int
    restarts: int
    samples_per_cycle: int
    rate_weight: float
    acceleration_weight: float
    learning_rate: float


@dataclass(frozen=True)
class TaskSpec:
    name: str
    curve: Curve
    hidden: HiddenSizes
    activation: Activations


@dataclass(frozen=True)
class DnnSpec:
    """Everything that determines a trained DNN (and its cache key)."""

    oscillator: OscillatorSpec
    feedback: FeedbackSpec
    training: TrainingSpec
    tasks: tuple[TaskSpec, ...]
    gait: GaitConfig | None = None  # the walk of the gait curves (thesis 8.5.2), if any

    @classmethod
    def from_mapping(cls, params: Mapping[str, Any]) -> DnnSpec:
        """Parse flat dotted keys (ROS 2 parameter style); see the module docstring."""
        values: dict[str, Any] = {}
        for key, raw in params.items():
            if key != "tasks" and not key.startswith(_GROUPS):
                continue
            param = _SCHEMA.lookup(key)
            if param is None:
                raise ConfigError(key, "unknown DNN parameter")
            values[key] = param.coerce(key, raw)

        def get(key: str) -> Any:
            if key in values:
                return values[key]
            param = _SCHEMA.lookup(key)
            assert param is not None
            return param.coerce(key, param.default)

        names = list(get("tasks"))
        if not names:
            raise ConfigError("tasks", "needs at least one task name")
        if len(set(names)) != len(names):
            raise ConfigError("tasks", "task names must be unique", tasks=names)
        for name in names:
            if not name or "." in name:
                raise ConfigError("tasks", f"bad task name {name!r}")
        for key in values:
            if key.startswith("task.") and key.split(".")[1] not in names:
                raise ConfigError(key, "names a task that is not in 'tasks'", tasks=names)

        omega = get("oscillator.omega_rad_s")
        if any(values.get(f"task.{name}.curve") == "gait" for name in names):
            omega = gait_config(values).omega_rad_s
        osc = OscillatorSpec(omega, get("oscillator.amplitude"), get("oscillator.relay_d"),
                             get("oscillator.relay_sharpness"), get("oscillator.calibrate"), get("oscillator.substep_s"))
        training = TrainingSpec(get("training.seed"), get("training.method"), get("training.max_iterations"),
                                get("training.restarts"), get("training.samples_per_cycle"), get("training.rate_weight"),
                                get("training.acceleration_weight"), get("training.learning_rate"))
        tasks = tuple(_task_spec(name, values, get) for name in names)
        gait = next((t.curve.config for t in tasks if isinstance(t.curve, GaitCurve)), None)

        enabled = get("feedback.enabled")
        task = get("feedback.task")
        moving = [t.name for t in tasks if not t.curve.is_constant]
        if enabled:
            if not task:
                if not moving:
                    raise ConfigError("feedback.enabled", "feedback needs a non-constant task to read")
                task = moving[0]
            elif task not in names:
                raise ConfigError("feedback.task", f"{task!r} is not in 'tasks'", tasks=names)
            elif task not in moving:
                raise ConfigError("feedback.task", f"{task!r} is a constant task; the feedback needs a moving one")
        feedback = FeedbackSpec(enabled, task if enabled else "", *_layers("feedback.", get), get("feedback.inputs"),
                                get("feedback.output"), get("feedback.tube"), get("feedback.cycle_weight"),
                                get("feedback.switch_weight"))
        return cls(osc, feedback, training, tasks, gait)

    def to_dict(self) -> dict[str, Any]:
        """Canonical, JSON-able form (curves as their parameters)."""
        return {
            "oscillator": asdict(self.oscillator), "feedback": asdict(self.feedback), "training": asdict(self.training),
            "tasks": [{"name": t.name, "curve": curve_to_dict(t.curve), "hidden": list(t.hidden),
                       "activation": list(t.activation)} for t in self.tasks],
        }

    def digest(self, code_version: str) -> str:
        """Hash of the spec and the training code version: the cache key."""
        text = json.dumps({"spec": self.to_dict(), "code_version": code_version}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def task(self, name: str) -> TaskSpec:
        return next(t for t in self.tasks if t.name == name)


def _task_spec(name: str, values: Mapping[str, Any], get: Callable[[str], Any]) -> TaskSpec:
    prefix = f"task.{name}."
    kind_key = prefix + "curve"
    if kind_key not in values:
        raise ConfigError(kind_key, "is required (one of " + ", ".join(CURVE_KINDS) + ")")
    kind = values[kind_key]
    allowed, required = _CURVE_KEYS[kind]
    given = {key[len(prefix):] for key in values if key.startswith(prefix)}
    for sub in sorted(given - allowed - _COMMON_TASK_KEYS):
        raise ConfigError(prefix + sub, f"is not used by curve {kind!r} (it uses: {', '.join(sorted(allowed))})")
    for sub in sorted(required - given):
        raise ConfigError(prefix + sub, f"is required for curve {kind!r}")
    hidden, activation = _layers(prefix, get)
    offset = get(prefix + "phase_offset_rad")
    try:
        curve = _build_curve(kind, prefix, get, offset, values)
    except TrajectoryError as exc:
        raise ConfigError(prefix + "curve", exc.message, **exc.context) from exc
    return TaskSpec(name, curve, hidden, activation)


def _build_curve(kind: str, prefix: str, get: Callable[[str], Any], offset: float,
                 values: Mapping[str, Any] | None = None) -> Curve:
    if kind == "gait":
        try:
            return GaitCurve(gait_config(values or {}), get(prefix + "gait_curve"), offset)
        except TrajectoryError as exc:
            raise ConfigError("gait", exc.message, **exc.context) from exc
    if kind in ("circle", "figure_eight"):
        center = tuple(get(prefix + "center"))
        if len(center) not in (2, 3):
            raise ConfigError(prefix + "center", f"needs 2 or 3 values, got {len(center)}")
        if kind == "circle":
            diameter = get(prefix + "diameter")
            if diameter <= 0.0:
                raise ConfigError(prefix + "diameter", "must be positive")
            return Circle(center, diameter, 1 if get(prefix + "direction") == "ccw" else -1, offset)
        amplitude = tuple(get(prefix + "amplitude"))
        if len(amplitude) != 2:
            raise ConfigError(prefix + "amplitude", f"figure_eight needs 2 values (ax, ay), got {len(amplitude)}")
        return FigureEight(center, (amplitude[0], amplitude[1]), offset)
    if kind == "sinusoid":
        mean, amplitude = tuple(get(prefix + "mean")), tuple(get(prefix + "amplitude"))
        if not 1 <= len(mean) <= 3:
            raise ConfigError(prefix + "mean", f"needs 1-3 values, got {len(mean)}")
        if len(amplitude) != len(mean):
            raise ConfigError(prefix + "amplitude", f"needs {len(mean)} values like 'mean', got {len(amplitude)}")
        if not any(amplitude):
            raise ConfigError(prefix + "amplitude", "is all zero: use curve 'constant'")
        return Sinusoid(mean, amplitude, offset)
    if kind == "constant":
        value = tuple(get(prefix + "value"))
        if not 1 <= len(value) <= 6:  # a constant needs no network: a whole pose (position + rpy) is fine
            raise ConfigError(prefix + "value", f"needs 1-6 values, got {len(value)}")
        return Constant(value, offset)
    phases = np.asarray(get(prefix + "keyframe_phases_rad"), dtype=float)
    frames = np.asarray(get(prefix + "keyframes"), dtype=float)
    if phases.size < 3:
        raise ConfigError(prefix + "keyframe_phases_rad", "needs at least 3 phases")
    if frames.size == 0 or frames.size % phases.size or not 1 <= frames.size // phases.size <= 3:
        raise ConfigError(prefix + "keyframes", f"needs K x n values (K = {phases.size} phases, n = 1-3), got {frames.size}")
    try:
        return PiecewiseCurve(phases, frames.reshape(phases.size, -1), offset)
    except TrajectoryError as exc:
        raise ConfigError(prefix + "keyframe_phases_rad", exc.message, **exc.context) from exc
