"""IK benchmarks (one run, ratios side by side; medians of time.perf_counter samples).

1. One M-ZNN RK4 step (four right-hand sides, matrix form, the stage Jacobians given as CLIK has them)
   vs one direct DLS solve A^T (A A^T + lambda^2 I)^-1 (np.linalg.solve) for 3x3, 12x28 and 14x28
   Jacobians. target <= 4x. Also the first-order-hold step with one factorisation per step.
2. Naive Kronecker form of eq. 6.36 (NM x NM solve) vs the mixed-product matrix form (eq. 8.6).  target >= 100x at 12x28
3. One CLIK step (ours, RK4, three-link arm, [x, y] task) vs PyBullet's calculateInverseKinematics and
   a Pinocchio-based DLS CLIK step (the Pinocchio IK example: FK, frame Jacobian, DLS, integrate).
4. Cost vs N for planar chains of N = 3..100 joints (URDFs generated in a temp dir): table + PNG.

5. One CLIK step on Atlas's 12 x 28 humanoid task vector (atlas_com's nd_ik parameters: weighted M-ZNN,
   posture term) vs one DLS CLIK step (Euler) on the same TaskStack (Pinocchio FK and Jacobians).

Usage: python bench/bench_ik.py [--quick]     PNG: bench/results/ik_cost_vs_joints.png, JSON: bench/results/ik.json
"""

from __future__ import annotations

import argparse
import contextlib
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
from results_io import write_results

from nd_common.records import TaskSample
from nd_common.rotations import quaternion_from_rpy
from nd_ik.clik import ClikSolver, make_inverse
from nd_ik.inverses import dls_inverse
from nd_ik.mzn import MZnn
from nd_ik.tasks import FrameTask, TaskStack
from nd_model.robot_model import RobotModel
from nd_model.robots import THREE_LINK_URDF

URDF = THREE_LINK_URDF
RESULTS = Path(__file__).resolve().parent / "results"


