"""ROS-free prototype of the Atlas scenarios (thesis 8.5.1): harness start, standing, COM z sinusoid.

PyBullet at 1 kHz (nd_sim_bridge.world.SimWorld), a plain weighted DLS CLIK on the humanoid task
vector (nd_ik.humanoid; a stand-in for the M-ZNN), PD + load-shared gravity (nd_control.load_sharing).
Every metric is measured on the simulated robot (PyBullet link poses and COM), not the IK's state.

    python bench/atlas_prototype.py --scenario atlas_stand
    python bench/atlas_prototype.py --scenario atlas_com
    python bench/atlas_prototype.py --scenario atlas_com --com-mean-z 0.745 --com-amplitude-z 0.125  # band probe
    python bench/atlas_prototype.py --step-benchmark                  # wall time of bare PyBullet stepping

Sign conventions: URDF axes (x forward, y left, z up); the tasks are expressed in the left foot's
link frame (``l_foot``, at the ankle, 0.081 m above the sole), the left foot being the support foot.
The right (swing) foot's target is (0, -0.27, 0) with zero relative rotation; the COM target is
x = 0.043 m, y = -0.135 m (half the foot separation, towards the right foot), z = 0.7 + 0.1 cos(2 pi t / 12) m
(starting at the top, as in the thesis's figure 8.8). The thesis's y = +0.27 / +0.135 are in its own frame.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nd_common.records import TaskSample
from nd_control.joint_gains import capped_pd_gains, effective_joint_inertia
from nd_control.load_sharing import LoadSharedGravity
from nd_ik.humanoid import HumanoidTasks, JointWeights
from nd_model.robot_model import RobotModel
from nd_model.robots.atlas import ATLAS_URDF
from nd_sim_bridge.world import HarnessSpec, SimWorld, WorldSpec

DT_S = 0.001
FOOT_SEPARATION_M = 0.27
#: Start posture: knees bent, arms down beside the body; ely/wry (lower limit 0) start inside.
START_POSTURE = {
    "l_leg_hpy": -0.35, "r_leg_hpy": -0.35, "l_leg_kny": 0.7, "r_leg_kny": 0.7, "l_leg_aky": -0.35, "r_leg_aky": -0.35,
    "l_arm_shx": -1.3, "r_arm_shx": 1.3, "l_arm_ely": 0.3, "r_arm_ely": 0.3, "l_arm_elx": 0.5, "r_arm_elx": -0.5,
    "l_arm_wry": 0.2, "r_arm_wry": 0.2,
}
LIMIT_MARGIN_RAD = 0.02


@dataclass
class NullSpacePosture:
    """q'_0 = k (q_posture - q), projected into the W-weighted null space of the tasks:
    q'_null = W^(-1/2) (I - A^# A) W^(1/2) q'_0, with A = J W^(-1/2) and A^# its (DLS) inverse."""

    def __init__(self, q_posture: np.ndarray, gain_per_s: float, weights: JointWeights) -> None:
        if gain_per_s < 0:
            raise ValueError(f"posture_gain_per_s must be >= 0, got {gain_per_s}")
        self.q_posture = np.asarray(q_posture, dtype=float).copy()
        self.gain_per_s = float(gain_per_s)
        self.weights = weights

    def joint_rate(self, q: np.ndarray, weighted_jacobian: np.ndarray, weighted_inverse: np.ndarray) -> np.ndarray:
        rate = self.gain_per_s * (self.q_posture - np.asarray(q))
        u0 = self.weights.sqrt * rate
        projected = u0 - weighted_inverse @ (weighted_jacobian @ u0)
        return self.weights.joint_rate(projected)


