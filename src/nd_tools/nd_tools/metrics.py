"""The metrics every run writes (docs/ARCHITECTURE.md, Metrics), from a recording alone plus, when given, the
nodes' statistics files (real-time factor, saturations and rejected commands come from the bridge).

Errors are taken between samples of the same stamp: desired task poses (/nd_trajectory/reference,
points[0]) against actual ones (/nd_ik/task_state); desired joints (/nd_ik/joint_reference)
against measured ones (/joint_states). Orientation error = the angle of q_d^-1 q (deg); it is only
meaningful for tasks with an orientation target (position-only tasks report the actual frame's
orientation against an identity target).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from nd_tools import analysis
from nd_tools.analysis import JointSeries, RunData, WrenchSeries, match_times
from nd_tools.support_polygon import convex_hull, signed_margin, sole_box, sole_corners

BRIDGE = "nd_sim_bridge"
RECORDER = "nd_recorder"


def _f(value: Any) -> float | None:
    """JSON-safe float (NaN/inf -> None)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def rms(values: np.ndarray) -> float:
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.nanmean(values**2))) if values.size else math.nan


def quaternion_angle_deg(q_desired: np.ndarray, q_actual: np.ndarray) -> np.ndarray:
    """Angle (deg) of the rotation between two quaternion arrays (..., 4), sign-invariant."""
    qd = q_desired / np.linalg.norm(q_desired, axis=-1, keepdims=True)
    qa = q_actual / np.linalg.norm(q_actual, axis=-1, keepdims=True)
    dot = np.clip(np.abs(np.sum(qd * qa, axis=-1)), 0.0, 1.0)
    angle_deg: np.ndarray = np.degrees(2.0 * np.arccos(dot))
    return angle_deg


AXES = ("x", "y", "z")


def task_errors(data: RunData, task_rows: Mapping[str, Sequence[str]] | None = None,
                from_s: float | None = None) -> dict[str, dict[str, Any]]:
    """Per task: position error over the task's position rows (all three when ``task_rows`` does not
    say), per axis too, and orientation error for tasks with rotation rows; samples from ``from_s`` on."""
    desired, actual = data.task_desired, data.task_actual
    if desired is None or actual is None:
        return {}
    ia, ib = match_times(desired.t, actual.t)
    if from_s is not None:
        keep = desired.t[ia] >= from_s
        ia, ib = ia[keep], ib[keep]
    result: dict[str, dict[str, Any]] = {}
    for j, name in enumerate(desired.names):
        if name not in actual.names or not len(ia):
            continue
        k = actual.task(name)
        rows = tuple(task_rows[name]) if task_rows and name in task_rows else (*AXES, "rx", "ry", "rz")
        axes = [i for i, axis in enumerate(AXES) if axis in rows]
        entry: dict[str, Any] = {"samples": len(ia)}
        if axes:
            difference = desired.position[ia, j][:, axes] - actual.position[ib, k][:, axes]
            position_error = np.linalg.norm(difference, axis=-1)
            last = desired.t[ia] >= desired.t[ia][-1] - STEADY_TASK_WINDOW_S
            entry.update({"position_rms_m": _f(rms(position_error)), "position_max_m": _f(np.max(position_error)),
                          "position_rms_m_per_axis": {AXES[a]: _f(rms(difference[:, i])) for i, a in enumerate(axes)},
                          "position_rms_m_last_10s": _f(rms(position_error[last])),
                          "position_max_m_last_10s": _f(np.max(position_error[last]))})
        if any(r.startswith("r") for r in rows):
            angle_error = quaternion_angle_deg(desired.quaternion[ia, j], actual.quaternion[ib, k])
            entry.update({"orientation_rms_deg": _f(rms(angle_error)), "orientation_max_deg": _f(np.max(angle_error))})
        result[name] = entry
    return result


STEADY_TASK_WINDOW_S = 10.0  # issue 6: task RMS over the last 10 s
STEADY_JOINT_WINDOW_S = 5.0  # issue 6: joint tracking RMS over the last 5 s


def joint_metrics(data: RunData, period_s: float | None = None) -> dict[str, Any]:
    states = data.joint_states
    if states is None:
        return {}
    result: dict[str, Any] = {"names": states.names}
    qdot = np.abs(states.velocity)
    result["max_abs_velocity_rad_s"] = {n: _f(np.nanmax(qdot[:, i])) for i, n in enumerate(states.names)}
    result["max_abs_velocity_rad_s_all"] = _f(np.nanmax(qdot)) if qdot.size else None
    reference = data.joint_reference
    if reference is not None and set(states.names) <= set(reference.names):
        reference = reference.reorder(states.names)
        ia, ib = match_times(reference.t, states.t)
        if len(ia):
            error = reference.position[ia] - states.position[ib]
            result["tracking_rms_rad"] = {n: _f(rms(error[:, i])) for i, n in enumerate(states.names)}
            result["tracking_max_rad"] = {n: _f(np.nanmax(np.abs(error[:, i]))) for i, n in enumerate(states.names)}
            result["tracking_rms_rad_all"] = _f(rms(error))
            result["tracking_samples"] = len(ia)
            t = reference.t[ia]
            last = t >= t[-1] - STEADY_JOINT_WINDOW_S
            result["tracking_rms_rad_last_5s"] = {n: _f(rms(error[last, i])) for i, n in enumerate(states.names)}
            result["tracking_rms_rad_all_last_5s"] = _f(rms(error[last]))
        if period_s:
            result["reference_cycle_difference_rad"] = cycle_difference(reference.t, reference.position, period_s)
    return result


def cycle_difference(t: np.ndarray, values: np.ndarray, period_s: float) -> float | None:
    """max |v(t) - v(t - period)| over the last period: how far from periodic a signal still is."""
    if not len(t) or t[-1] - t[0] < 2 * period_s:
        return None
    last = t >= t[-1] - period_s
    earlier = np.searchsorted(t, t[last] - period_s)
    return _f(np.max(np.abs(values[last] - values[np.clip(earlier, 0, len(t) - 1)])))


