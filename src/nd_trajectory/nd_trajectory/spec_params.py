"""The DNN's parameters as frozen configuration records (:class:`DnnParams`, nested in the trajectory
node's configuration); :class:`~nd_trajectory.spec.DnnSpec` is parsed from them.

Keys (``SPEC_PARAMS`` derives from the records, with defaults, for the node; ``*`` is a task name):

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

A task group's keys are checked against its curve when the record is built from validated parameters
(``DnnParams.from_snapshot``): a task not in ``tasks``, a key the curve does not use or a missing
curve key raises ConfigError naming it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any, Self

from nd_common.config_records import ConfigRecord, named_groups, nested, setting
from nd_common.errors import ConfigError
from nd_common.params import Param
from nd_trajectory.curves import CURVE_KINDS
from nd_trajectory.dnn import FEEDBACK_INPUTS, FEEDBACK_OUTPUTS
from nd_trajectory.ffnn import ACTIVATIONS
from nd_trajectory.fit import METHODS
from nd_trajectory.gait import GAIT_CURVES, GaitConfig

_GAIT_DEFAULTS = GaitConfig()


def _check_activation(text: str) -> str | None:
    bad = [name for name in text.split(",") if name.strip() not in ACTIVATIONS]
    return f"unknown activation(s) {bad}; known: {', '.join(ACTIVATIONS)}" if bad else None


@dataclass(frozen=True)
class OscillatorParams(ConfigRecord):
    """``oscillator.*``: the RNN oscillator (``nd_trajectory.oscillator``)."""

    omega_rad_s: float = setting(math.pi, "RNN cycle frequency (rad/s); every task curve has this period", minimum=1e-3)
    amplitude: float = setting(1.0, "x3 amplitude A of the cycle", minimum=1e-6)
    relay_d: float = setting(1.0, "relay output level d (eq. 4.2)", minimum=1e-9)
    relay_sharpness: float = setting(50.0, "r of f*(z) = tanh(r z / 2), r >> 2", minimum=2.0)
    calibrate: bool = setting(True, "calibrate plant omega and K on the simulated cycle (false: eq. 4.1 as printed)")
    substep_s: float = setting(0.001, "largest RK4 substep (s)", minimum=1e-6, maximum=0.1)


@dataclass(frozen=True)
class FeedbackParams(ConfigRecord):
    """``feedback.*``: the feedback FFNN that closes the oscillator's loop."""

    enabled: bool = setting(True, "close the loop with the feedback FFNN instead of the relay")
    task: str = setting("", "shaping task the feedback FFNN reads ('' = first non-constant task)")
    hidden: tuple[int, ...] = setting([10], "hidden layer sizes of the feedback FFNN", kind="int[]", minimum=1)
    activation: str = setting("tanh", "hidden activation(s) of the feedback FFNN: one, or one per layer "
                              "('tanh,logsig')", check=_check_activation)
    inputs: str = setting("position_velocity", "feedback FFNN input: position or position_velocity",
                          choices=FEEDBACK_INPUTS)
    output: str = setting("relay", "relay: e = f*(net), net ~ w_RN x3; linear: e = net ~ f*(w_RN x3)",
                          choices=FEEDBACK_OUTPUTS)
    tube: float = setting(0.3, "off-cycle training states: relay transients from cycle states scaled by 1 +- tube",
                          minimum=0.0, maximum=0.9)
    cycle_weight: float = setting(10.0, "loss weight of a cycle sample relative to an off-cycle one", minimum=0.0)
    switch_weight: float = setting(100.0, "relay output: extra loss weight (f*'(z)/f*'(0))² at the switch",
                                   minimum=0.0)


@dataclass(frozen=True)
class TrainingParams(ConfigRecord):
    """``training.*``: how the networks are fitted (``nd_trajectory.fit``)."""

    seed: int = setting(0, "seed of the weight initialisation", minimum=0)
    method: str = setting("lm", "lm (Levenberg-Marquardt) or gd (gradient descent)", choices=METHODS)
    max_iterations: int = setting(200, "training iterations per network", minimum=1)
    restarts: int = setting(1, "initialisations per network; the lowest loss wins", minimum=1)
    samples_per_cycle: int = setting(400, "training samples on the settled cycle", minimum=16)
    rate_weight: float = setting(0.1, "weight of velocity residuals in the shaping loss", minimum=0.0)
    acceleration_weight: float = setting(0.01, "weight of acceleration residuals in the shaping loss", minimum=0.0)
    learning_rate: float = setting(0.05, "gradient-descent step size", minimum=0.0)


