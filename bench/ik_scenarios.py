"""Design checks of the three-link IK scenarios (numpy + Pinocchio, no ROS, no PyBullet).

1. Chapter 5 (``three_link_linear`` vs ``three_link_apf``): via-point IK + linear or APF joint paths on
   the circle, checked kinematically (the joint reference at 1 kHz) and with a computed-torque
   simulation whose plant is Pinocchio's ABA (semi-implicit Euler at 1 kHz, torques clamped to the
   URDF effort limits, as the PyBullet bridge does).
2. Boundary-grazing circle: CLIK with pinv, static DLS, variable DLS and the M-ZNN on a circle that
   leaves the workspace.
3. M-ZNN tracking of the DLS inverse on a joint path crossing q2 = 0 (3x3 task) for several gamma,
   lambda, steps and X(0).

Usage:  python bench/ik_scenarios.py [--duration 50] [--only ch5|graze|mzn] [--no-plots]
Results: a table on stdout, bench/results/ik_scenarios.json and PNG plots in bench/results/.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from nd_common.records import TaskSample
from nd_common.rotations import quaternion_from_rpy
from nd_ik.clik import ClikSolver, make_inverse
from nd_ik.inverses import dls_inverse
from nd_ik.mzn import MZnn
from nd_ik.tasks import FrameTask, TaskStack
from nd_ik.via_points import ViaPointPlanner
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF
RESULTS = Path(__file__).resolve().parent / "results"

# --- the chapter-5 design (see src/nd_ik/README.md, "Scenario design") -------------------------------
CIRCLE_CENTRE_M = (1.45, 0.0)   # inner point (1.2, 0): on the ring r = a1 + a2 - a3 of the singular arm (0, 0, pi)
CIRCLE_RADIUS_M = 0.25          # diameter 0.5 m (thesis ch. 7)
CIRCLE_OMEGA = 2 * np.pi        # rad/s (thesis)
VIA_PER_CYCLE = 20              # one via point every 50 ms
START_LAST_LINK_ANGLE = 1.4597  # q1 + q2 + q3 of the start configuration (elbow up, q2 < 0), see design notes
CT_KP, CT_KD = 2500.0, 100.0    # computed torque: critically damped at 50 rad/s

# --- the boundary-grazing design ---------------------------------------------------------------------
GRAZE_CENTRE_M = (2.2, 0.0)     # far point 2.45 m: 5 cm beyond the reach a1 + a2 + a3 = 2.4 m
GRAZE_MARGIN_M = 0.1            # "reachable part": target at least 10 cm inside the reach
CLIK_GAIN = 20.0                # K of eq. 2.9, 1/s


def arm() -> RobotModel:
    return RobotModel(URDF)


def position_task() -> TaskStack:
    return TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y"))])


def square_task() -> TaskStack:
    return TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y", "rz"))])


@dataclass
class Circle:
    centre: tuple[float, float]
    radius: float = CIRCLE_RADIUS_M
    omega: float = CIRCLE_OMEGA
    phase: float = 0.0
    theta: float = 0.0

    def sample(self, t: float, name: str = "ee") -> TaskSample:
        a = self.omega * t + self.phase
        c, s = np.cos(a), np.sin(a)
        r, w = self.radius, self.omega
        return TaskSample(name, [self.centre[0] + r * c, self.centre[1] + r * s, 0.0], quaternion_from_rpy(0, 0, self.theta),
                          [-r * w * s, r * w * c, 0.0], np.zeros(3), [-r * w * w * c, -r * w * w * s, 0.0], np.zeros(3))


def start_configuration(point: np.ndarray, last_link_angle: float, elbow: float = -1.0) -> np.ndarray:
    """Analytic IK of the planar arm for an end-effector point and the angle of the last link."""
    wx, wy = point[0] - 0.6 * np.cos(last_link_angle), point[1] - 0.6 * np.sin(last_link_angle)
    c2 = (wx * wx + wy * wy - 1.0 - 0.64) / 1.6
    q2 = elbow * np.arccos(np.clip(c2, -1.0, 1.0))
    q1 = np.arctan2(wy, wx) - np.arctan2(0.8 * np.sin(q2), 1.0 + 0.8 * np.cos(q2))
    return np.array([q1, q2, last_link_angle - q1 - q2])


def condition_numbers(robot: RobotModel, stack: TaskStack, qs: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    out = np.empty(len(qs))
    for i, q in enumerate(qs):
        s = np.linalg.svd(stack.jacobian(robot.configuration(q, data=data)), compute_uv=False)
        out[i] = s[0] / s[-1] if s[-1] > 0 else np.inf
    return out


def task_positions(robot: RobotModel, stack: TaskStack, qs: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    return np.array([stack.measure(robot.configuration(q, data=data))["ee"].position[:2] for q in qs])


def computed_torque(robot: RobotModel, reference: dict[str, np.ndarray], q0: np.ndarray, dt: float,
                    kp: float = CT_KP, kd: float = CT_KD) -> dict[str, np.ndarray]:
    """tau = M (qdd_d + Kd (qd_d - qd) + Kp (q_d - q)) + h, clamped; plant = ABA, semi-implicit Euler."""
    model, data = robot.model, robot.model.createData()
    q, v = q0.copy(), np.zeros_like(q0)
    qs, vs, taus = [], [], []
    saturations = 0
    limit = robot.effort_limit
    for q_d, v_d, a_d in zip(reference["q"], reference["qdot"], reference["qddot"], strict=True):
        qs.append(q.copy())
        vs.append(v.copy())
        mass = robot.mass_matrix(q)
        tau = mass @ (a_d + kd * (v_d - v) + kp * (q_d - q)) + robot.bias_forces(q, v)
        clipped = np.clip(tau, -limit, limit)
        saturations += int(np.count_nonzero(clipped != tau))
        taus.append(clipped)
        acc = pin.aba(model, data, robot.full_q(q), robot.full_v(v), robot.full_v(clipped))[robot.v_index]
        v = v + dt * acc
        q = q + dt * v
    return {"q": np.array(qs), "qdot": np.array(vs), "tau": np.array(taus), "saturations": saturations}


# --- 1. chapter 5 ------------------------------------------------------------------------------------
def via_point_run(method: str, duration_s: float, rate_hz: float = 1000.0, ik: str | None = None,
                  start_angle: float = START_LAST_LINK_ANGLE, via_per_cycle: int = VIA_PER_CYCLE) -> dict:
    robot, stack = arm(), position_task()
    circle = Circle(CIRCLE_CENTRE_M)
    q0 = start_configuration(np.array(circle.sample(0.0).position[:2]), start_angle)
    planner = ViaPointPlanner(robot, stack, method, ik=ik)
    planner.reset(q0, 0.0)
    period = 1.0 / via_per_cycle
    count = round(duration_s * via_per_cycle)
    t0 = time.perf_counter()
    next_via = 1
    planner.add_via_point(period, {"ee": circle.sample(period)})
    samples = round(duration_s * rate_hz)
    times = np.arange(samples + 1) / rate_hz
    q_ref, qd_ref, qdd_ref = [], [], []
    for t in times:
        while next_via < count and t >= next_via * period - 1e-12:  # via i reached: announce via i + 1
            next_via += 1
            planner.add_via_point(next_via * period, {"ee": circle.sample(next_via * period)})
        q, qd, qdd = planner.sample(float(t))
        q_ref.append(q)
        qd_ref.append(qd)
        qdd_ref.append(qdd)
    planning_s = time.perf_counter() - t0
    reference = {"t": times, "q": np.array(q_ref), "qdot": np.array(qd_ref), "qddot": np.array(qdd_ref)}
    circle_xy = np.array([circle.sample(t).position[:2] for t in times])
    sim = computed_torque(robot, reference, q0, 1.0 / rate_hz)
    via_times = np.arange(1, count + 1) * period
    via_index = np.round(via_times * rate_hz).astype(int)
    ref_xy = task_positions(robot, stack, reference["q"])
    sim_xy = task_positions(robot, stack, sim["q"])
    reports = planner.totals.reports
    return {
        "method": method, "ik": planner.ik, "q0": q0, "reference": reference, "sim": sim, "times": times,
        "circle_xy": circle_xy, "ref_xy": ref_xy, "sim_xy": sim_xy,
        "cond_ref": condition_numbers(robot, stack, reference["q"]),
        "cond_sim": condition_numbers(robot, stack, sim["q"]),
        "via_error_ref_m": np.linalg.norm(ref_xy[via_index] - circle_xy[via_index], axis=1),
        "via_error_sim_m": np.linalg.norm(sim_xy[via_index] - circle_xy[via_index], axis=1),
        "via_ik_converged": all(r.ik_converged for r in reports),
        "via_cond": np.array([r.condition_number for r in reports]),
        "diagnostics": planner.diagnostics.as_dict(), "planning_s": planning_s,
    }


def summarise_via(run: dict) -> dict[str, float]:
    ref, sim = run["reference"], run["sim"]
    return {
        "max_cond_reference": float(run["cond_ref"].max()), "median_cond_reference": float(np.median(run["cond_ref"])),
        "max_cond_robot": float(run["cond_sim"].max()),
        "max_abs_qdot_reference": float(np.abs(ref["qdot"]).max()), "max_abs_qdot_robot": float(np.abs(sim["qdot"]).max()),
        "rms_task_error_reference_m": float(np.sqrt(np.mean(np.sum((run["ref_xy"] - run["circle_xy"]) ** 2, axis=1)))),
        "rms_task_error_robot_m": float(np.sqrt(np.mean(np.sum((run["sim_xy"] - run["circle_xy"]) ** 2, axis=1)))),
        "max_via_error_reference_m": float(run["via_error_ref_m"].max()),
        "max_via_error_robot_m": float(run["via_error_sim_m"].max()),
        "all_via_ik_converged": float(run["via_ik_converged"]),
        "max_abs_tau_nm": float(np.abs(sim["tau"]).max()), "torque_saturations": float(sim["saturations"]),
        "planning_wall_s": run["planning_s"],
        **{f"planner_{k}": v for k, v in run["diagnostics"].items()},
    }


# --- 2. boundary grazing -----------------------------------------------------------------------------
def grazing_run(kind: str, params: dict, duration_s: float, dt: float = 1e-3, damping_note: str = "") -> dict:
    robot, stack = arm(), position_task()
    circle = Circle(GRAZE_CENTRE_M, phase=np.pi)  # start at the inner point, well inside the workspace
    q0 = start_configuration(np.array(circle.sample(0.0).position[:2]), 0.0)
    solver = ClikSolver(robot, stack, make_inverse(kind, **params), CLIK_GAIN)
    solver.reset(q0, {"ee": circle.sample(0.0)})
    steps = round(duration_s / dt)
    times = np.arange(1, steps + 1) * dt
    qs, qds, qdds, errors, conds = [], [], [], [], []
    t0 = time.perf_counter()
    for t in times:
        result = solver.step({"ee": circle.sample(t - dt)}, {"ee": circle.sample(t)}, dt)
        qs.append(result.q)
        qds.append(result.qdot)
        qdds.append(result.qddot)
        errors.append(result.diagnostics.task_error)
        conds.append(result.diagnostics.condition_number)
    wall = time.perf_counter() - t0
    radius = np.array([np.hypot(*circle.sample(t).position[:2]) for t in times])
    reference = {"q": np.array(qs), "qdot": np.array(qds), "qddot": np.array(qdds)}
    return {"kind": kind, "params": params, "times": times, "reference": reference, "task_error": np.array(errors),
            "cond": np.array(conds), "target_radius": radius, "q0": q0, "wall_s": wall,
            "resets": solver.divergence_resets}


def summarise_grazing(run: dict, exact_velocity: float) -> dict[str, float]:
    reach = 2.4 - GRAZE_MARGIN_M
    settled = run["times"] > 0.2
    reachable = settled & (run["target_radius"] <= reach)
    speed = np.abs(run["reference"]["qdot"]).max(axis=1)
    return {"max_abs_qdot": float(speed[settled].max()), "max_abs_qdot_reachable": float(speed[reachable].max()),
            "ratio_to_exact_reachable_velocity": float(speed[settled].max() / exact_velocity),
            "rms_task_error_reachable_m": float(np.sqrt(np.mean(run["task_error"][reachable] ** 2))),
            "max_task_error_m": float(run["task_error"][settled].max()), "max_cond": float(run["cond"].max()),
            "divergence_resets": float(run["resets"]), "wall_s_per_step_us": run["wall_s"] / len(run["times"]) * 1e6}


def exact_reachable_velocity(duration_s: float = 0.45) -> float:
    """Joint speed of the exact (pinv) IK on the reachable half-circle, before the target first leaves the
    workspace (the circle starts at its inner point): the velocity the task itself asks for there."""
    run = grazing_run("pinv", {}, duration_s)
    reachable = (run["times"] > 0.2) & (run["target_radius"] <= 2.4 - GRAZE_MARGIN_M)
    return float(np.abs(run["reference"]["qdot"][reachable]).max())


# --- 3. M-ZNN tracking ---------------------------------------------------------------------------------
def crossing_path(t: float) -> tuple[np.ndarray, np.ndarray]:
    """Joint path of the 3x3 arm task crossing q2 = 0 at t = 0.5 + k s."""
    q = np.array([0.3 + 0.4 * np.sin(1.3 * t), 0.8 * np.sin(np.pi * (t - 0.5)), -0.4 + 0.6 * np.cos(2.1 * t)])
    qdot = np.array([0.52 * np.cos(1.3 * t), 0.8 * np.pi * np.cos(np.pi * (t - 0.5)), -1.26 * np.sin(2.1 * t)])
    return q, qdot


def mzn_tracking(gamma: float, damping: float, dt: float, warm: bool, duration_s: float = 4.0) -> dict[str, float]:
    robot, stack = arm(), square_task()
    data = robot.model.createData()

    def jacobian_at(t: float) -> tuple[np.ndarray, np.ndarray]:
        q, qdot = crossing_path(t)
        a = stack.jacobian(robot.configuration(q, data=data))
        from nd_ik.jacobian_rate import jacobian_rate_analytic
        return a, jacobian_rate_analytic(robot, stack, q, qdot)

    mzn = MZnn(gamma, damping)
    a0, _ = jacobian_at(0.0)
    x = mzn.warm_start(a0) if warm else np.zeros_like(a0.T)
    errors, min_step = [], np.inf
    steps = round(duration_s / dt)
    diverged_at = None
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(steps):
            t = k * dt
            x = mzn.step(x, lambda s, t=t: jacobian_at(t + s), dt)
            a, a_dot = jacobian_at(t + dt)
            exact = dls_inverse(a, damping)
            error = float(np.linalg.norm(x - exact) / np.linalg.norm(exact))
            errors.append(error)
            min_step = min(min_step, mzn.max_stable_step(a, a_dot))
            if not np.isfinite(error) or error > 1e6:
                diverged_at = t + dt
                break
    errors = np.array(errors)
    times = (np.arange(len(errors)) + 1) * dt
    after = errors[times >= 1.0]
    return {"gamma": gamma, "lambda": damping, "dt_s": dt, "x0": "warm" if warm else "zero",
            "max_rel_error_after_1s": float(after.max()) if after.size and diverged_at is None else float("nan"),
            "max_rel_error": float(errors.max()), "diverged_at_s": diverged_at, "min_stable_rk4_step_s": float(min_step)}


# --- plots -------------------------------------------------------------------------------------------
def plot_via(runs: dict[str, dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 1, figsize=(10, 12), sharex=True)
    for name, run in runs.items():
        t = run["times"]
        axes[0].semilogy(t, run["cond_ref"], label=f"{name}: cond(J(q_d))")
        axes[1].plot(t, np.abs(run["reference"]["qdot"]).max(axis=1), label=f"{name}: max |qdot_d|")
        axes[2].plot(t, np.abs(run["sim"]["qdot"]).max(axis=1), label=f"{name}: max |qdot| robot")
        axes[3].plot(t, run["reference"]["q"][:, 1], label=f"{name}: q2_d")
    for ax, label in zip(axes, ("cond(J)", "rad/s", "rad/s", "rad"), strict=True):
        ax.set_ylabel(label)
        ax.legend(loc="upper right")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 6))
    for name, run in runs.items():
        ax.plot(run["sim_xy"][:, 0], run["sim_xy"][:, 1], label=f"{name} robot", lw=0.8)
    ax.plot(*runs[next(iter(runs))]["circle_xy"].T, "k--", lw=0.8, label="circle")
    ax.set_aspect("equal")
    ax.legend()
    fig.savefig(path.with_name(path.stem + "_task.png"), dpi=90)
    plt.close(fig)


def plot_grazing(runs: dict[str, dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for name, run in runs.items():
        axes[0].semilogy(run["times"], np.abs(run["reference"]["qdot"]).max(axis=1), label=name)
        axes[1].plot(run["times"], run["task_error"], label=name)
    axes[0].set_ylabel("max |qdot| (rad/s)")
    axes[1].set_ylabel("task error (m)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.legend()
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=50.0, help="chapter-5 run length (s)")
    parser.add_argument("--graze-duration", type=float, default=10.0)
    parser.add_argument("--only", choices=("ch5", "graze", "mzn"))
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args()
    RESULTS.mkdir(parents=True, exist_ok=True)
    out: dict[str, object] = {}
    if args.only in (None, "ch5"):
        runs = {"linear": via_point_run("linear", args.duration), "apf": via_point_run("apf", args.duration),
                "apf path, pinv IK": via_point_run("apf", args.duration, ik="pinv"),
                "linear, aware IK": via_point_run("linear", args.duration, ik="aware")}
        table = {name: summarise_via(run) for name, run in runs.items()}
        out["chapter5"] = table
        out["chapter5_q0"] = runs["linear"]["q0"].tolist()
        print(f"\n== chapter 5: circle centre {CIRCLE_CENTRE_M} m, diameter {2 * CIRCLE_RADIUS_M} m, "
              f"{VIA_PER_CYCLE} via points per cycle, {args.duration:g} s, q0 = {np.round(runs['linear']['q0'], 6).tolist()}")
        keys = list(table["linear"])
        print(f"{'metric':36s}" + "".join(f"{name:>20s}" for name in table))
        for key in keys:
            print(f"{key:36s}" + "".join(f"{table[name][key]:20.4g}" for name in table))
        lin, apf = table["linear"], table["apf"]
        for key in ("max_cond_reference", "max_abs_qdot_reference", "max_abs_qdot_robot", "max_cond_robot"):
            print(f"ratio linear/apf {key}: {lin[key] / apf[key]:.1f}x")
        if not args.no_plots:
            plot_via({"linear": runs["linear"], "apf": runs["apf"]}, RESULTS / "ch5_linear_vs_apf.png")
    if args.only in (None, "graze"):
        exact = exact_reachable_velocity()
        variants = {"pinv": ("pinv", {}), "dls 0.05": ("dls", {"damping": 0.05}),
                    "variable_dls 0.05": ("variable_dls", {"max_damping": 0.05, "epsilon": 0.1}),
                    "mzn 10/0.05": ("mzn", {"gamma": 10.0, "damping": 0.05}),
                    "mzn 10/0.07": ("mzn", {"gamma": 10.0, "damping": 0.07}),
                    "mzn 2.1/0.01 (thesis)": ("mzn", {"gamma": 2.1, "damping": 0.01})}
        gruns = {name: grazing_run(kind, params, args.graze_duration) for name, (kind, params) in variants.items()}
        gtable = {name: summarise_grazing(run, exact) for name, run in gruns.items()}
        out["grazing"] = {"exact_reachable_velocity": exact, "table": gtable}
        print(f"\n== boundary-grazing circle: centre {GRAZE_CENTRE_M} m (far point {GRAZE_CENTRE_M[0] + CIRCLE_RADIUS_M} m, "
              f"reach 2.4 m), K = {CLIK_GAIN}/s, 1 ms, {args.graze_duration:g} s; exact IK speed on the reachable part "
              f"{exact:.3f} rad/s")
        keys = list(gtable["pinv"])
        print(f"{'metric':36s}" + "".join(f"{name:>22s}" for name in gtable))
        for key in keys:
            print(f"{key:36s}" + "".join(f"{gtable[name][key]:22.4g}" for name in gtable))
        if not args.no_plots:
            plot_grazing(gruns, RESULTS / "grazing.png")
    if args.only in (None, "mzn"):
        rows = []
        for gamma, lam, dt in ((10, 0.05, 1e-3), (20, 0.05, 1e-3), (10, 0.1, 1e-3), (100, 0.05, 1e-3), (1000, 0.05, 1e-3),
                               (2.1, 0.01, 1e-3), (2.1, 0.01, 1e-4), (10, 0.01, 1e-3), (1000, 0.01, 1e-3)):
            for warm in (True, False):
                rows.append(mzn_tracking(gamma, lam, dt, warm))
        out["mzn_tracking"] = rows
        print("\n== M-ZNN tracking of A^dagger on the q2-crossing path (3x3 task, RK4)")
        print(f"{'gamma':>7s}{'lambda':>8s}{'dt':>8s}{'X(0)':>6s}{'max rel err t>=1s':>20s}{'max rel err':>14s}"
              f"{'diverged at':>13s}{'min stable h':>14s}")
        for r in rows:
            print(f"{r['gamma']:7g}{r['lambda']:8g}{r['dt_s']:8g}{r['x0']:>6s}{r['max_rel_error_after_1s']:20.3g}"
                  f"{r['max_rel_error']:14.3g}{r['diverged_at_s'] if r['diverged_at_s'] is not None else '-':>13}"
                  f"{r['min_stable_rk4_step_s']:14.3g}")
    (RESULTS / "ik_scenarios.json").write_text(json.dumps(out, indent=1, default=float))
    print(f"\nresults: {RESULTS / 'ik_scenarios.json'}")


if __name__ == "__main__":
    main()