@contextlib.contextmanager
def silenced_stdout():
    """Silence C-level stdout (PyBullet prints URDF warnings there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as devnull:
        os.dup2(devnull.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


def median_time(function: Callable[[], object], inner: int = 50, samples: int = 21) -> float:
    """Median over ``samples`` of the mean time of ``inner`` calls (s)."""
    function()
    times = []
    for _ in range(samples):
        t0 = time.perf_counter()
        for _ in range(inner):
            function()
        times.append((time.perf_counter() - t0) / inner)
    return float(np.median(times))


class KroneckerMZnn(MZnn):
    """The M-ZNN integrated with the vectorised eq. 6.36 solved naively (for the comparison only)."""

    def step(self, x, jacobian_at, dt_s):
        a0, ad0 = jacobian_at(0.0)
        am, adm = jacobian_at(0.5 * dt_s)
        a1, ad1 = jacobian_at(dt_s)
        k1 = self.rate_kronecker(x, a0, ad0)
        k2 = self.rate_kronecker(x + 0.5 * dt_s * k1, am, adm)
        k3 = self.rate_kronecker(x + 0.5 * dt_s * k2, am, adm)
        k4 = self.rate_kronecker(x + dt_s * k3, a1, ad1)
        return x + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def bench_step_vs_dls(quick: bool) -> list[tuple]:
    rng = np.random.default_rng(0)
    rows = []
    dt = 1e-3
    for m, n in ((3, 3), (12, 28), (14, 28)):
        a, a_dot = rng.normal(size=(m, n)), rng.normal(size=(m, n))
        stages = {0.0: (a, a_dot), 0.5 * dt: (a + 0.5 * dt * a_dot, a_dot), dt: (a + dt * a_dot, a_dot)}
        mzn, reference = MZnn(gamma=10.0, damping=0.05), MZnn(gamma=10.0, damping=0.05, kernel="numpy")
        x = mzn.warm_start(a)
        inner = 200 if not quick else 50
        t_dls = median_time(lambda a=a: dls_inverse(a, 0.05), inner=inner)
        t_rate = median_time(lambda a=a, a_dot=a_dot, x=x, mzn=mzn: mzn.rate(x, a, a_dot), inner=inner)
        t_step = median_time(lambda x=x, mzn=mzn, stages=stages: mzn.step(x, stages.__getitem__, dt), inner=inner // 4)
        t_numpy = median_time(lambda x=x, mzn=reference, stages=stages: mzn.step(x, stages.__getitem__, dt),
                              inner=inner // 4)
        rows.append((f"{m}x{n}", t_dls, t_rate, t_step, t_step / t_dls, t_numpy, t_numpy / t_dls))
    return rows


def bench_kronecker(quick: bool) -> list[tuple]:
    rng = np.random.default_rng(1)
    rows = []
    for m, n in ((3, 3), (12, 28), (14, 28)):
        a, a_dot = rng.normal(size=(m, n)), rng.normal(size=(m, n))
        mixed = MZnn(gamma=10.0, damping=0.05, kernel="numpy")  # numpy both: the algorithms compared, not the kernels
        naive = KroneckerMZnn(gamma=10.0, damping=0.05, kernel="numpy")
        x = mixed.warm_start(a)
        stages = {0.0: (a, a_dot), 0.5e-3: (a + 0.5e-3 * a_dot, a_dot), 1e-3: (a + 1e-3 * a_dot, a_dot)}
        t_mixed = median_time(lambda x=x, stages=stages, mixed=mixed: mixed.step(x, stages.__getitem__, 1e-3), inner=20)
        t_naive = median_time(lambda x=x, stages=stages, naive=naive: naive.step(x, stages.__getitem__, 1e-3),
                              inner=2 if n > 3 else 20, samples=5 if quick else 9)
        rows.append((f"{m}x{n}", f"{m * n}x{m * n}", t_mixed, t_naive, t_naive / t_mixed))
    return rows


def circle_sample(t: float) -> TaskSample:
    w, r, c = 2 * np.pi, 0.25, (1.45, 0.0)
    return TaskSample("ee", [c[0] + r * np.cos(w * t), c[1] + r * np.sin(w * t), 0.0], quaternion_from_rpy(0, 0, 0),
                      [-r * w * np.sin(w * t), r * w * np.cos(w * t), 0.0], np.zeros(3),
                      [-r * w * w * np.cos(w * t), -r * w * w * np.sin(w * t), 0.0], np.zeros(3))


def bench_clik(quick: bool) -> list[tuple]:
    robot = RobotModel(URDF)
    stack = TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y"))])
    q0 = np.array([-0.107, -0.55, 2.107])
    rows = []
    steps = 2000  # more than any timing loop takes: the reference never jumps back
    references = [{"ee": circle_sample(k * 1e-3)} for k in range(steps + 1)]
    for label, kind, params in (("ours: CLIK RK4 + M-ZNN", "mzn", {"gamma": 10.0, "damping": 0.05}),
                                ("ours: CLIK RK4 + M-ZNN, numpy kernel", "mzn",
                                 {"gamma": 10.0, "damping": 0.05, "kernel": "numpy"}),
                                ("ours: CLIK RK4 + DLS", "dls", {"damping": 0.05}),
                                ("ours: CLIK RK4 + pinv", "pinv", {})):
        solver = ClikSolver(robot, stack, make_inverse(kind, **params), 20.0)
        solver.reset(q0, references[0])
        counter = iter(range(1, 10 ** 9))

        def one_step(solver=solver, counter=counter):
            k = next(counter)
            solver.step(references[k - 1], references[k], 1e-3)

        rows.append((label, median_time(one_step, inner=20, samples=9 if quick else 15)))

    # Pinocchio-based DLS CLIK step (explicit Euler, the Pinocchio IK example on the same task)
    model, data = robot.model, robot.model.createData()
    frame, base = model.getFrameId("ee_link"), model.getFrameId("base_link")
    state = {"q": robot.full_q(q0), "k": 0}

    def pinocchio_dls_step():
        k = state["k"] = state["k"] % steps + 1
        target = references[k]["ee"]
        pin.forwardKinematics(model, data, state["q"])
        pin.updateFramePlacements(model, data)
        rotation = data.oMf[base].rotation
        position = rotation.T @ (data.oMf[frame].translation - data.oMf[base].translation)
        jac = rotation.T @ pin.computeFrameJacobian(model, data, state["q"], frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
        error = target.position[:2] - position[:2]
        a = jac[:2]
        v = a.T @ np.linalg.solve(a @ a.T + 0.05 ** 2 * np.eye(2), target.linear_velocity[:2] + 20.0 * error)
        state["q"] = pin.integrate(model, state["q"], v * 1e-3)

    rows.append(("Pinocchio DLS CLIK step (Euler)", median_time(pinocchio_dls_step, inner=50, samples=9 if quick else 15)))

    try:
        import pybullet as p
    except ImportError:  # pragma: no cover - pybullet is a project dependency
        rows.append(("PyBullet calculateInverseKinematics", float("nan")))
        return rows
    with silenced_stdout():
        client = p.connect(p.DIRECT)
        body = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=client)
    ee_index = next(i for i in range(p.getNumJoints(body, physicsClientId=client))
                    if p.getJointInfo(body, i, physicsClientId=client)[12].decode() == "ee_link")
    movable = [i for i in range(p.getNumJoints(body, physicsClientId=client))
               if p.getJointInfo(body, i, physicsClientId=client)[2] != p.JOINT_FIXED]
    for i, value in zip(movable, q0, strict=True):
        p.resetJointState(body, i, float(value), physicsClientId=client)
    world_of_base = pin.SE3(pin.utils.rpyToMatrix(np.pi / 2, 0.0, 0.0), np.zeros(3))

    def pybullet_ik():
        k = state["k"] = state["k"] % steps + 1
        target = world_of_base.act(references[k]["ee"].position)
        return p.calculateInverseKinematics(body, ee_index, target.tolist(), physicsClientId=client)

    rows.append(("PyBullet calculateInverseKinematics", median_time(pybullet_ik, inner=50, samples=9 if quick else 15)))
    check = np.array(pybullet_ik())
    p.disconnect(client)
    rows.append(("(PyBullet IK solution sanity: joints)", float(np.abs(check).max())))
    return rows


def planar_chain_urdf(n: int, total_length: float = 2.4) -> str:
    length = total_length / n
    links, joints = ['<link name="base_link"/>'], []
    parent = "base_link"
    for i in range(1, n + 1):
        links.append(f'<link name="l{i}"><inertial><origin xyz="{length / 2} 0 0"/><mass value="1"/>'
                     f'<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>')
        origin = 0.0 if i == 1 else length
        joints.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
                      f'<origin xyz="{origin} 0 0"/><axis xyz="0 0 1"/>'
                      '<limit lower="-6.3" upper="6.3" effort="100" velocity="30"/></joint>')
        parent = f"l{i}"
    links.append('<link name="ee_link"/>')
    joints.append(f'<joint name="ee_joint" type="fixed"><parent link="{parent}"/><child link="ee_link"/>'
                  f'<origin xyz="{length} 0 0"/></joint>')
    return '<?xml version="1.0"?>\n<robot name="chain">' + "".join(links + joints) + "</robot>"


def bench_chains(quick: bool) -> list[tuple]:
    rows = []
    sizes = (3, 5, 10, 20, 30, 50, 75, 100) if not quick else (3, 10, 30, 100)
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            path = Path(tmp) / f"chain_{n}.urdf"
            path.write_text(planar_chain_urdf(n))
            robot = RobotModel(path)
            stack = TaskStack([FrameTask("ee", "ee_link", "base_link", ("x", "y", "rz"))])
            q0 = np.full(n, 0.6 / n * 3)
            start = stack.measure(robot.configuration(q0))["ee"]
            references = []
            for k in range(401):
                t = k * 1e-3
                offset = 0.05 * np.array([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t) - 1, 0.0])
                velocity = 0.05 * 2 * np.pi * np.array([np.cos(2 * np.pi * t), -np.sin(2 * np.pi * t), 0.0])
                references.append({"ee": TaskSample("ee", start.position + offset, start.quaternion_xyzw, velocity)})
            solver = ClikSolver(robot, stack, make_inverse("mzn", gamma=10.0, damping=0.05), 20.0)
            solver.reset(q0, references[0])
            counter = iter(range(1, 10 ** 9))

            def one_step(solver=solver, counter=counter, references=references):
                k = next(counter)
                solver.step(references[k - 1], references[k], 1e-3)

            t_clik = median_time(one_step, inner=5 if n > 30 else 10, samples=7 if quick else 11)
            data = robot.model.createData()
            a = stack.jacobian(robot.configuration(q0, data=data))
            a_dot = np.random.default_rng(n).normal(size=a.shape)
            mzn = MZnn(10.0, 0.05)
            x = mzn.warm_start(a)
            stages = {0.0: (a, a_dot), 0.5e-3: (a + 0.5e-3 * a_dot, a_dot), 1e-3: (a + 1e-3 * a_dot, a_dot)}
            t_step = median_time(lambda mzn=mzn, x=x, stages=stages: mzn.step(x, stages.__getitem__, 1e-3), inner=50)
            t_dls = median_time(lambda a=a: dls_inverse(a, 0.05), inner=200)
            t_jac = median_time(lambda robot=robot, stack=stack, q0=q0, data=data:
                                stack.jacobian(robot.configuration(q0, data=data)), inner=20)
            rows.append((n, t_clik, t_jac, t_step, t_dls))
    return rows


def atlas_solver():
    """The IK of atlas_com (its nd_ik parameters, as the node builds it) and its start configuration."""
    import yaml

    from nd_ik.config import IkConfig, joint_weights
    from nd_ik.humanoid import HumanoidTasks
    from nd_ik.inverses import WeightedInverse
    from nd_model.robots import resolve_urdf

    scenario = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "atlas_com.yaml").read_text())
    config = IkConfig.from_params(scenario["nd_ik"]["ros__parameters"])
    robot = RobotModel(resolve_urdf(config.model.robot.urdf, "nd_ik.robot.urdf"), floating_base=True)
    stack = HumanoidTasks(robot, config.humanoid_tasks()).stack
    start = scenario["nd_sim_bridge"]["ros__parameters"]["robot.initial_positions"]  # a map keyed by joint name
    q0 = np.array([float(start[name]) for name in robot.joint_names])  # PyYAML reads -1e-05 as a string
    inverse = WeightedInverse(make_inverse(config.inverse), joint_weights(config, robot.joint_names))  # as nd_ik.node
    return robot, stack, ClikSolver.from_params(robot, stack, inverse, config.clik), q0


def bench_atlas(quick: bool) -> list[tuple]:
    robot, stack, solver, q0 = atlas_solver()
    start = stack.measure(robot.configuration(q0))
    steps = 1000
    references = []
    for k in range(steps + 1):  # the COM moves down along z at 2 cm/s; the rest holds
        t = k * 1e-3
        com = start["com"]
        moved = TaskSample("com", com.position + np.array([0.0, 0.0, -0.02 * t]), com.quaternion_xyzw,
                           np.array([0.0, 0.0, -0.02]))
        references.append({**start, "com": moved})
    solver.reset(q0, references[0])
    counter = iter(range(1, 10 ** 9))

    def one_step(solver=solver, counter=counter):
        k = next(counter)
        solver.step(references[k - 1], references[k], 1e-3)

    samples = 7 if quick else 11
    rows = [("ours: CLIK RK4 + weighted M-ZNN, posture (atlas_com)", median_time(one_step, inner=10, samples=samples))]
    state = {"q": q0.copy(), "k": 0}

    def dls_step():
        k = state["k"] = state["k"] % steps + 1
        configuration = robot.configuration(state["q"], data=solver._data)
        a = stack.jacobian(configuration)
        rate = stack.target_rate(references[k]) + 20.0 * stack.error(configuration, references[k])
        state["q"] = state["q"] + 1e-3 * (dls_inverse(a, 0.01) @ rate)

    rows.append(("DLS CLIK step (Euler), same TaskStack (Pinocchio)", median_time(dls_step, inner=20, samples=samples)))
    return rows


def plot_chains(rows: list[tuple], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = [r[0] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for index, label in ((1, "CLIK step (RK4 + M-ZNN, [x, y, theta])"), (2, "FK + task Jacobian (Pinocchio)"),
                         (3, "M-ZNN RK4 step alone (3 x N)"), (4, "direct DLS solve (3 x N)")):
        ax.loglog(n, [r[index] * 1e6 for r in rows], "o-", label=label)
    ax.set_xlabel("joints N")
    ax.set_ylabel("time per call (us)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer samples (a smoke run)")
    args = parser.parse_args()
    print(f"# bench_ik on {platform.processor() or platform.machine()}, numpy {np.__version__}, pinocchio {pin.__version__}")

    print("\n## 1. one M-ZNN RK4 step (fused kernel; numpy reference) vs one direct DLS solve (target <= 4x)")
    print(f"{'A':>7s} {'DLS solve us':>13s} {'M-ZNN rhs us':>13s} {'RK4 step us':>12s} {'step/DLS':>9s}"
          f" {'numpy RK4 step us':>18s} {'numpy/DLS':>10s}")
    steps_vs_dls = bench_step_vs_dls(args.quick)
    for shape, t_dls, t_rate, t_step, ratio, t_once, ratio_once in steps_vs_dls:
        print(f"{shape:>7s} {t_dls * 1e6:13.2f} {t_rate * 1e6:13.2f} {t_step * 1e6:12.2f} {ratio:8.2f}x"
              f" {t_once * 1e6:18.2f} {ratio_once:9.1f}x")

    print("\n## 2. Kronecker-naive (eq. 6.36, NM x NM solve) vs mixed-product matrix form (eq. 8.6), per RK4 step")
    print(f"{'A':>7s} {'Kronecker':>10s} {'mixed us':>10s} {'naive us':>12s} {'naive/mixed':>12s}")
    kronecker = bench_kronecker(args.quick)
    for shape, kron, t_mixed, t_naive, ratio in kronecker:
        print(f"{shape:>7s} {kron:>10s} {t_mixed * 1e6:10.1f} {t_naive * 1e6:12.1f} {ratio:11.0f}x")

    print("\n## 3. one IK step on the three-link arm, [x, y] task")
    rows = bench_clik(args.quick)
    reference = rows[0][1]
    for label, t in rows:
        if label.startswith("("):
            print(f"{label:42s} {t:10.3f}")
        else:
            print(f"{label:42s} {t * 1e6:10.1f} us   {t / reference:5.2f}x ours(M-ZNN)")

    print("\n## 4. cost vs joints N (planar chains, [x, y, theta] task)")
    chains = bench_chains(args.quick)
    print(f"{'N':>4s} {'CLIK step us':>13s} {'FK+J us':>9s} {'M-ZNN step us':>14s} {'DLS us':>8s}")
    for n, t_clik, t_jac, t_step, t_dls in chains:
        print(f"{n:4d} {t_clik * 1e6:13.1f} {t_jac * 1e6:9.1f} {t_step * 1e6:14.1f} {t_dls * 1e6:8.1f}")
    RESULTS.mkdir(parents=True, exist_ok=True)
    plot_chains(chains, RESULTS / "ik_cost_vs_joints.png")
    print(f"\nplot: {RESULTS / 'ik_cost_vs_joints.png'}")

    print("\n## 5. one IK step on Atlas, 12 x 28 (atlas_com's IK)")
    atlas = bench_atlas(args.quick)
    for label, t in atlas:
        print(f"{label:55s} {t * 1e6:10.1f} us   {t / atlas[-1][1]:5.2f}x the DLS step")

    write_results("ik", {
        "mzn_step_vs_dls": {shape: {"dls_us": d * 1e6, "rhs_us": r * 1e6, "rk4_step_us": st * 1e6, "step_over_dls": ra,
                                    "numpy_rk4_step_us": o * 1e6, "numpy_step_over_dls": ro}
                            for shape, d, r, st, ra, o, ro in steps_vs_dls},
        "kronecker_vs_mixed": {shape: {"mixed_us": m * 1e6, "naive_us": nv * 1e6, "naive_over_mixed": ra}
                               for shape, _, m, nv, ra in kronecker},
        "three_link_step_us": {label: t * 1e6 for label, t in rows if not label.startswith("(")},
        "three_link_mzn_clik_over_pinocchio_dls": rows[0][1] / dict(rows)["Pinocchio DLS CLIK step (Euler)"],
        "cost_vs_joints_us": {str(n): {"clik_step": c * 1e6, "fk_jacobian": j * 1e6, "mzn_step": m * 1e6, "dls": d * 1e6}
                              for n, c, j, m, d in chains},
        "atlas_12x28_step_us": {label: t * 1e6 for label, t in atlas},
        "atlas_mzn_clik_over_dls_step": atlas[0][1] / atlas[1][1],
    })


if __name__ == "__main__":
    main()