class PdLoadSharedGravityController:
    """tau = K_p (q_d - q) + K_d (q_d' - q') + tau_g(q), tau_g from :class:`LoadSharedGravity`,
    clamped to +-``torque_limits_n_m``.

    Works from joint states alone (the controller interface ``compute(t_s, q, qdot, q_d, qdot_d,
    qddot_d) -> tau``) in the support-foot frame: the reference foot is taken as flat on the ground,
    which fixes gravity's direction (see the module doc). ``base_rotation`` may be set to a measured
    base orientation (world from base) to drop that assumption.
    """

    def __init__(self, gravity: LoadSharedGravity, kp: Sequence[float] | np.ndarray, kd: Sequence[float] | np.ndarray,
                 torque_limits_n_m: Sequence[float] | np.ndarray) -> None:
        n = len(gravity.joint_names)
        self.joint_names = gravity.joint_names
        self.gravity = gravity
        self.kp, self.kd, self.torque_limits_n_m = (np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
                                                    for v in (kp, kd, torque_limits_n_m))
        if np.any(self.kp < 0) or np.any(self.kd < 0) or np.any(self.torque_limits_n_m <= 0):
            raise ValueError("gains must be >= 0 and torque limits > 0")
        self.base_rotation: np.ndarray | None = None
        self.support_fraction = 1.0  # share of the weight on the feet (0 while a harness holds the pelvis)
        self.saturations = 0

    def compute(self, t_s: float, q, qdot, q_d, qdot_d, qddot_d) -> np.ndarray:
        q, qdot, q_d, qdot_d = (np.asarray(v, dtype=float) for v in (q, qdot, q_d, qdot_d))
        tau = self.kp * (q_d - q) + self.kd * (qdot_d - qdot) + self.gravity.gravity_torques(q, self.base_rotation,
                                                                                          self.support_fraction)
        over = np.abs(tau) > self.torque_limits_n_m
        self.saturations += int(over.sum())
        return np.clip(tau, -self.torque_limits_n_m, self.torque_limits_n_m)


class ComSinusoid:
    """COM target in the support-foot frame: x, y constant, z = mean + amplitude cos(2 pi t / period)."""

    x_m: float = 0.043
    y_m: float = -FOOT_SEPARATION_M / 2
    mean_z_m: float = 0.7
    amplitude_z_m: float = 0.1
    period_s: float = 12.0

    def sample(self, t_s: float) -> TaskSample:
        w = 2 * np.pi / self.period_s
        z = self.mean_z_m + self.amplitude_z_m * np.cos(w * t_s)
        return TaskSample("com", [self.x_m, self.y_m, z],
                          linear_velocity=[0, 0, -self.amplitude_z_m * w * np.sin(w * t_s)],
                          linear_acceleration=[0, 0, -self.amplitude_z_m * w * w * np.cos(w * t_s)])


def constant_targets(com: TaskSample) -> dict[str, TaskSample]:
    return {"com": com, "torso": TaskSample("torso"), "swing_foot": TaskSample("swing_foot", [0.0, -FOOT_SEPARATION_M, 0.0])}


class WeightedDlsClik:
    """Prototype CLIK: q_d' = W^-1/2 A^# (x_d' + K e) + posture, A = J W^-1/2, A^# = A^T (A A^T + l^2 I)^-1."""

    def __init__(self, robot: RobotModel, tasks: HumanoidTasks, weights: JointWeights, posture: NullSpacePosture,
                 gain_per_s: float = 20.0, damping: float = 0.01) -> None:
        self.robot, self.tasks, self.weights, self.posture = robot, tasks, weights, posture
        self.gain_per_s, self.damping = gain_per_s, damping
        self.lower = robot.lower + LIMIT_MARGIN_RAD
        self.upper = robot.upper - LIMIT_MARGIN_RAD
        self._data = pin.Data(robot.model)
        self.task_error_norm = 0.0
        self.last_weighted_jacobian = np.zeros((tasks.dim, robot.n_joints))

    def rate(self, q: np.ndarray, targets: dict[str, TaskSample]) -> np.ndarray:
        configuration = self.robot.configuration(q, data=self._data)
        error = self.tasks.error(configuration, targets)
        self.task_error_norm = float(np.linalg.norm(error))
        weighted = self.weights.scale_jacobian(self.tasks.jacobian(configuration))
        inverse = weighted.T @ np.linalg.inv(weighted @ weighted.T + self.damping**2 * np.eye(weighted.shape[0]))
        self.last_weighted_jacobian = weighted
        u = inverse @ (self.tasks.target_rate(targets) + self.gain_per_s * error)
        return self.weights.joint_rate(u) + self.posture.joint_rate(q, weighted, inverse)

    def solve_static(self, q0: np.ndarray, targets: dict[str, TaskSample], iterations: int = 2000) -> np.ndarray:
        q = q0.copy()
        for _ in range(iterations):
            q = np.clip(q + 0.5 * self.rate(q, targets) / self.gain_per_s, self.lower, self.upper)  # damped Newton
            if self.task_error_norm < 1e-10:
                break
        return q


