"""Where the trajectory node's reference comes from (ROS-free): the trained DNN, or the analytic
curves the DNN learns, evaluated at the phase omega t (the chapter-5 baseline)."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from nd_trajectory.dnn import DnnOutput, DynamicNeuralNetwork
from nd_trajectory.spec import DnnSpec
from nd_trajectory.training import load_or_train


class Logger(Protocol):
    """What ``DnnSource.trained`` reports through (a node's logger)."""

    def info(self, message: str) -> object: ...
    def warning(self, message: str) -> object: ...


class ReferenceSource(Protocol):
    @property
    def phase_rate_rad_s(self) -> float:
        """How fast the output's phase turns (rad/s): the cycle frequency."""

    def start(self, t_s: float) -> DnnOutput: ...
    def advance(self, dt_s: float) -> DnnOutput: ...
    def desired_at(self, phase_rad: float) -> dict[str, NDArray[np.float64]]:
        """The ideal curves at a phase (the output's ``desired``)."""

    def statistics(self) -> dict[str, Any]: ...


class DnnSource:
    """The DNN stepped in time; ``start`` resets it to its initial state (theta = 0 at t = 0)."""

    def __init__(self, dnn: DynamicNeuralNetwork, load_s: float = 0.0) -> None:
        self.dnn = dnn
        self.load_s = load_s
        self.steps = 0

    @classmethod
    def trained(cls, spec: DnnSpec, cache_dir: Path, logger: Logger | None = None, kernel: str = "fused") -> DnnSource:
        """The spec's DNN from the cache (trained into it if missing), stepped with ``kernel`` (dnn.KERNELS)."""
        start = time.perf_counter()
        dnn = load_or_train(spec, cache_dir, warn=logger.warning if logger is not None else None)
        dnn.kernel = kernel
        elapsed = time.perf_counter() - start
        if logger is not None:
            logger.info(f"DNN ready in {elapsed:.2f} s (cache {cache_dir})")
        return cls(dnn, elapsed)

    def start(self, t_s: float) -> DnnOutput:
        self.dnn.reset()
        return self.dnn.step(t_s) if t_s > 0 else self.dnn.output()

    def advance(self, dt_s: float) -> DnnOutput:
        self.steps += 1
        return self.dnn.step(dt_s)

    @property
    def phase_rate_rad_s(self) -> float:
        return self.dnn.cycle_omega_rad_s

    def desired_at(self, phase_rad: float) -> dict[str, NDArray[np.float64]]:
        return self.dnn.desired_at(phase_rad)

    def statistics(self) -> dict[str, Any]:
        return {"dnn_load_or_train_s": self.load_s, "dnn_steps": self.steps}


class AnalyticSource:
    """The spec's curves at theta = omega t, with exact rates omega dy/dtheta and accelerations
    omega^2 d2y/dtheta2; the oscillator fields hold the ideal cycle x3 = A cos theta."""

    def __init__(self, spec: DnnSpec) -> None:
        self.spec = spec
        self.omega = spec.oscillator.omega_rad_s
        self.t_s = 0.0

    def start(self, t_s: float) -> DnnOutput:
        self.t_s = t_s
        return self._output()

    def advance(self, dt_s: float) -> DnnOutput:
        self.t_s += dt_s
        return self._output()

    @property
    def phase_rate_rad_s(self) -> float:
        return self.omega

    def desired_at(self, phase_rad: float) -> dict[str, NDArray[np.float64]]:
        return {task.name: np.asarray(task.curve.value_at(phase_rad), dtype=float).reshape(-1)
                for task in self.spec.tasks}

    def _output(self) -> DnnOutput:
        theta = self.omega * self.t_s
        tasks: dict[str, tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]] = {}
        for task in self.spec.tasks:
            value, d_theta, d2_theta = (np.asarray(a, dtype=float).reshape(-1) for a in task.curve.evaluate(theta))
            tasks[task.name] = (value, self.omega * d_theta, self.omega**2 * d2_theta)
        amplitude = self.spec.oscillator.amplitude
        state = amplitude * np.array([-self.omega**2 * math.cos(theta), -self.omega * math.sin(theta), math.cos(theta)])
        relay = -math.copysign(1.0, state[2])
        return DnnOutput(self.t_s, tasks, state, relay, relay, theta % (2 * math.pi),
                         {name: values[0].copy() for name, values in tasks.items()})

    def statistics(self) -> dict[str, Any]:
        return {}