@dataclass(frozen=True)
class ShapingTaskParams(ConfigRecord):
    """``task.<name>.*``: one task's curve and its shaping FFNN (a curve's keys: ``CURVE_KEYS``)."""

    curve: str = setting("circle", "task curve", choices=CURVE_KINDS)
    hidden: tuple[int, ...] = setting([10], "hidden layer sizes of the shaping FFNN", kind="int[]", minimum=1)
    activation: str = setting("tanh", "hidden activation(s) of the shaping FFNN: one, or one per layer",
                              check=_check_activation)
    phase_offset_rad: float = setting(0.0, "curve evaluated at phase + offset")
    center: tuple[float, ...] = setting([0.0, 0.0], "circle / figure_eight centre", kind="float[]")
    diameter: float = setting(0.5, "circle diameter (m)", minimum=0.0)
    direction: str = setting("ccw", "circle direction", choices=("ccw", "cw"))
    amplitude: tuple[float, ...] = setting([0.5, 0.5], "figure_eight (ax, ay) or sinusoid amplitude per component",
                                           kind="float[]")
    mean: tuple[float, ...] = setting([0.0], "sinusoid mean per component", kind="float[]")
    value: tuple[float, ...] = setting([0.0], "constant value", kind="float[]")
    keyframe_phases_rad: tuple[float, ...] = setting([0.0, 2.0, 4.0], "piecewise keyframe phases", kind="float[]")
    keyframes: tuple[float, ...] = setting([0.0, 0.0, 0.0], "piecewise keyframes, row-major", kind="float[]")
    gait_curve: str = setting("com", "gait curve: left_foot, right_foot or com", choices=GAIT_CURVES)


@dataclass(frozen=True)
class GaitParams(ConfigRecord):
    """``gait.*``: the walk of every gait curve (thesis 8.5.2, :class:`~nd_trajectory.gait.GaitConfig`)."""

    step_length_m: float = setting(_GAIT_DEFAULTS.step_length_m, "gait: step length s (footsteps s apart in x)",
                                   minimum=0.0)
    swing_height_m: float = setting(_GAIT_DEFAULTS.swing_height_m, "gait: swing-foot lift", minimum=0.0)
    foot_separation_m: float = setting(_GAIT_DEFAULTS.foot_separation_m, "gait: lateral distance of the feet",
                                       minimum=0.0)
    step_period_s: float = setting(_GAIT_DEFAULTS.step_period_s, "gait: time per step (the pace)", minimum=0.1)
    double_support_fraction: float = setting(_GAIT_DEFAULTS.double_support_fraction,
                                             "gait: share of a step in double support (the COM shifts only then)",
                                             minimum=0.01, maximum=0.99)
    lift_fraction: float = setting(_GAIT_DEFAULTS.lift_fraction, "gait: share of single support lifting the foot",
                                   minimum=0.01, maximum=0.98)
    lower_fraction: float = setting(_GAIT_DEFAULTS.lower_fraction, "gait: share of single support lowering it",
                                    minimum=0.01, maximum=0.98)
    steps: int = setting(_GAIT_DEFAULTS.steps, "gait: number of steps", minimum=0)
    first_support: str = setting(_GAIT_DEFAULTS.first_support, "gait: first support foot (the front foot at the "
                                 "start)", choices=("left", "right"))
    com_height_m: float = setting(_GAIT_DEFAULTS.com_height_m, "gait: COM height above the ground", minimum=0.1)
    com_offset_x_m: float = setting(_GAIT_DEFAULTS.com_offset_x_m, "gait: COM target ahead of the sole centre")
    ankle_height_m: float = setting(_GAIT_DEFAULTS.ankle_height_m, "gait: foot link frame above the sole",
                                    minimum=0.0)
    sole_offset_x_m: float = setting(_GAIT_DEFAULTS.sole_offset_x_m, "gait: sole centre ahead of the foot link frame")
    arm_swing_gain: float = setting(_GAIT_DEFAULTS.arm_swing_gain, "gait 2: hand x swing per unit of "
                                    "(x_rf - x_lf) / 2")
    hand_offset_x_m: float = setting(_GAIT_DEFAULTS.hand_offset_x_m, "gait 2: the hands' x ahead of the COM at rest")
    com_model: str = setting(_GAIT_DEFAULTS.com_model, "gait: quasi_static (the COM over the support foot, thesis "
                             "8.5.2) or zmp_preview (the dynamic gait: the COM of ZMP preview control)",
                             choices=("quasi_static", "zmp_preview"))
    swing_profile: str = setting(_GAIT_DEFAULTS.swing_profile, "gait: lift_move_lower (thesis: lift, move, lower in "
                                 "turn) or arc (moved over the whole single support, lifted in a smooth bump)",
                                 choices=("lift_move_lower", "arc"))
    preview_s: float = setting(_GAIT_DEFAULTS.preview_s, "zmp_preview: preview horizon", minimum=0.01)
    preview_dt_s: float = setting(_GAIT_DEFAULTS.preview_dt_s, "zmp_preview: sample of the preview controller",
                                  minimum=1e-4)
    preview_jerk_weight: float = setting(_GAIT_DEFAULTS.preview_jerk_weight, "zmp_preview: the jerk's weight R "
                                         "against the ZMP error's 1", minimum=1e-12)
    lead_s: float = setting(_GAIT_DEFAULTS.lead_s, "zmp_preview: the COM starts moving this long before the first "
                            "step (the ZMP held between the feet)", minimum=0.0)
    settle_s: float = setting(_GAIT_DEFAULTS.settle_s, "zmp_preview: the gait clock runs on after the last step "
                              "while the COM comes to rest", minimum=0.0)

    def config(self) -> GaitConfig:
        """The walk (a TrajectoryError if its parts do not fit together, e.g. lift + lower >= 1)."""
        return GaitConfig.from_mapping(asdict(self))


