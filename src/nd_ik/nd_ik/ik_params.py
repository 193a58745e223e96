"""The IK solvers' parameters as frozen configuration records, nested in the node's ``IkConfig``.

``inverse.*`` (:class:`InverseParams`) picks the Jacobian inverse of CLIK (``make_inverse``),
``clik.*`` (:class:`ClikParams`) the closed-loop IK (``ClikSolver.from_params``) and ``via.*``
(:class:`ViaParams`) the chapter-5 via-point planner (``ViaPointPlanner.from_params``). Units: s, rad, 1/s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from nd_common.config_records import ConfigRecord, nested, setting

INVERSE_KINDS = ("mzn", "pinv", "inverse", "dls", "variable_dls")


@dataclass(frozen=True)
class MznParams(ConfigRecord):
    """``inverse.mzn.*``: the M-ZNN (``nd_ik.mzn.MZnn``)."""

    gamma: float = setting(10.0, "M-ZNN convergence gain gamma (eq. 6.19), 1/s", minimum=1e-9)
    damping: float = setting(0.05, "M-ZNN damping lambda (eq. 6.15)", minimum=1e-9)
    p: int = setting(3, "power-sigmoid exponent p (odd, >= 3)", minimum=3)
    zeta: float = setting(4.0, "power-sigmoid zeta (>= 2)", minimum=2.0)
    kernel: str = setting("fused", "fused: the compiled right-hand side and RK4 step (nd_ik.mzn_kernels); "
                          "numpy: the reference implementation (same equations)", choices=("fused", "numpy"))


@dataclass(frozen=True)
class PinvParams(ConfigRecord):
    """``inverse.pinv.*``"""

    rcond: float = setting(1e-15, "pseudo-inverse: relative cut-off of small singular values", minimum=0.0)


@dataclass(frozen=True)
class DlsParams(ConfigRecord):
    """``inverse.dls.*``"""

    damping: float = setting(0.05, "static DLS damping lambda (eq. 6.8)", minimum=1e-9)


@dataclass(frozen=True)
class VariableDlsParams(ConfigRecord):
    """``inverse.variable_dls.*``"""

    max_damping: float = setting(0.05, "variable damping: lambda at a singularity", minimum=1e-9)
    epsilon: float = setting(0.1, "variable damping: sigma_min below which damping starts", minimum=1e-9)


@dataclass(frozen=True)
class InverseParams(ConfigRecord):
    """``inverse.*``: the kind of CLIK's Jacobian inverse and each kind's parameters (``inverse.<kind>.*``;
    the exact ``inverse`` has none)."""

    kind: str = setting("mzn", "Jacobian inverse of CLIK: the M-ZNN or a baseline", choices=INVERSE_KINDS)
    mzn: MznParams = nested(MznParams)
    pinv: PinvParams = nested(PinvParams)
    dls: DlsParams = nested(DlsParams)
    variable_dls: VariableDlsParams = nested(VariableDlsParams)

    def arguments(self) -> dict[str, Any]:
        """The parameters of the chosen kind, by name (the provider's keyword arguments)."""
        kinds: dict[str, MznParams | PinvParams | DlsParams | VariableDlsParams] = {
            "mzn": self.mzn, "pinv": self.pinv, "dls": self.dls, "variable_dls": self.variable_dls}
        chosen = kinds.get(self.kind)
        return dataclasses.asdict(chosen) if chosen is not None else {}


@dataclass(frozen=True)
class ClikParams(ConfigRecord):
    """``clik.*``: the closed-loop IK (``nd_ik.clik.ClikSolver``)."""

    gain_per_s: tuple[float, ...] = setting([20.0], "K of eq. 2.9 (1/s): one value for every task row, or one per row",
                                            kind="float[]", minimum=0.0)
    jacobian_rate: str = setting("auto", "dJ/dt: auto (analytic where Pinocchio supports it), directional, analytic, "
                                 "tensor", choices=("auto", "directional", "analytic", "tensor"))
    divergence_bound: float = setting(0.05, "M-ZNN reset when ||X M - A^T||_F > bound * ||A||_F", minimum=1e-12)
    growth_factor: float = setting(10.0, "M-ZNN reset when the residual grows more than this in one step ...",
                                   minimum=1.0)
    growth_floor: float = setting(1e-6, "... once above growth_floor * ||A||_F", minimum=0.0)
    posture_gain_per_s: float = setting(0.0, "null-space pull towards the start configuration (1/s); 0 = off",
                                        minimum=0.0)
    clamp_joint_limits: bool = setting(True, "clamp the joint reference to the URDF limits (counted)")


@dataclass(frozen=True)
class ViaApfParams(ConfigRecord):
    """``via.apf.*``: the APF path planner's descent (``nd_ik.apf.ApfSettings``)."""

    kappa: float = setting(1.0, "APF attractive gain kappa (eq. 5.9)", minimum=1e-9)
    eta: float = setting(0.5, "APF descent step q <- q - eta grad U", minimum=1e-9)
    max_step_rad: float = setting(0.02, "APF: longest descent step", minimum=1e-9)
    tolerance_rad: float = setting(1e-4, "APF: ||q - q_f|| < eps ends a segment (flow chart 5.1)", minimum=1e-12)
    max_iterations: int = setting(3000, "APF: iterations before a straight finish (counted as forced)", minimum=1)


@dataclass(frozen=True)
class ViaParams(ConfigRecord):
    """``via.*``: the chapter-5 via-point planner (``nd_ik.via_points.ViaPointPlanner``)."""

    method: str = setting("linear", "joint paths between via points: linear (thesis baseline) or apf",
                          choices=("linear", "apf"))
    ik: str = setting("", "via-point IK: pinv (singularity-unaware), aware; '' = pinv for linear, aware for apf",
                      choices=("", "pinv", "aware"))
    ik_tolerance: float = setting(1e-10, "via-point IK: task error to stop at", minimum=1e-15)
    ik_max_iterations: int = setting(100, "via-point IK: Newton iterations at most", minimum=1)
    ik_damping: float = setting(0.01, "aware IK: DLS damping of its Newton steps", minimum=0.0)
    ik_null_gain: float = setting(100.0, "aware IK: gain of the null-space descent of U_rep (1/s)", minimum=0.0)
    map_resolution: int = setting(24, "singularity map: grid points per scanned joint", minimum=3)
    buffer_width_rad: float = setting(0.3, "APF buffer width w_i (eq. 5.4) on the joints a singularity depends on",
                                      minimum=1e-6)
    repulsion_gain: float = setting(1e-3, "APF repulsive gain A (eq. 5.7)", minimum=1e-15)
    repulsion_alpha: float = setting(4.0, "APF alpha (eq. 5.6-5.7)", minimum=1e-9)
    repulsion_beta_n: float = setting(1.0, "APF beta_n (eq. 5.6)", minimum=1e-9)
    apf: ViaApfParams = nested(ViaApfParams)
