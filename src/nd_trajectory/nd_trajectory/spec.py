"""The DNN's spec (:class:`DnnSpec`: everything that determines a trained network, and its cache key),
parsed once from the validated :class:`~nd_trajectory.spec_params.DnnParams` record (the keys, their
defaults and the key checks are ``nd_trajectory.spec_params``'s).

``DnnSpec.from_mapping`` takes flat ROS 2 parameter keys: keys outside the DNN's groups are ignored (the
node validates its own); a key inside them that is unknown, malformed, or not used by the task's curve
raises ConfigError naming it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from nd_common.errors import ConfigError
from nd_common.params import Schema
from nd_trajectory.curves import (
    Circle,
    Constant,
    Curve,
    FigureEight,
    PiecewiseCurve,
    Sinusoid,
    curve_to_dict,
)
from nd_trajectory.errors import TrajectoryError
from nd_trajectory.gait import GaitConfig, GaitCurve
from nd_trajectory.spec_params import (
    SPEC_PARAMS,
    DnnParams,
    FeedbackParams,
    GaitParams,
    OscillatorParams,
    ShapingTaskParams,
    TrainingParams,
)

__all__ = ["SPEC_PARAMS", "DnnParams", "DnnSpec", "FeedbackSpec", "TaskSpec"]

HiddenSizes = tuple[int, ...]
"""A network's hidden layer sizes, input side first."""
Activations = tuple[str, ...]
"""A network's hidden activations, one per hidden layer."""

_SCHEMA = Schema("dnn", SPEC_PARAMS)
_GROUPS = ("oscillator.", "feedback.", "training.", "task.", "gait.")


def _layers(prefix: str, hidden: HiddenSizes, activation: str) -> tuple[HiddenSizes, Activations]:
    """``<prefix>hidden`` (at least one layer) and ``<prefix>activation`` (one name, or one per layer)."""
    if not hidden:
        raise ConfigError(prefix + "hidden", "needs at least one hidden layer")
    names = tuple(name.strip() for name in activation.split(","))
    if len(names) == 1:
        return hidden, names * len(hidden)
    if len(names) != len(hidden):
        raise ConfigError(prefix + "activation", f"gives {len(names)} activations for {len(hidden)} hidden layers")
    return hidden, names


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
class TaskSpec:
    name: str
    curve: Curve
    hidden: HiddenSizes
    activation: Activations


@dataclass(frozen=True)
class DnnSpec:
    """Everything that determines a trained DNN (and its cache key)."""

    oscillator: OscillatorParams  # omega_rad_s: pi / gait.step_period_s with gait curves
    feedback: FeedbackSpec
    training: TrainingParams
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
        return cls.from_params(DnnParams.from_params(values))

    @classmethod
    def from_params(cls, params: DnnParams) -> DnnSpec:
        """The spec of the DNN's record (its keys already checked against the curves)."""
        omega = params.oscillator.omega_rad_s
        if any(params.task[name].curve == "gait" for name in params.tasks):
            omega = params.gait.config().omega_rad_s
        oscillator = dataclasses.replace(params.oscillator, omega_rad_s=omega)
        tasks = tuple(_task_spec(name, params.task[name], params.gait) for name in params.tasks)
        gait = next((t.curve.config for t in tasks if isinstance(t.curve, GaitCurve)), None)
        return cls(oscillator, _feedback_spec(params.feedback, tasks), params.training, tasks, gait)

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


def _feedback_spec(params: FeedbackParams, tasks: tuple[TaskSpec, ...]) -> FeedbackSpec:
    """The feedback net's spec: the task it reads ('' = the first moving one) and its layers."""
    names = [t.name for t in tasks]
    moving = [t.name for t in tasks if not t.curve.is_constant]
    task = params.task
    if params.enabled:
        if not task:
            if not moving:
                raise ConfigError("feedback.enabled", "feedback needs a non-constant task to read")
            task = moving[0]
        elif task not in names:
            raise ConfigError("feedback.task", f"{task!r} is not in 'tasks'", tasks=names)
        elif task not in moving:
            raise ConfigError("feedback.task", f"{task!r} is a constant task; the feedback needs a moving one")
    return FeedbackSpec(params.enabled, task if params.enabled else "", *_layers("feedback.", params.hidden,
                                                                                  params.activation),
                        params.inputs, params.output, params.tube, params.cycle_weight, params.switch_weight)


def _task_spec(name: str, params: ShapingTaskParams, gait: GaitParams) -> TaskSpec:
    prefix = f"task.{name}."
    hidden, activation = _layers(prefix, params.hidden, params.activation)
    try:
        curve = _build_curve(prefix, params, gait)
    except TrajectoryError as exc:
        raise ConfigError(prefix + "curve", exc.message, **exc.context) from exc
    return TaskSpec(name, curve, hidden, activation)


def _build_curve(prefix: str, params: ShapingTaskParams, gait: GaitParams) -> Curve:
    kind, offset = params.curve, params.phase_offset_rad
    if kind == "gait":
        try:
            return GaitCurve(gait.config(), params.gait_curve, offset)
        except TrajectoryError as exc:
            raise ConfigError("gait", exc.message, **exc.context) from exc
    if kind in ("circle", "figure_eight"):
        center = params.center
        if len(center) not in (2, 3):
            raise ConfigError(prefix + "center", f"needs 2 or 3 values, got {len(center)}")
        if kind == "circle":
            if params.diameter <= 0.0:
                raise ConfigError(prefix + "diameter", "must be positive")
            return Circle(center, params.diameter, 1 if params.direction == "ccw" else -1, offset)
        amplitude = params.amplitude
        if len(amplitude) != 2:
            raise ConfigError(prefix + "amplitude", f"figure_eight needs 2 values (ax, ay), got {len(amplitude)}")
        return FigureEight(center, (amplitude[0], amplitude[1]), offset)
    if kind == "sinusoid":
        mean, amplitude = params.mean, params.amplitude
        if not 1 <= len(mean) <= 3:
            raise ConfigError(prefix + "mean", f"needs 1-3 values, got {len(mean)}")
        if len(amplitude) != len(mean):
            raise ConfigError(prefix + "amplitude", f"needs {len(mean)} values like 'mean', got {len(amplitude)}")
        if not any(amplitude):
            raise ConfigError(prefix + "amplitude", "is all zero: use curve 'constant'")
        return Sinusoid(mean, amplitude, offset)
    if kind == "constant":
        value = params.value
        if not 1 <= len(value) <= 6:  # a constant needs no network: a whole pose (position + rpy) is fine
            raise ConfigError(prefix + "value", f"needs 1-6 values, got {len(value)}")
        return Constant(value, offset)
    phases = np.asarray(params.keyframe_phases_rad, dtype=float)
    frames = np.asarray(params.keyframes, dtype=float)
    if phases.size < 3:
        raise ConfigError(prefix + "keyframe_phases_rad", "needs at least 3 phases")
    if frames.size == 0 or frames.size % phases.size or not 1 <= frames.size // phases.size <= 3:
        raise ConfigError(prefix + "keyframes", f"needs K x n values (K = {phases.size} phases, n = 1-3), got {frames.size}")
    try:
        return PiecewiseCurve(phases, frames.reshape(phases.size, -1), offset)
    except TrajectoryError as exc:
        raise ConfigError(prefix + "keyframe_phases_rad", exc.message, **exc.context) from exc