def base_pose_for_left_sole(robot: RobotModel, q: np.ndarray, sole_height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """World pose of the pelvis link that puts the left sole level at (0, 0, sole_height)."""
    configuration = robot.configuration(q)
    base_in_sole = configuration.frame_pose("l_foot_sole").inverse()
    world = pin.SE3(np.eye(3), np.array([0.0, 0.0, sole_height_m])) * base_in_sole
    return world.translation.copy(), pin.Quaternion(world.rotation).coeffs().copy()


def rotation_angle_deg(rotation: np.ndarray) -> float:
    return float(np.degrees(np.linalg.norm(pin.log3(rotation))))


def pose_matrix(position: np.ndarray, quaternion_xyzw: np.ndarray) -> pin.SE3:
    return pin.SE3(pin.Quaternion(np.asarray(quaternion_xyzw)).normalized().toRotationMatrix(), np.asarray(position))


@dataclass
class Setup:
    robot: RobotModel
    tasks: HumanoidTasks
    clik: WeightedDlsClik
    com_path: ComSinusoid
    q_start: np.ndarray
    start_error: float


def make_setup(args: argparse.Namespace) -> Setup:
    """Model, tasks, the prototype IK, and the start configuration: the IK solution of the t = 0 targets
    (COM at the top of the sinusoid) nearest the arms-down ``START_POSTURE``."""
    robot = RobotModel(ATLAS_URDF, floating_base=True)
    names = robot.joint_names
    tasks = HumanoidTasks(robot)
    weights = JointWeights.from_patterns(names)
    q_posture = np.clip(np.array([START_POSTURE.get(n, 0.0) for n in names]), robot.lower + LIMIT_MARGIN_RAD,
                        robot.upper - LIMIT_MARGIN_RAD)
    posture = NullSpacePosture(q_posture, args.posture_gain, weights)
    clik = WeightedDlsClik(robot, tasks, weights, posture, gain_per_s=args.clik_gain, damping=args.dls_damping)
    com_path = ComSinusoid(mean_z_m=args.com_mean_z, amplitude_z_m=args.com_amplitude_z, period_s=args.period)
    q_start = clik.solve_static(q_posture, constant_targets(com_path.sample(0.0)))
    return Setup(robot, tasks, clik, com_path, q_start, clik.task_error_norm)


def gains_for(setup: Setup, args: argparse.Namespace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(K_p, K_d, effective inertia) per joint at the start configuration, with ``--gain`` overrides."""
    names = setup.robot.joint_names
    inertia = effective_joint_inertia(setup.robot, setup.q_start)
    kp, kd = capped_pd_gains(names, inertia, DT_S, kp_nominal=args.kp, kd_nominal=args.kd,
                             kp_frequency_cap=args.kp_cap, kd_ratio_cap=args.kd_cap)
    for override in args.gain:  # PATTERN:KP:KD, e.g. *_leg_aky:1000:30
        pattern, kp_value, kd_value = override.split(":")
        for i, name in enumerate(names):
            if fnmatch.fnmatchcase(name, pattern):
                kp[i], kd[i] = float(kp_value), float(kd_value)
    return kp, kd, inertia


def run(args: argparse.Namespace) -> dict:
    setup = make_setup(args)
    robot, clik, com_path, q_start, start_error = setup.robot, setup.clik, setup.com_path, setup.q_start, setup.start_error
    names = robot.joint_names
    kp, kd, inertia = gains_for(setup, args)
    gravity = LoadSharedGravity(robot)
    controller = PdLoadSharedGravityController(gravity, kp, kd, robot.effort_limit)

    clearance = args.clearance
    base_position, base_orientation = base_pose_for_left_sole(robot, q_start, clearance)
    harness = HarnessSpec(enabled=True, lower_start_s=0.2, lower_duration_s=1.0, lower_by_m=clearance + args.press,
                          release_time_s=args.release)
    world = SimWorld(WorldSpec(str(ATLAS_URDF), fixed_base=False, time_step_s=DT_S, base_position_m=tuple(base_position),
                               base_orientation_xyzw=tuple(base_orientation), joint_names=names,
                               initial_positions=dict(zip(names, q_start, strict=True)), ground_plane=True,
                               ground_friction=args.friction, contact_links=("l_foot", "r_foot"), harness=harness))
    settle_s = args.settle
    if args.scenario == "atlas_stand":
        motion_start, end_s = None, args.release + args.stand_duration
    else:
        motion_start = args.release + settle_s
        end_s = motion_start + args.periods * args.period
    steps = round(end_s / DT_S)

    q_d, qdot_d = q_start.copy(), np.zeros(len(names))
    # The legs hang in the harness until both feet touch; then the feet take the weight over load_ramp_s
    # (support fraction 0 -> 1) before the release, so that the release transfers almost no load.
    touchdown_s: float | None = None
    controller.support_fraction = 0.0
    log = {k: [] for k in ("t", "com", "com_d", "torso_deg", "lfoot_tilt_deg", "rfoot_tilt_deg", "lsole", "rsole",
                           "base_z", "contact_l", "contact_r", "qdot_abs_max", "tau_sat", "joint_error",
                           "force_l", "force_r", "planned_fz", "kin_com", "kin_swing", "sim_swing")}
    chatter_sum, chatter_n, qdot_prev = np.zeros(len(names)), 0, np.zeros(len(names))
    at_limit, ik_error_max, cond_max = np.zeros(len(names), dtype=bool), 0.0, 0.0
    wall_start = time.perf_counter()
    ik_time = ctrl_time = sim_time = 0.0
    for k in range(steps):
        t = k * DT_S
        q, qdot = world.joint_positions_velocities()
        if t >= args.release:
            chatter_sum += (qdot - qdot_prev) ** 2
            chatter_n += 1
        qdot_prev = qdot
        # trajectory + IK
        t0 = time.perf_counter()
        if motion_start is not None and t >= motion_start:
            targets = constant_targets(com_path.sample(t - motion_start))
            qdot_new = clik.rate(q_d, targets)
            qddot_d = (qdot_new - qdot_d) / DT_S
            qdot_d = qdot_new
            q_d = np.clip(q_d + qdot_d * DT_S, clik.lower, clik.upper)
            at_limit |= (q_d <= clik.lower) | (q_d >= clik.upper)
            ik_error_max = max(ik_error_max, clik.task_error_norm)
        else:
            targets = constant_targets(com_path.sample(0.0))
            qddot_d = np.zeros(len(names))
        t1 = time.perf_counter()
        if touchdown_s is None and all(c.in_contact for c in world.contacts()):
            touchdown_s = t
        if touchdown_s is not None:
            controller.support_fraction = min(1.0, (t - touchdown_s) / args.load_ramp)
        tau = controller.compute(t, q, qdot, q_d, qdot_d, qddot_d)
        t2 = time.perf_counter()
        world.apply_efforts(tau)
        world.step()
        t3 = time.perf_counter()
        ik_time += t1 - t0
        ctrl_time += t2 - t1
        sim_time += t3 - t2
        if k % args.log_every == 0:
            if motion_start is not None and t >= motion_start:  # (an SVD, ~0.04 ms: not in the IK timing)
                cond_max = max(cond_max, float(np.linalg.cond(clik.last_weighted_jacobian)))
            lfoot = pose_matrix(*world.link_pose("l_foot"))
            rfoot = pose_matrix(*world.link_pose("r_foot"))
            torso = pose_matrix(*world.link_pose("utorso"))
            com_world = world.center_of_mass()
            contacts = {c.link: c for c in world.contacts()}
            log["t"].append(t)
            log["com"].append(lfoot.actInv(com_world))
            log["com_d"].append(targets["com"].position.copy())
            log["torso_deg"].append(rotation_angle_deg(lfoot.rotation.T @ torso.rotation))
            log["lfoot_tilt_deg"].append(float(np.degrees(np.arccos(np.clip(lfoot.rotation[2, 2], -1, 1)))))
            log["rfoot_tilt_deg"].append(float(np.degrees(np.arccos(np.clip(rfoot.rotation[2, 2], -1, 1)))))
            log["lsole"].append(world.link_pose("l_foot_sole")[0])
            log["rsole"].append(world.link_pose("r_foot_sole")[0])
            log["base_z"].append(world.base_pose()[0][2])
            log["contact_l"].append(contacts["l_foot"].in_contact)
            log["contact_r"].append(contacts["r_foot"].in_contact)
            log["qdot_abs_max"].append(np.abs(qdot))
            log["tau_sat"].append(int(np.sum(np.abs(tau) >= robot.effort_limit - 1e-9)))
            log["joint_error"].append(q_d - q)
            measured_configuration = robot.configuration(q)
            log["kin_com"].append(measured_configuration.point_in_base(measured_configuration.com(), "l_foot"))
            log["kin_swing"].append(measured_configuration.relative_pose("r_foot", "l_foot").translation.copy())
            log["sim_swing"].append(lfoot.actInv(rfoot.translation))
            log["force_l"].append(contacts["l_foot"].normal_force_n)
            log["force_r"].append(contacts["r_foot"].normal_force_n)
            log["planned_fz"].append([gravity.last_wrenches[s][2] for s in ("left", "right")])
    wall = time.perf_counter() - wall_start
    world.close()
    return summarise(args, log, names, kp, kd, inertia, q_start, start_error, motion_start, wall, end_s,
                     {"ik_ms_per_step": 1e3 * ik_time / steps, "control_ms_per_step": 1e3 * ctrl_time / steps,
                      "sim_ms_per_step": 1e3 * sim_time / steps,
                      "chatter_rms_rad_s": np.sqrt(chatter_sum / max(chatter_n, 1)),
                      "ik_joints_at_limit": [n for n, hit in zip(names, at_limit, strict=True) if hit],
                      "ik_task_error_max": ik_error_max, "ik_condition_max": cond_max})


def summarise(args, log, names, kp, kd, inertia, q_start, start_error, motion_start, wall, end_s, timing) -> dict:
    t = np.array(log["t"])
    com, com_d = np.array(log["com"]), np.array(log["com_d"])
    after_release = t >= args.release
    measured = t >= (motion_start if motion_start is not None else args.release + args.settle)
    ref = np.argmax(measured)
    lsole, rsole = np.array(log["lsole"]), np.array(log["rsole"])
    slip_l = np.linalg.norm(lsole[measured, :2] - lsole[ref, :2], axis=1).max()
    slip_r = np.linalg.norm(rsole[measured, :2] - rsole[ref, :2], axis=1).max()
    base_z = np.array(log["base_z"])
    qdot_max = np.array(log["qdot_abs_max"])[after_release].max(axis=0)
    err = com[measured] - com_d[measured]
    if args.series:
        every = max(1, len(t) // args.series)
        for i in range(0, len(t), every):
            e = 1e3 * (com[i] - com_d[i])
            print(f"t {t[i]:6.2f} com_err_mm {e[0]:7.2f} {e[1]:7.2f} {e[2]:7.2f} com_z {com[i, 2]:.4f} "
                  f"torso_deg {log['torso_deg'][i]:.3f} base_z {base_z[i]:.4f} "
                  f"contact {int(log['contact_l'][i])}{int(log['contact_r'][i])}", file=sys.stderr)
    chatter = timing.pop("chatter_rms_rad_s")
    worst = np.argsort(chatter)[::-1][:4]
    result = {
        "scenario": args.scenario,
        "chatter_worst_rms_rad_s_per_step": {names[i]: round(float(chatter[i]), 5) for i in worst},
        "start_ik_error": start_error,
        "fell": bool(base_z[after_release].min() < 0.5),
        "base_z_at_release_m": float(base_z[np.argmax(after_release)]),
        # base height drift: from its value at the end of the settling time, and from the release
        "base_z_drift_m": float(np.abs(base_z[measured] - base_z[ref]).max()) if motion_start is None else None,
        "base_z_drift_from_release_m": float(np.abs(base_z[after_release] - base_z[np.argmax(after_release)]).max())
        if motion_start is None else None,
        "slip_left_mm": 1e3 * float(slip_l), "slip_right_mm": 1e3 * float(slip_r),
        "min_contact_fraction": float(min(np.mean(np.array(log["contact_l"])[measured]),
                                          np.mean(np.array(log["contact_r"])[measured]))),
        "foot_tilt_max_deg": float(max(np.max(np.array(log["lfoot_tilt_deg"])[measured]),
                                       np.max(np.array(log["rfoot_tilt_deg"])[measured]))),
        "torso_error_max_deg": float(np.max(np.array(log["torso_deg"])[measured])),
        "torso_error_rms_deg": float(np.sqrt(np.mean(np.array(log["torso_deg"])[measured] ** 2))),
        "com_rms_mm": (1e3 * np.sqrt(np.mean(err**2, axis=0))).round(3).tolist(),
        "com_max_mm": (1e3 * np.abs(err).max(axis=0)).round(3).tolist(),
        "com_mean_error_mm": (1e3 * err.mean(axis=0)).round(3).tolist(),
        "com_z_range_m": [float(com[measured, 2].min()), float(com[measured, 2].max())],
        "saturated_samples": int(np.sum(np.array(log["tau_sat"]) > 0)),
        "wall_s_per_sim_s": wall / end_s,
        **timing,
        "qdot_max_after_release": dict(zip(names, qdot_max.round(3).tolist(), strict=True)),
    }
    if args.verbose:
        result["gains"] = {n: {"kp": float(a), "kd": float(b), "inertia": float(c)}
                           for n, a, b, c in zip(names, kp, kd, inertia, strict=True)}
        result["q_start"] = dict(zip(names, np.round(q_start, 4).tolist(), strict=True))
        joint_error_mrad = 1e3 * np.array(log["joint_error"])[measured].mean(axis=0)
        result["mean_joint_error_mrad"] = dict(zip(names, joint_error_mrad.round(3).tolist(), strict=True))
        result["mean_normal_force_n"] = [float(np.mean(np.array(log[k])[measured])) for k in ("force_l", "force_r")]
        result["kin_com_minus_sim_com_mm"] = (1e3 * (np.array(log["kin_com"]) - com)[measured].mean(axis=0)).tolist()
        result["kin_swing_mm"] = (1e3 * np.array(log["kin_swing"])[measured].mean(axis=0)).tolist()
        result["sim_swing_mm"] = (1e3 * np.array(log["sim_swing"])[measured].mean(axis=0)).tolist()
        result["mean_planned_fz_n"] = np.array(log["planned_fz"])[measured].mean(axis=0).tolist()
    return result


def step_benchmark(args: argparse.Namespace, seconds: float = 5.0) -> dict:
    """Wall time per simulated second of PyBullet stepping Atlas at 1 kHz while it stands on the plane
    (start configuration, feet on the ground, PD around it with the load-shared gravity torques of the
    start computed once, so the control costs nothing): bare ``step``, and step + the state reads a
    bridge does every step (joints, base pose, two contact queries)."""
    setup = make_setup(args)
    robot, q_start, names = setup.robot, setup.q_start, setup.robot.joint_names
    kp, kd, _ = gains_for(setup, args)
    tau_gravity = LoadSharedGravity(robot).gravity_torques(q_start)
    base_position, base_orientation = base_pose_for_left_sole(robot, q_start, 0.0)
    world = SimWorld(WorldSpec(str(ATLAS_URDF), fixed_base=False, time_step_s=DT_S, base_position_m=tuple(base_position),
                               base_orientation_xyzw=tuple(base_orientation), joint_names=names,
                               initial_positions=dict(zip(names, q_start, strict=True)), ground_plane=True,
                               contact_links=("l_foot", "r_foot")))
    steps = round(seconds / DT_S)
    bare = with_io = 0.0
    for _ in range(steps):
        q, qdot = world.joint_positions_velocities()
        world.apply_efforts(kp * (q_start - q) - kd * qdot + tau_gravity)
        start = time.perf_counter()
        world.step()
        bare += time.perf_counter() - start
        start = time.perf_counter()
        world.joint_positions_velocities()
        world.base_pose()
        world.contacts()
        with_io += time.perf_counter() - start
    standing = bool(world.base_pose()[0][2] > base_position[2] - 0.02)
    world.close()
    return {"bare_step_wall_s_per_sim_s": bare / seconds, "state_reads_wall_s_per_sim_s": with_io / seconds,
            "step_plus_state_reads_wall_s_per_sim_s": (bare + with_io) / seconds, "still_standing": standing}


def gains_yaml(args: argparse.Namespace) -> str:
    """The per-joint PD gains of the prototype as a YAML snippet (model joint order)."""
    setup = make_setup(args)
    names = setup.robot.joint_names
    kp, kd, inertia = gains_for(setup, args)
    lines = [f"# Atlas PD gains at dt = {DT_S * 1e3:g} ms: nominal Kp {args.kp:g} N m/rad, Kd {args.kd:g} N m s/rad,",
             "# capped per joint by the effective inertia I = 1/(M^-1)_jj at the start configuration (nd_control.joint_gains):",
             f"# Kp <= ({args.kp_cap:g}/dt)^2 I, Kd <= {args.kd_cap:g} I/dt. Chatter sets in near Kd dt/I = 1.5 (wrists first).",
             "atlas_pd_gains:",
             "  joint_names: [" + ", ".join(names) + "]",
             "  kp: [" + ", ".join(f"{v:.4g}" for v in kp) + "]",
             "  kd: [" + ", ".join(f"{v:.4g}" for v in kd) + "]",
             "  # per joint, with the effective inertia (kg m^2) the caps used:",
             "  table:"]
    lines += [f"    {n}: {{kp: {a:.4g}, kd: {b:.4g}, inertia: {c:.4g}}}"
              for n, a, b, c in zip(names, kp, kd, inertia, strict=True)]
    return "\n".join(lines) + "\n"


#: main's numeric options and their defaults (an option's type is its default's: int or float).
NUMERIC_DEFAULTS = {
    "--release": 2.0, "--settle": 1.0, "--stand-duration": 20.0, "--periods": 2, "--period": 12.0,  # timing (s)
    "--com-mean-z": 0.7, "--com-amplitude-z": 0.1,  # the COM z sinusoid (m)
    "--clearance": 0.01, "--load-ramp": 0.3, "--press": 0.003, "--friction": 1.0,  # the harness start
    "--kp": 1000.0, "--kd": 50.0, "--kp-cap": 0.5, "--kd-cap": 0.5,  # joint PD gains and their caps
    "--clik-gain": 20.0, "--dls-damping": 0.01, "--posture-gain": 1.0, "--log-every": 10,
}
NUMERIC_HELP = {
    "--release": "harness release time (s)",
    "--settle": "standing time after release before the motion (s)",
    "--clearance": "sole height above the ground at start (m)",
    "--load-ramp": "feet take the weight over this time (s)",
    "--press": "harness lowers this far below touchdown (m)",
    "--kp-cap": "cap omega_n dt (Kp <= (cap/dt)^2 I)",
    "--kd-cap": "cap Kd dt / I",
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=("atlas_stand", "atlas_com"), default="atlas_com")
    for flag, default in NUMERIC_DEFAULTS.items():
        parser.add_argument(flag, type=type(default), default=default, help=NUMERIC_HELP.get(flag))
    parser.add_argument("--gain", action="append", default=[], help="override PATTERN:KP:KD (repeatable)")
    parser.add_argument("--verbose", action="store_true", help="also print the gains and the start configuration")
    parser.add_argument("--series", type=int, default=0, help="print about this many time-series rows to stderr")
    parser.add_argument("--step-benchmark", action="store_true")
    parser.add_argument("--gains-yaml", action="store_true", help="print the per-joint gain table as YAML and exit")
    args = parser.parse_args(argv)
    if args.gains_yaml:
        print(gains_yaml(args), end="")
        return 0
    result = step_benchmark(args) if args.step_benchmark else run(args)
    json.dump(result, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