def _scalar_summary(data: RunData, topic: str) -> dict[str, Any] | None:
    series = data.scalar(topic)
    if series is None or not len(series.value):
        return None
    finite = series.value[np.isfinite(series.value)]
    return {"max": _f(np.max(finite)) if finite.size else None,
            "median": _f(np.median(finite)) if finite.size else None,
            "final": _f(series.value[-1]), "samples": len(series.value)}


def effort_metrics(data: RunData, stats: Mapping[str, Any]) -> dict[str, Any]:
    result: dict[str, Any] = {}
    commands = data.joint_commands
    if commands is not None and commands.effort.size:
        tau = np.abs(commands.effort)
        result["max_abs_commanded_nm"] = {n: _f(np.nanmax(tau[:, i])) for i, n in enumerate(commands.names)}
        result["max_abs_commanded_nm_all"] = _f(np.nanmax(tau))
    states = data.joint_states
    if states is not None and np.isfinite(states.effort).any():
        applied = np.abs(states.effort)
        result["max_abs_applied_nm"] = {n: _f(np.nanmax(applied[:, i])) for i, n in enumerate(states.names)}
        result["max_abs_applied_nm_all"] = _f(np.nanmax(applied))
    saturations = stats.get(BRIDGE, {}).get("saturation_counts")
    if isinstance(saturations, Mapping):
        result["saturation_counts"] = dict(saturations)
        result["saturation_total"] = int(sum(saturations.values()))
    controller = stats.get("nd_control", {})
    if isinstance(controller, Mapping) and "saturations" in controller:
        # the controller clamps to the URDF limits before the bridge sees a command
        result["controller_clamped_samples"] = int(controller["saturations"])
        result["peak_abs_effort_nm"] = _f(controller.get("peak_abs_effort_n_m"))
    return result


def walking_metrics(data: RunData, fall_height_m: float | None = None) -> dict[str, Any] | None:
    if data.base_pose is None and not data.support_foot:
        return None
    result: dict[str, Any] = {}
    feet = [foot for _, foot in data.support_foot]
    switches = sum(1 for a, b in itertools.pairwise(feet) if a != b)
    result["support_switches"] = switches
    result["steps"] = switches
    if data.base_pose is not None and len(data.base_pose.t):
        position = data.base_pose.position
        result["distance_m"] = _f(np.linalg.norm(position[-1, :2] - position[0, :2]))
        threshold = fall_height_m if fall_height_m is not None else 0.6 * position[0, 2]
        below = position[:, 2] < threshold
        result["fall_height_m"] = _f(threshold)
        result["falls"] = int(np.sum(below[1:] & ~below[:-1]) + (1 if below[0] else 0))
    return result


def stance_metrics(data: RunData, from_s: float = 0.0) -> dict[str, Any] | None:
    """Floating-base stance from the simulator's topics, from ``from_s`` on (e.g. the harness release):
    base drift (height and horizontal) and, per foot, contact kept, lift-off samples and slip."""
    if data.base_pose is None and data.contacts is None:
        return None
    result: dict[str, Any] = {"from_s": _f(from_s)}
    if data.base_pose is not None and np.any(data.base_pose.t >= from_s):
        position = data.base_pose.position[data.base_pose.t >= from_s]
        result["base_height_at_start_m"] = _f(position[0, 2])
        result["base_height_drift_m"] = _f(np.max(np.abs(position[:, 2] - position[0, 2])))
        result["base_horizontal_drift_m"] = _f(np.max(np.linalg.norm(position[:, :2] - position[0, :2], axis=1)))
    contacts = data.contacts
    if contacts is not None and np.sum(contacts.t >= from_s) > 1:
        after = contacts.t >= from_s
        t = contacts.t[after]
        dt = np.diff(t, append=t[-1])
        feet = {}
        for i, foot in enumerate(contacts.names):
            touching = contacts.position[after, i] > 0.5
            slip = contacts.velocity[after, i]
            feet[foot] = {"contact_fraction": _f(np.mean(touching)), "lift_off_samples": int(np.sum(~touching)),
                          "slip_path_m": _f(np.sum(slip * dt)), "max_slip_speed_m_s": _f(np.max(slip)),
                          "min_normal_force_n": _f(np.min(contacts.effort[after, i]))}
        result["feet"] = feet
    return result


def sole_frame(robot: Any, link: str) -> str:
    """The frame that stands for a foot's footprint: ``<link>_sole`` (the sole's centre, as the
    project's Atlas has it) when the model has one, else the link itself."""
    sole = f"{link}_sole"
    return sole if robot.model.existFrame(sole) else link


