"""The IK solvers' parameters (flat ROS 2 keys), shared by the node schema and the solver factories.

``inverse.*`` picks the Jacobian inverse of CLIK (``make_inverse``), ``clik.*`` the closed-loop IK
(``ClikSolver.from_params``) and ``via.*`` the chapter-5 via-point planner
(``ViaPointPlanner.from_params``). Units: s, rad, 1/s.
"""

from __future__ import annotations

from nd_common.params import Param

INVERSE_KINDS = ("mzn", "pinv", "inverse", "dls", "variable_dls")

IK_PARAMS = (
    Param("inverse.kind", "mzn", "Jacobian inverse of CLIK: the M-ZNN or a baseline", choices=INVERSE_KINDS),
    Param("inverse.mzn.gamma", 10.0, "M-ZNN convergence gain gamma (eq. 6.19), 1/s", minimum=1e-9),
    Param("inverse.mzn.damping", 0.05, "M-ZNN damping lambda (eq. 6.15)", minimum=1e-9),
    Param("inverse.mzn.p", 3, "power-sigmoid exponent p (odd, >= 3)", minimum=3),
    Param("inverse.mzn.zeta", 4.0, "power-sigmoid zeta (>= 2)", minimum=2.0),
    Param("inverse.mzn.kernel", "fused", "fused: the compiled right-hand side and RK4 step (nd_ik.mzn_kernels); "
          "numpy: the reference implementation (same equations)", choices=("fused", "numpy")),
    Param("inverse.pinv.rcond", 1e-15, "pseudo-inverse: relative cut-off of small singular values", minimum=0.0),
    Param("inverse.dls.damping", 0.05, "static DLS damping lambda (eq. 6.8)", minimum=1e-9),
    Param("inverse.variable_dls.max_damping", 0.05, "variable damping: lambda at a singularity", minimum=1e-9),
    Param("inverse.variable_dls.epsilon", 0.1, "variable damping: sigma_min below which damping starts", minimum=1e-9),
    Param("clik.gain_per_s", [20.0], "K of eq. 2.9 (1/s): one value for every task row, or one per row",
          kind="float[]", minimum=0.0),
    Param("clik.jacobian_rate", "auto", "dJ/dt: auto (analytic where Pinocchio supports it), directional, analytic, tensor",
          choices=("auto", "directional", "analytic", "tensor")),
    Param("clik.divergence_bound", 0.05, "M-ZNN reset when ||X M - A^T||_F > bound * ||A||_F", minimum=1e-12),
    Param("clik.growth_factor", 10.0, "M-ZNN reset when the residual grows more than this in one step ...", minimum=1.0),
    Param("clik.growth_floor", 1e-6, "... once above growth_floor * ||A||_F", minimum=0.0),
    Param("clik.posture_gain_per_s", 0.0, "null-space pull towards the start configuration (1/s); 0 = off",
          minimum=0.0),
    Param("clik.clamp_joint_limits", True, "clamp the joint reference to the URDF limits (counted)"),
    Param("via.method", "linear", "joint paths between via points: linear (thesis baseline) or apf",
          choices=("linear", "apf")),
    Param("via.ik", "", "via-point IK: pinv (singularity-unaware), aware; '' = pinv for linear, aware for apf",
          choices=("", "pinv", "aware")),
    Param("via.ik_tolerance", 1e-10, "via-point IK: task error to stop at", minimum=1e-15),
    Param("via.ik_max_iterations", 100, "via-point IK: Newton iterations at most", minimum=1),
    Param("via.ik_damping", 0.01, "aware IK: DLS damping of its Newton steps", minimum=0.0),
    Param("via.ik_null_gain", 100.0, "aware IK: gain of the null-space descent of U_rep (1/s)", minimum=0.0),
    Param("via.map_resolution", 24, "singularity map: grid points per scanned joint", minimum=3),
    Param("via.buffer_width_rad", 0.3, "APF buffer width w_i (eq. 5.4) on the joints a singularity depends on",
          minimum=1e-6),
    Param("via.repulsion_gain", 1e-3, "APF repulsive gain A (eq. 5.7)", minimum=1e-15),
    Param("via.repulsion_alpha", 4.0, "APF alpha (eq. 5.6-5.7)", minimum=1e-9),
    Param("via.repulsion_beta_n", 1.0, "APF beta_n (eq. 5.6)", minimum=1e-9),
    Param("via.apf.kappa", 1.0, "APF attractive gain kappa (eq. 5.9)", minimum=1e-9),
    Param("via.apf.eta", 0.5, "APF descent step q <- q - eta grad U", minimum=1e-9),
    Param("via.apf.max_step_rad", 0.02, "APF: longest descent step", minimum=1e-9),
    Param("via.apf.tolerance_rad", 1e-4, "APF: ||q - q_f|| < eps ends a segment (flow chart 5.1)", minimum=1e-12),
    Param("via.apf.max_iterations", 3000, "APF: iterations before a straight finish (counted as forced)", minimum=1),
)