#: The keys a task's curve uses beyond the common ones, and the ones it requires: (allowed, required).
COMMON_TASK_KEYS = frozenset({"curve", "hidden", "activation", "phase_offset_rad"})
CURVE_KEYS: Mapping[str, tuple[frozenset[str], frozenset[str]]] = {
    "circle": (frozenset({"center", "diameter", "direction"}), frozenset()),
    "figure_eight": (frozenset({"center", "amplitude"}), frozenset()),
    "sinusoid": (frozenset({"mean", "amplitude"}), frozenset({"mean", "amplitude"})),
    "constant": (frozenset({"value"}), frozenset({"value"})),
    "piecewise": (frozenset({"keyframe_phases_rad", "keyframes"}), frozenset({"keyframe_phases_rad", "keyframes"})),
    "gait": (frozenset({"gait_curve"}), frozenset({"gait_curve"})),
}


@dataclass(frozen=True)
class DnnParams(ConfigRecord):
    """Everything the DNN is built from: ``oscillator.*``, ``feedback.*``, ``training.*``, ``tasks``,
    ``task.<name>.*`` and ``gait.*``."""

    oscillator: OscillatorParams = nested(OscillatorParams)
    feedback: FeedbackParams = nested(FeedbackParams)
    training: TrainingParams = nested(TrainingParams)
    tasks: tuple[str, ...] = setting(["ee"], "task names, in publishing order", kind="str[]")
    task: Mapping[str, ShapingTaskParams] = named_groups(ShapingTaskParams)
    gait: GaitParams = nested(GaitParams)

    @classmethod
    def from_snapshot(cls, snapshot: Mapping[str, Any], prefix: str = "") -> Self:
        """The record of validated parameters, once ``tasks`` and the task groups' keys fit together
        (every listed task has a curve and the keys its curve needs, and no other task keys)."""
        _check_task_keys(snapshot, f"{prefix}." if prefix else "")
        return super().from_snapshot(snapshot, prefix)


def _check_task_keys(values: Mapping[str, Any], head: str) -> None:
    """``tasks`` (unique, non-empty names) and the ``task.<name>.*`` keys given for them (``head``: the
    record's key prefix with its dot, or "")."""
    names = list(values.get(head + "tasks", DnnParams.tasks))
    if not names:
        raise ConfigError(head + "tasks", "needs at least one task name")
    if len(set(names)) != len(names):
        raise ConfigError(head + "tasks", "task names must be unique", tasks=names)
    for name in names:
        if not name or "." in name:
            raise ConfigError(head + "tasks", f"bad task name {name!r}")
    keys = [key for key in values if key.startswith(head + "task.")]
    for key in keys:
        if key[len(head):].split(".")[1] not in names:
            raise ConfigError(key, "names a task that is not in 'tasks'", tasks=names)
    for name in names:
        prefix = f"{head}task.{name}."
        if prefix + "curve" not in values:
            raise ConfigError(prefix + "curve", "is required (one of " + ", ".join(CURVE_KINDS) + ")")
        kind = values[prefix + "curve"]
        allowed, required = CURVE_KEYS[kind]
        given = {key[len(prefix):] for key in keys if key.startswith(prefix)}
        for sub in sorted(given - allowed - COMMON_TASK_KEYS):
            raise ConfigError(prefix + sub, f"is not used by curve {kind!r} (it uses: {', '.join(sorted(allowed))})")
        for sub in sorted(required - given):
            raise ConfigError(prefix + sub, f"is required for curve {kind!r}")


#: The DNN's parameter declarations (derived from the records), as the node declares them.
SPEC_PARAMS: tuple[Param, ...] = DnnParams.params()