def frame_poses_in_world(data: RunData, urdf: str | Path, frames: Sequence[str],
                         state_indices: Sequence[int] | np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
    """World positions (N, 3) and rotations (N, 3, 3) of model frames at the given samples of
    ``data.joint_states``: the simulator's base pose and joint states through the robot model
    (samples without a base pose of the same stamp are skipped). None without base pose or joints."""
    if data.base_pose is None or data.joint_states is None or not frames:
        return None
    import pinocchio as pin

    robot = _floating_model(urdf)
    states = data.joint_states
    order = [states.names.index(name) for name in robot.joint_names]
    i_state, i_pose = analysis.match_times(states.t, data.base_pose.t)
    pose_of = dict(zip(i_state.tolist(), i_pose.tolist(), strict=True))
    positions: dict[str, list[np.ndarray]] = {frame: [] for frame in frames}
    rotations: dict[str, list[np.ndarray]] = {frame: [] for frame in frames}
    data_buffer = robot.model.createData()
    for k in state_indices:
        if int(k) not in pose_of:
            continue
        j = pose_of[int(k)]
        pose = pin.XYZQUATToSE3(np.r_[data.base_pose.position[j], data.base_pose.quaternion[j]])
        configuration = robot.configuration(states.position[int(k)][order], base_pose=pose, data=data_buffer)
        for frame in frames:
            placement = configuration.frame_pose(frame)
            positions[frame].append(placement.translation.copy())
            rotations[frame].append(placement.rotation.copy())
    return {frame: (np.array(positions[frame]).reshape(-1, 3), np.array(rotations[frame]).reshape(-1, 3, 3))
            for frame in frames}


_MODELS: dict[str, Any] = {}


def _floating_model(urdf: str | Path) -> Any:
    """The floating-base robot model of a URDF (cached: metrics and plots of a run share it)."""
    from nd_model.robot_model import RobotModel

    key = str(Path(urdf).resolve())
    if key not in _MODELS:
        _MODELS[key] = RobotModel(urdf, floating_base=True)
    return _MODELS[key]


def foot_displacement(data: RunData, urdf: str | Path, links: Sequence[str], from_s: float = 0.0,
                      stride: int = 10) -> dict[str, dict[str, float | None]] | None:
    """How far each foot link moved in the world from ``from_s`` on (max horizontal and vertical, m):
    the simulator's base pose and joint states through the robot model (every ``stride``-th sample)."""
    if data.base_pose is None or data.joint_states is None or not links:
        return None
    i_state, _ = analysis.match_times(data.joint_states.t, data.base_pose.t)
    keep = i_state[data.joint_states.t[i_state] >= from_s][::stride]
    if len(keep) < 2:
        return None
    poses = frame_poses_in_world(data, urdf, links, keep)
    if poses is None:
        return None
    result = {}
    for link, (track, _) in poses.items():
        result[link] = {"max_horizontal_m": _f(np.max(np.linalg.norm(track[:, :2] - track[0, :2], axis=1))),
                        "max_vertical_m": _f(np.max(np.abs(track[:, 2] - track[0, 2])))}
    return result


def _runs(flags: np.ndarray) -> list[tuple[int, int, bool]]:
    """Maximal runs of equal values: (start, end exclusive, value)."""
    if not len(flags):
        return []
    edges = np.nonzero(np.diff(flags.astype(np.int8)))[0] + 1
    starts = np.r_[0, edges]
    ends = np.r_[edges, len(flags)]
    return [(int(a), int(b), bool(flags[a])) for a, b in zip(starts, ends, strict=True)]


def contact_onsets(t: np.ndarray, touching: np.ndarray, min_phase_s: float = 0.05) -> list[int]:
    """Sample indices where a foot lands: its first contact, then each contact after a lift-off.
    Contact or air phases shorter than ``min_phase_s`` are bounces and do not count."""
    touching = np.asarray(touching, dtype=bool).copy()
    t = np.asarray(t, dtype=float)

    def duration(a: int, b: int) -> float:
        return float((t[b] if b < len(t) else t[-1]) - t[a])

    # short air gaps between contacts are bounces: fill them; then short contacts are taps: drop them
    for a, b, value in _runs(touching):
        if not value and a > 0 and b < len(t) and duration(a, b) < min_phase_s:
            touching[a:b] = True
    for a, b, value in _runs(touching):
        if value and duration(a, b) < min_phase_s:
            touching[a:b] = False
    return [a for a, _, value in _runs(touching) if value]


@dataclass(frozen=True)
class Footprint:
    """Where a foot landed (ground truth): time of the contact onset, contact link, the sole frame's
    world position (m) and heading (yaw, rad) at that sample."""

    t: float
    link: str
    position: np.ndarray
    yaw: float


def footprints(data: RunData, urdf: str | Path, links: Sequence[str],
               min_phase_s: float = 0.05) -> list[Footprint]:
    """Every touchdown of the contact links in ``/nd_sim/contacts`` (the first contact included),
    in time order, with the sole's world pose from the base pose and joint states."""
    contacts, states = data.contacts, data.joint_states
    if contacts is None or states is None or data.base_pose is None:
        return []
    with_pose = set(analysis.match_times(states.t, data.base_pose.t)[0].tolist())
    robot = _floating_model(urdf)
    result = []
    for link in links:
        if link not in contacts.names:
            continue
        touching = contacts.position[:, contacts.names.index(link)] > 0.5
        onsets = [float(contacts.t[i]) for i in contact_onsets(contacts.t, touching, min_phase_s)]
        samples = np.clip(np.searchsorted(states.t, np.array(onsets) - 1e-9), 0, len(states.t) - 1).astype(int)
        kept = [(t, int(k)) for t, k in zip(onsets, samples, strict=True) if int(k) in with_pose]
        if not kept:
            continue
        frame = sole_frame(robot, link)
        poses = frame_poses_in_world(data, urdf, [frame], [k for _, k in kept])
        if poses is None:
            continue
        positions, rotations = poses[frame]
        result += [Footprint(t, link, position, float(np.arctan2(rotation[1, 0], rotation[0, 0])))
                   for (t, _), position, rotation in zip(kept, positions, rotations, strict=True)]
    result.sort(key=lambda footprint: (footprint.t, footprint.link))
    return result

def safe_start_metrics(data: RunData, stats: Mapping[str, Any]) -> dict[str, Any] | None:
    """The IK's approach to the first reference point and its joint-reference limiter (nd_ik.approach),
    with the simulated joints' peak |qdot| / URDF velocity limit during the approach and over the run."""
    ik = stats.get("nd_ik", {})
    if not isinstance(ik, Mapping) or "limits" not in ik:
        return None
    approach = dict(ik.get("approach") or {})
    limits = {k: v for k, v in dict(ik["limits"]).items() if k not in ("joints",)}
    states = data.joint_states
    names, velocity_limit = ik["limits"].get("joints"), ik["limits"].get("velocity_limit_rad_s")
    if states is not None and names and velocity_limit and set(names) <= set(states.names) and len(states.t):
        columns = [states.names.index(n) for n in names]
        ratio = np.abs(states.velocity[:, columns]) / np.asarray(velocity_limit, dtype=float)
        limits["arm_peak_velocity_over_limit"] = _f(np.nanmax(ratio))
        end_s = approach.get("end_s")
        if end_s is not None:
            during = states.t <= end_s
            approach["arm_peak_velocity_over_limit"] = _f(np.nanmax(ratio[during])) if during.any() else None
    return {"approach": approach, "limits": limits}


def recording_metrics(data: RunData, stats: Mapping[str, Any]) -> dict[str, Any]:
    result: dict[str, Any] = {"bag": str(data.path), "finished_cleanly": data.finished_cleanly,
                              "messages": int(sum(data.counts.values())), "duplicates_dropped": dict(data.duplicates)}
    published: dict[str, int] = {}
    for node, node_stats in stats.items():
        if node == RECORDER or not isinstance(node_stats, Mapping):
            continue
        for topic, count in (node_stats.get("published") or {}).items():
            published[topic] = published.get(topic, 0) + int(count)
    if published:
        missing = {t: n - data.counts.get(t, 0) for t, n in published.items() if n != data.counts.get(t, 0)}
        result["published_minus_recorded"] = missing
        result["complete"] = not missing
    recorder = stats.get(RECORDER, {})
    if isinstance(recorder, Mapping) and "lost_total" in recorder:
        result["lost"] = int(recorder["lost_total"])
    return result


def node_timing(stats: Mapping[str, Any]) -> dict[str, dict[str, float | None]]:
    """Each node's own compute time per tick (ms; from its stats file: the bag's log times are sim time)."""
    timing: dict[str, dict[str, float | None]] = {}
    for node, node_stats in sorted(stats.items()):
        if not isinstance(node_stats, Mapping) or not node_stats.get("ticks_timed"):
            continue
        timing[node] = {key: _f(node_stats.get(f"compute_ms_{key}")) for key in ("mean", "p50", "p95", "max")}
        timing[node]["ticks"] = node_stats["ticks_timed"]
    return timing


def compute(bag: str | Path | RunData, stats: Mapping[str, Any] | None = None,
            fall_height_m: float | None = None, task_rows: Mapping[str, Sequence[str]] | None = None,
            period_s: float | None = None, stance_from_s: float = 0.0,
            foot_model: tuple[str | Path, Sequence[str]] | None = None,
            walk: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """All metrics of one run as a JSON-ready dict (missing data -> missing keys or None).
    ``foot_model`` = (URDF, foot links) adds each foot's displacement in the world to ``stance``; ``walk``
    (keyword arguments of :func:`walk_metrics` but the data) adds ``walk``."""
    data = bag if isinstance(bag, RunData) else analysis.load_run(bag)
    stats = stats or {}
    times = [s.t for s in (data.joint_states, data.task_desired) if s is not None and len(s.t)]
    result: dict[str, Any] = {
        "recording": recording_metrics(data, stats),
        "sim_duration_s": _f(max(float(t[-1] - t[0]) for t in times)) if times else None,
        "tasks": task_errors(data, task_rows),
        "joints": joint_metrics(data, period_s),
        "condition_number": _scalar_summary(data, analysis.CONDITION_NUMBER),
        "mzn_residual": _scalar_summary(data, analysis.MZN_RESIDUAL),
        "task_error": _scalar_summary(data, analysis.TASK_ERROR),
        "filtered_error": _scalar_summary(data, analysis.FILTERED_ERROR),
        "weight_norm": _scalar_summary(data, analysis.WEIGHT_NORM),
        "effort": effort_metrics(data, stats),
    }
    bridge = stats.get(BRIDGE, {})
    if isinstance(bridge, Mapping):
        result["real_time_factor"] = _f(bridge.get("real_time_factor"))
        result["rejected_commands"] = bridge.get("rejected_commands_total")
        result["ignored_commands"] = bridge.get("ignored_commands_total")  # stamped for another tick
        # realtime: ticks without a new command since the previous one, and ticks in the safe state
        result["deadline_misses"] = bridge.get("deadline_misses")
        result["safe_state_ticks"] = bridge.get("safe_state_ticks")
    safe_start = safe_start_metrics(data, stats)
    if safe_start is not None:
        result.update(safe_start)
        if safe_start["approach"].get("end_s"):  # the experiment proper: from the end of the approach
            result["tasks_after_approach"] = task_errors(data, task_rows, from_s=safe_start["approach"]["end_s"])
    timing = node_timing(stats)
    if timing:
        result["node_compute_ms_per_tick"] = timing
    stance = stance_metrics(data, stance_from_s)
    if stance is not None:
        if foot_model is not None:
            displacement = foot_displacement(data, foot_model[0], foot_model[1], stance_from_s)
            if displacement is not None:
                stance["foot_displacement"] = displacement
        result["stance"] = stance
    margins = zmp_margins(data, foot_model[0], foot_model[1], stance_from_s) if foot_model is not None else None
    if margins is not None:
        result["zmp"] = zmp_summary(margins)
    pushes = push_metrics(data, fall_height_m, margins=margins)
    if pushes is not None:
        result["pushes"] = pushes
    not_started = stats.get(BRIDGE, {}).get("pushes_not_started")
    if not_started:  # a push started by a contact event that never came (e.g. the robot fell first)
        result["pushes_not_started"] = list(not_started)
    walking = walking_metrics(data, fall_height_m)
    if walking is not None:
        result["walking"] = walking
    accuracy = dnn_accuracy(data)
    if accuracy is not None:
        result["dnn_learned_vs_desired"] = accuracy
    if walk is not None:
        measured = walk_metrics(data, **walk)
        if measured is not None:
            result["walk"] = measured
    return result


# -- the DNN's accuracy and walking (issue 11) ---------------------------------------------------------------
def dnn_accuracy(data: RunData) -> dict[str, dict[str, Any]] | None:
    """Learned vs desired per task curve: the published reference (the DNN's output) against the designed
    curve at the DNN's phase (/nd_trajectory/dnn ``desired.<task>.<x|y|z>``), position norm RMS and max (m)."""
    dnn, reference = data.dnn, data.task_desired
    if dnn is None or reference is None:
        return None
    ia, ib = match_times(dnn.t, reference.t)
    if not len(ia):
        return None
    result: dict[str, dict[str, Any]] = {}
    for task in reference.names:
        axes = [i for i, axis in enumerate(AXES) if f"desired.{task}.{axis}" in dnn.labels]
        if not axes:
            continue
        desired = np.column_stack([dnn.column(f"desired.{task}.{AXES[i]}")[ia] for i in axes])
        learned = reference.position[ib, reference.task(task)][:, axes]
        error = np.linalg.norm(learned - desired, axis=1)
        result[task] = {"rms_m": _f(rms(error)), "max_m": _f(np.max(error)), "samples": len(ia),
                        "axes": [AXES[i] for i in axes]}
    return result or None


def _world_tracks(data: RunData, urdf: str | Path, frames: Sequence[str],
                  stride: int) -> tuple[np.ndarray, dict[str, tuple[np.ndarray, np.ndarray]], np.ndarray]:
    """Times and world poses (translation, rotation) of ``frames`` from the base pose and joint states,
    and the whole-robot COM (world) at those times."""
    import pinocchio as pin

    from nd_model.robot_model import RobotModel

    robot = RobotModel(urdf, floating_base=True)
    states, base_pose = data.joint_states, data.base_pose
    assert states is not None and base_pose is not None  # walk_metrics checked both
    order = [states.names.index(name) for name in robot.joint_names]
    i_state, i_pose = analysis.match_times(states.t, base_pose.t)
    keep = np.arange(0, len(i_state), stride)
    buffer = robot.model.createData()
    times = states.t[i_state[keep]]
    tracks = {f: (np.zeros((len(keep), 3)), np.zeros((len(keep), 3, 3))) for f in frames}
    com = np.zeros((len(keep), 3))
    for n, k in enumerate(keep):
        pose = pin.XYZQUATToSE3(np.r_[base_pose.position[i_pose[k]], base_pose.quaternion[i_pose[k]]])
        configuration = robot.configuration(states.position[i_state[k]][order], base_pose=pose, data=buffer)
        for f in frames:
            placement = configuration.frame_pose(f)
            tracks[f][0][n] = placement.translation
            tracks[f][1][n] = placement.rotation
        com[n] = configuration.com()
    return times, tracks, com


def detect_fall(base: analysis.PoseSeries, other_t: np.ndarray, from_s: float, fall_height_m: float | None = None,
                until_s: float = math.inf) -> dict[str, Any]:
    """A fall in [from_s, until_s]: the base below ``fall_height_m`` (default 0.6 x its first height) or
    a robot link other than the feet on the ground (``other_t``: the times of such contacts, already
    limited to the window). ``first_s``: the earliest of either, None without a fall."""
    threshold = fall_height_m if fall_height_m is not None else 0.6 * float(base.position[0, 2])
    low = base.position[:, 2] < threshold
    fell = np.nonzero(low & (base.t >= from_s) & (base.t <= until_s))[0]
    first = ([float(base.t[fell[0]])] if len(fell) else []) + ([float(other_t[0])] if len(other_t) else [])
    return {"base_height_threshold_m": _f(threshold), "base_low": bool(len(fell)),
            "other_link_contact": bool(len(other_t)), "first_s": _f(min(first)) if first else None}


def _intervals(t: np.ndarray, flag: np.ndarray) -> list[tuple[float, float]]:
    """[start, end) times of the runs where ``flag`` is true."""
    edges = np.diff(np.r_[0, flag.astype(int), 0])
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    return [(float(t[s]), float(t[min(int(e), len(t) - 1)])) for s, e in zip(starts, ends, strict=True)]


def _summary(values: np.ndarray) -> dict[str, float | None]:
    values = np.asarray(values, dtype=float)
    if not values.size:
        return {"rms": None, "max": None}
    return {"rms": _f(rms(values)), "max": _f(np.max(np.abs(values)))}


def walk_metrics(data: RunData, urdf: str | Path, walk_start_s: float, feet: Sequence[str] = ("l_foot", "r_foot"),
                 torso_frame: str = "utorso", step_length_m: float = 0.35, fall_height_m: float | None = None,
                 stride: int = 10, switch_window_s: float = 0.1) -> dict[str, Any] | None:
    """Walking from ground truth (the simulator's base pose, joint states and contacts), from ``walk_start_s``:
    steps (touchdowns on /nd_sim/contacts after >= 0.2 s in the air that moved the foot >= half a step in
    the world), distance, falls, errors per phase (double support = both feet in contact), stance-foot slip
    per stance, and what happens at the support switches (|q_d'| and cond(J) near them vs elsewhere)."""
    if data.base_pose is None or data.joint_states is None or data.contacts is None:
        return None
    result: dict[str, Any] = {"from_s": _f(walk_start_s)}
    times, tracks, com_world = _world_tracks(data, urdf, [*feet, torso_frame], stride)
    contacts = data.contacts
    walking = times >= walk_start_s
    # contact state at the track's times
    ic = np.clip(np.searchsorted(contacts.t, times), 0, len(contacts.t) - 1)
    in_contact = {foot: contacts.position[ic, contacts.names.index(foot)] > 0.5 for foot in feet}
    other = contacts.position[ic, contacts.names.index("other")] > 0.5 if "other" in contacts.names else \
        np.zeros(len(times), dtype=bool)
    base = data.base_pose
    start = int(np.searchsorted(base.t, walk_start_s))
    result["distance_m"] = _f(base.position[-1, 0] - base.position[min(start, len(base.t) - 1), 0])
    result["com_distance_m"] = _f(com_world[-1, 0] - com_world[np.argmax(walking), 0]) if walking.any() else None
    result["fall"] = detect_fall(base, times[other & walking], walk_start_s, fall_height_m)
    result["fell"] = result["fall"]["base_low"] or result["fall"]["other_link_contact"]
    fall_s = result["fall"]["first_s"]
    if fall_s is not None:
        walking &= times < fall_s  # steps, slip and errors up to the fall
    # steps
    touchdowns: list[dict[str, Any]] = []
    per_foot: dict[str, dict[str, Any]] = {}
    for foot in feet:
        position = tracks[foot][0]
        flag = in_contact[foot]
        last = position[np.argmax(walking)] if walking.any() else position[0]
        count = 0
        for lift_s, _ in _intervals(times, ~flag & walking):
            after = np.nonzero((times > lift_s) & flag)[0]
            air = (times[after[0]] - lift_s) if len(after) else 0.0
            if not len(after) or air < 0.2:
                continue
            land = position[min(after[0] + int(0.1 / max(times[1] - times[0], 1e-9)), len(times) - 1)]
            moved = float(np.linalg.norm(land[:2] - last[:2]))
            if moved >= 0.5 * step_length_m:
                count += 1
                touchdowns.append({"foot": foot, "t_s": _f(times[after[0]]), "moved_m": _f(moved),
                                   "landed_xy_m": [_f(v) for v in land[:2]]})
            last = land
        per_foot[foot] = {"steps": count, "final_xy_m": [_f(v) for v in position[-1, :2]],
                          "advance_x_m": _f(position[-1, 0] - position[np.argmax(walking), 0])}
    touchdowns.sort(key=lambda d: d["t_s"])
    result["steps_completed"] = len(touchdowns)
    result["touchdowns"] = touchdowns
    result["feet"] = per_foot
    # stance slip: each contact interval, the foot's horizontal drift from where it was 50 ms after touchdown
    slips: list[dict[str, Any]] = []
    for foot in feet:
        position = tracks[foot][0]
        for start_s, end_s in _intervals(times, in_contact[foot] & walking):
            inside = (times >= start_s + SLIP_SETTLE_S) & (times < end_s)
            slips += _slip(foot, start_s, end_s, position[inside])
    result["stance_slip_max_m"] = _f(max((s["slip_m"] for s in slips), default=math.nan))
    result["stance_slip_m"] = slips
    support = support_slips(times, {foot: tracks[foot][0] for foot in feet}, data.support_foot, walk_start_s,
                            fall_s if fall_s is not None else math.inf)
    result["support_slip_max_m"] = _f(max((s["slip_m"] for s in support), default=math.nan))
    result["support_slip_m"] = support
    # errors per phase, in the support frame (reference vs the measured task state)
    desired, actual = data.task_desired, data.task_actual
    if desired is not None and actual is not None:
        ia, ib = match_times(desired.t, actual.t)
        t = desired.t[ia]
        keep = (t >= walk_start_s) & (t < (fall_s if fall_s is not None else np.inf))
        jc = np.clip(np.searchsorted(contacts.t, t), 0, len(contacts.t) - 1)
        both = np.all([contacts.position[jc, contacts.names.index(f)] > 0.5 for f in feet], axis=0)
        phases = {"single_support": keep & ~both, "double_support": keep & both, "all": keep}
        errors: dict[str, Any] = {}
        for phase, mask in phases.items():
            entry: dict[str, Any] = {"samples": int(mask.sum()), "duration_s": _f(mask.sum() * np.median(np.diff(t)))
                                     if len(t) > 1 else None}
            for task in ("com", "torso", "swing_foot", "left_hand", "right_hand"):
                if task not in desired.names or task not in actual.names:
                    continue
                j, k = desired.task(task), actual.task(task)
                if task != "torso":
                    diff = desired.position[ia[mask], j] - actual.position[ib[mask], k]
                    if task.endswith("hand"):
                        diff = diff[:, :1]
                    entry[f"{task}_position_m"] = {**_summary(np.linalg.norm(diff, axis=1)),
                                                   "rms_per_axis": [_f(rms(diff[:, a])) for a in range(diff.shape[1])]}
                if task in ("torso", "swing_foot"):
                    angle = quaternion_angle_deg(desired.quaternion[ia[mask], j], actual.quaternion[ib[mask], k])
                    entry[f"{task}_orientation_deg"] = _summary(angle)
            errors[phase] = entry
        result["errors"] = errors
    # the switches: no spike in |q_d'| or cond(J)
    switch_times = [t for (t, a), (_, b) in itertools.pairwise(data.support_foot) if a != b]
    switch_times = switch_times if switch_times else [t for t, _ in data.support_foot[1:]]
    result["switches"] = len(switch_times)
    spikes: dict[str, Any] = {}
    reference = data.joint_reference
    if reference is not None and len(reference.t):
        speed = np.linalg.norm(reference.velocity, axis=1)
        spikes["joint_reference_speed_rad_s"] = _near_switches(reference.t, speed, switch_times, walk_start_s,
                                                               switch_window_s)
        jump = np.r_[0.0, np.linalg.norm(np.diff(reference.velocity, axis=0), axis=1)]
        spikes["joint_reference_speed_step_rad_s"] = _near_switches(reference.t, jump, switch_times, walk_start_s,
                                                                    switch_window_s)
    condition = data.scalar(analysis.CONDITION_NUMBER)
    if condition is not None and len(condition.t):
        spikes["condition_number"] = _near_switches(condition.t, condition.value, switch_times, walk_start_s,
                                                    switch_window_s)
    result["at_switches"] = spikes
    return result


SLIP_SETTLE_S = 0.05  # a slip is measured from this long after its interval began (the landing settles)


def _slip(foot: str, start_s: float, end_s: float, positions: np.ndarray) -> list[dict[str, Any]]:
    """One interval's slip: the largest horizontal drift of ``positions`` ((n, 3), world) from the first;
    [] for fewer than two samples."""
    if len(positions) < 2:
        return []
    drift = np.linalg.norm(positions[:, :2] - positions[0, :2], axis=1)
    return [{"foot": foot, "from_s": _f(start_s), "to_s": _f(end_s), "slip_m": _f(np.max(drift))}]


def support_slips(times: np.ndarray, positions: Mapping[str, np.ndarray], support_foot: Sequence[tuple[float, str]],
                  from_s: float, until_s: float, settle_s: float = SLIP_SETTLE_S) -> list[dict[str, Any]]:
    """The support foot's slip per support interval (from /nd_trajectory/support_foot: from the switch that
    made it the support to the next switch): its horizontal drift from where it was ``settle_s`` after the
    interval began. Unlike the contact-interval slip this leaves out the unloading foot's drag before it
    lifts (it is then the swing foot). Intervals are clipped to [from_s, until_s); feet not in
    ``positions`` (world positions at ``times``, (N, 3)) are skipped."""
    slips: list[dict[str, Any]] = []
    for k, (start_s, foot) in enumerate(support_foot):
        end_s = min(support_foot[k + 1][0] if k + 1 < len(support_foot) else math.inf, until_s, float(times[-1]))
        start_s = max(start_s, from_s)
        if foot not in positions or end_s <= start_s:
            continue
        slips += _slip(foot, start_s, end_s, positions[foot][(times >= start_s + settle_s) & (times <= end_s)])
    return slips


def _near_switches(t: np.ndarray, value: np.ndarray, switches: Sequence[float], from_s: float,
                   window_s: float) -> dict[str, float | None]:
    """max within ±window of a switch vs max and median elsewhere (after ``from_s``)."""
    after = t >= from_s
    near = np.zeros(len(t), dtype=bool)
    for s in switches:
        near |= np.abs(t - s) <= window_s
    inside, outside = value[after & near], value[after & ~near]
    return {"max_near_switches": _f(np.max(inside)) if inside.size else None,
            "max_elsewhere": _f(np.max(outside)) if outside.size else None,
            "median_elsewhere": _f(np.median(outside)) if outside.size else None}


# -- pushes and the measured ZMP --------------------------------------------------------------------------------
PUSH_SURVIVAL_WINDOW_S = 2.0  # a push is judged once the run went on this long after its end
ZMP_STRIDE = 10  # every 10th joint state (100 Hz at 1 ms): the support polygon costs a model evaluation


@dataclass(frozen=True)
class ZmpMargins:
    """The ZMP's signed margin (m, positive inside) to the support polygon over time, per sample the
    phase: both feet in contact or one (samples with neither, or without a COP, have NaN margins)."""

    t: np.ndarray
    margin_m: np.ndarray
    double_support: np.ndarray
    single_support: np.ndarray
    from_s: float


def zmp_margins(data: RunData, urdf: str | Path, feet: Sequence[str], from_s: float = 0.0,
                stride: int = ZMP_STRIDE) -> ZmpMargins | None:
    """The measured ZMP (/nd_sim/zmp) against the convex hull of the soles (each foot's collision box in
    the URDF) of the feet in contact (/nd_sim/contacts), from ``from_s`` on, every ``stride``-th state.
    None without the topics or a sole box for every foot."""
    if data.zmp is None or data.contacts is None or data.base_pose is None or data.joint_states is None:
        return None
    soles = {foot: sole_box(urdf, foot) for foot in feet if foot in data.contacts.names}
    if not soles or any(box is None for box in soles.values()):
        return None
    i_state, _ = match_times(data.joint_states.t, data.base_pose.t)
    keep = i_state[data.joint_states.t[i_state] >= from_s][::stride]
    times = data.joint_states.t[keep]
    iz, jz = match_times(times, data.zmp.t)
    ic, jc = match_times(times, data.contacts.t)
    if not len(iz) or not len(ic):
        return None
    poses = frame_poses_in_world(data, urdf, list(soles), keep)
    assert poses is not None  # base pose and joint states are there
    corners = {foot: sole_corners(box[0], box[1], *poses[foot]) for foot, box in soles.items() if box is not None}
    zmp = np.full((len(times), 3), np.nan)
    zmp[iz] = data.zmp.position[jz]
    touching = np.zeros((len(times), len(soles)), dtype=bool)
    for k, foot in enumerate(soles):
        touching[ic, k] = data.contacts.position[jc, data.contacts.names.index(foot)] > 0.5
    margin = np.full(len(times), np.nan)
    for n in range(len(times)):
        if not touching[n].any() or not np.all(np.isfinite(zmp[n])):
            continue
        points = np.concatenate([corners[foot][n] for k, foot in enumerate(soles) if touching[n, k]])
        margin[n] = signed_margin(zmp[n, :2], convex_hull(points))
    count = touching.sum(axis=1)
    return ZmpMargins(times, margin, count >= 2, count == 1, from_s)


def _margin_summary(values: np.ndarray) -> dict[str, Any]:
    finite = values[np.isfinite(values)]
    return {"samples": int(finite.size), "min_m": _f(np.min(finite)) if finite.size else None,
            "rms_m": _f(rms(finite)) if finite.size else None, "outside_samples": int(np.sum(finite < 0.0))}


def zmp_summary(margins: ZmpMargins) -> dict[str, Any]:
    """Min and RMS margin of the ZMP to the support polygon (m, positive inside), overall and per phase."""
    return {"from_s": _f(margins.from_s), "stride": ZMP_STRIDE,
            "no_cop_samples": int(np.sum(~np.isfinite(margins.margin_m))),
            "margin": {"all": _margin_summary(margins.margin_m),
                       "double_support": _margin_summary(margins.margin_m[margins.double_support]),
                       "single_support": _margin_summary(margins.margin_m[margins.single_support])}}


def tick_s(data: RunData) -> float:
    """The control period of a run (s): the median step between joint states (pushes without them)."""
    times = data.joint_states.t if data.joint_states is not None else data.pushes.t if data.pushes is not None else ()
    return float(np.median(np.diff(times))) if len(times) > 1 else 0.0


def push_events(pushes: WrenchSeries, tick_s: float) -> list[dict[str, Any]]:
    """The pushes of /nd_sim/pushes: per link, runs of one non-zero force on consecutive ticks. A push
    ends at the zero wrench (or the other force) that follows it, or a tick after its last message."""
    events: list[dict[str, Any]] = []
    for frame in dict.fromkeys(pushes.frames):
        rows = np.array([i for i, f in enumerate(pushes.frames) if f == frame])
        current: dict[str, Any] | None = None
        for t, force in zip(pushes.t[rows], pushes.force[rows], strict=True):
            acting = bool(np.any(force != 0.0))
            if current is not None:
                gap = t - current["last_s"] > 1.5 * tick_s
                if gap or not acting or not np.array_equal(force, current["force_n"]):
                    events.append({**current, "end_s": current["last_s"] + tick_s if gap else float(t)})
                    current = None
            if acting and current is None:
                current = {"link": frame, "start_s": float(t), "last_s": float(t), "force_n": force}
            elif acting and current is not None:
                current["last_s"] = float(t)
        if current is not None:
            events.append({**current, "end_s": current["last_s"] + tick_s})
    return sorted(events, key=lambda e: e["start_s"])


#: Contact flickers shorter than this (s) do not change the gait phase (the bridge's push triggers' default hold).
CONTACT_HOLD_S = 0.02


def contact_phase(contacts: JointSeries, time_s: float, hold_s: float = CONTACT_HOLD_S) -> dict[str, dict[str, Any]]:
    """The gait phase at ``time_s`` from /nd_sim/contacts: per contact link (not "other"), whether it was in
    contact before it and for how long (s; None: since the recording began): since the first run of that
    state lasting ``hold_s`` after the last such run of the other, as the bridge's push triggers time an
    event (a landing or lifting foot's contact comes and goes for a few ms)."""
    before = contacts.t < time_s - 1e-9
    phase: dict[str, dict[str, Any]] = {}
    if not before.any():
        return phase
    t = contacts.t[before]
    for k, name in enumerate(contacts.names):
        if name == "other":
            continue
        touching = contacts.position[before, k] > 0.5
        edges = np.nonzero(touching[1:] != touching[:-1])[0] + 1
        starts = np.r_[0, edges]
        ends_s = np.r_[t[edges], time_s]  # each run of one state: [t[start], end)
        held = [(touching[i], float(t[i]), end) for i, end in zip(starts, ends_s, strict=True) if end - t[i] >= hold_s - 1e-9]
        if not held:
            phase[name] = {"in_contact": bool(touching[-1]), "for_s": None}
            continue
        state = held[-1][0]
        since = None  # from the first held run of this state after the last held run of the other (the triggers' event)
        for (other_state, _, _), (_, run_start, _) in zip(reversed(held[:-1]), reversed(held[1:]), strict=True):
            if other_state != state:
                since = time_s - run_start
                break
        phase[name] = {"in_contact": bool(state), "for_s": _f(since) if since is not None else None}
    return phase


def push_metrics(data: RunData, fall_height_m: float | None = None, window_s: float = PUSH_SURVIVAL_WINDOW_S,
                 margins: ZmpMargins | None = None) -> list[dict[str, Any]] | None:
    """Per push (from the recording): link, start, duration, force and impulse (N s, the force times the
    duration), and whether the robot survived it: no fall (``detect_fall``, as the walking metrics) from
    its start to the next push that starts after its end, or to the end of the recording; None when the
    recording ends less than ``window_s`` after the push without a fall; with /nd_sim/contacts, the gait
    phase it hit (``contact_phase``). With ``margins``, the smallest ZMP margin from its start to
    ``window_s`` after its end (the response to it)."""
    if data.pushes is None or not len(data.pushes.t):
        return None
    contacts = data.contacts
    result = []
    events = push_events(data.pushes, tick_s(data))
    recording_end_s = float(data.base_pose.t[-1]) if data.base_pose is not None and len(data.base_pose.t) else None
    for event in events:
        start, end = event["start_s"], event["end_s"]
        later_starts = [e["start_s"] for e in events if e["start_s"] >= end]
        until = min(later_starts) if later_starts else (recording_end_s if recording_end_s is not None else end)
        impulse = event["force_n"] * (end - start)
        entry: dict[str, Any] = {"link": event["link"], "start_s": _f(start), "duration_s": _f(end - start),
                                 "force_n": [_f(v) for v in event["force_n"]], "impulse_n_s": _f(np.linalg.norm(impulse)),
                                 "impulse_vector_n_s": [_f(v) for v in impulse], "survival_window_s": _f(window_s)}
        if data.base_pose is not None and len(data.base_pose.t):
            other_t = np.zeros(0)
            if contacts is not None and "other" in contacts.names:
                touching = contacts.position[:, contacts.names.index("other")] > 0.5
                other_t = contacts.t[touching & (contacts.t >= start) & (contacts.t <= until)]
            fall = detect_fall(data.base_pose, other_t, start, fall_height_m, until)
            fell = fall["base_low"] or fall["other_link_contact"]
            observed = float(data.base_pose.t[-1]) >= end + window_s - 1e-9
            entry.update({"fall": fall, "survived": False if fell else (True if observed else None)})
        if contacts is not None:
            entry["contact_phase"] = contact_phase(contacts, start)
        if margins is not None:
            inside = (margins.t >= start) & (margins.t <= end + window_s) & np.isfinite(margins.margin_m)
            entry["zmp_min_margin_m"] = _f(np.min(margins.margin_m[inside])) if inside.any() else None
        result.append(entry)
    return result
