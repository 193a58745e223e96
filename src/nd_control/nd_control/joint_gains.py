"""Per-joint PD gains that respect each joint's effective inertia at the physics step.

PyBullet applies the torque computed from the previous step's state (explicit in the control),
so a joint of effective inertia I under tau = -K_p e - K_d e' is stable only while, roughly,
K_d dt / I < 2 and omega_n dt = sqrt(K_p / I) dt < 2, and rings (chatters at the torque limit,
positions looking still) well before that. A uniform K_d of 50 at dt = 1 ms breaks the wrists
(I ~ 0.003 kg m^2), the neck and the ankles (docs/ARCHITECTURE.md, Thesis pitfalls). So we cap, per joint:

    K_p <= (kp_frequency_cap / dt)^2 I        (omega_n dt <= kp_frequency_cap)
    K_d <= kd_ratio_cap I / dt                 (K_d dt / I <= kd_ratio_cap)

with I the joint's effective inertia 1 / (M^-1)_jj of the floating-base mass matrix (every other
joint and the base free): the smallest inertia the joint can see, hence the conservative bound.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from nd_common.errors import ConfigError
from nd_model.robot_model import RobotModel


def effective_joint_inertia(robot: RobotModel, q_joints: NDArray[np.float64]) -> NDArray[np.float64]:
    """1 / (M^-1)_jj per actuated joint (kg m^2), model joint order, at configuration ``q_joints``."""
    full = robot.full_q(np.asarray(q_joints, dtype=float))
    data = pin.Data(robot.model)
    pin.computeMinverse(robot.model, data, full)
    minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
    inertia: NDArray[np.float64] = 1.0 / np.diag(minv)[robot.v_index]
    return inertia


def _per_joint(joint_names: Sequence[str], value: float | Mapping[str, float], key: str) -> NDArray[np.float64]:
    if isinstance(value, Mapping):
        out = []
        for name in joint_names:
            match = next((float(v) for p, v in value.items() if fnmatch.fnmatchcase(name, p)), None)
            if match is None:
                raise ConfigError(key, "no pattern matches the joint", joint=name, patterns=list(value))
            out.append(match)
        return np.array(out)
    return np.full(len(joint_names), float(value))


def capped_pd_gains(joint_names: Sequence[str], inertia_kgm2: NDArray[np.float64], dt_s: float,
                    kp_nominal: float | Mapping[str, float] = 1000.0, kd_nominal: float | Mapping[str, float] = 50.0,
                    kp_frequency_cap: float = 0.5, kd_ratio_cap: float = 0.5) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(K_p, K_d) per joint: the nominal gains (one value, or shell patterns -> value, first match
    wins) capped by the joint's effective inertia as in the module doc."""
    inertia = np.asarray(inertia_kgm2, dtype=float)
    if inertia.shape != (len(joint_names),) or np.any(inertia <= 0):
        raise ConfigError("inertia_kgm2", "one positive inertia per joint expected", got=inertia.shape)
    if dt_s <= 0 or kp_frequency_cap <= 0 or kd_ratio_cap <= 0:
        raise ConfigError("dt_s", "time step and caps must be positive", dt_s=dt_s)
    kp = np.minimum(_per_joint(joint_names, kp_nominal, "kp_nominal"), (kp_frequency_cap / dt_s) ** 2 * inertia)
    kd = np.minimum(_per_joint(joint_names, kd_nominal, "kd_nominal"), kd_ratio_cap * inertia / dt_s)
    return kp, kd
