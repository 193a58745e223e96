"""Thesis-style figures of a run, from its recording alone (matplotlib, Agg, PNG).

Each figure is drawn only when its topics are in the recording, so the set a run gets follows
from what it published: task desired vs actual over time and in the plane, joints desired vs
actual, joint velocities, efforts, cond(J) on a log axis, the controller's filtered error and
weight norm, the M-ZNN residual, COM x/y/z and torso roll/pitch/yaw (tasks named ``com`` and
``torso``), base height and support foot (walking), the measured ZMP and the pushes (shaded spans,
also on the COM, torso and base figures), and the DNN figures from
``/nd_trajectory/dnn`` (columns ``desired.<task>.<axis>`` against ``learned.<task>.<axis>`` or,
without those, the reference's task coordinates; ``feedback_input`` against ``feedback_learned``;
every other column over time).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from nd_common.rotations import rpy_from_quaternion
from nd_tools import analysis
from nd_tools.analysis import Footstep, JointSeries, RunData, TaskSeries, match_times

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from nd_tools.metrics import Footprint

AXES = ("x", "y", "z")
DESIRED: dict[str, Any] = {"color": "tab:blue", "linestyle": "--", "label": "desired"}
ACTUAL: dict[str, Any] = {"color": "tab:green", "label": "actual"}
LEARNED: dict[str, Any] = {"color": "tab:orange", "label": "learned"}
MAX_JOINTS_PER_FIGURE = 12


def _save(fig: Figure, out_dir: Path, name: str, figures: list[Path]) -> None:
    path = out_dir / f"{name}.png"
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    figures.append(path)


def _save_plane(curves: list[tuple[np.ndarray, np.ndarray, dict[str, Any]]], labels: tuple[str, str], title: str,
                out_dir: Path, name: str, figures: list[Path]) -> None:
    """One square figure of (x, y, plot style) curves on equal axes, saved as ``name``."""
    fig, ax = plt.subplots(figsize=(6, 6))
    for x, y, style in curves:
        ax.plot(x, y, **style)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(title)
    _save(fig, out_dir, name, figures)


def _varying_axes(*arrays: np.ndarray) -> list[int]:
    """Coordinates (0..2) that move in any of the (N, 3) arrays."""
    axes = [i for i in range(3) if any(a.size and np.nanmax(a[:, i]) - np.nanmin(a[:, i]) > 1e-9 for a in arrays)]
    return axes or [0]


def plot_tasks(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    desired, actual = data.task_desired, data.task_actual
    series = desired or actual
    if series is None:
        return
    names = series.names
    for name in names:
        d = desired.position[:, desired.task(name)] if desired is not None and name in desired.names else None
        a = actual.position[:, actual.task(name)] if actual is not None and name in actual.names else None
        axes = _varying_axes(*[x for x in (d, a) if x is not None])
        fig, rows = plt.subplots(len(axes), 1, figsize=(8, 2.2 * len(axes) + 0.6), sharex=True, squeeze=False)
        for row, i in zip(rows[:, 0], axes, strict=True):
            if desired is not None and d is not None:
                row.plot(desired.t, d[:, i], **DESIRED)
            if actual is not None and a is not None:
                row.plot(actual.t, a[:, i], **ACTUAL)
            row.set_ylabel(f"{name} {AXES[i]} [m]")
            row.grid(True, alpha=0.3)
        rows[0, 0].legend(loc="upper right")
        rows[0, 0].set_title(f"task {name}: desired vs actual")
        rows[-1, 0].set_xlabel("time [s]")
        _save(fig, out_dir, f"task_{name}_time", figures)
        if len(axes) >= 2:
            i, j = axes[0], axes[1]
            curves = [(p[:, i], p[:, j], style) for p, style in ((d, DESIRED), (a, ACTUAL)) if p is not None]
            _save_plane(curves, (f"{AXES[i]} [m]", f"{AXES[j]} [m]"), f"task {name} in the {AXES[i]}-{AXES[j]} plane",
                        out_dir, f"task_{name}_plane", figures)


def plot_com(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    desired, actual = data.task_desired, data.task_actual
    if not any(s is not None and "com" in s.names for s in (desired, actual)):
        return
    fig, rows = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for i, row in enumerate(rows):
        if desired is not None and "com" in desired.names:
            row.plot(desired.t, desired.position[:, desired.task("com"), i], **DESIRED)
        if actual is not None and "com" in actual.names:
            row.plot(actual.t, actual.position[:, actual.task("com"), i], **ACTUAL)
        row.set_ylabel(f"COM {AXES[i]} [m]")
        row.grid(True, alpha=0.3)
    _draw_pushes(list(rows), push_spans(data))
    rows[0].legend(loc="upper right")
    rows[0].set_title("centre of mass: desired vs actual")
    rows[-1].set_xlabel("time [s]")
    _save(fig, out_dir, "com_xyz", figures)


def plot_torso(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    actual = data.task_actual
    if actual is not None and "torso" in actual.names:
        t, quats, source = actual.t, actual.quaternion[:, actual.task("torso")], "torso task (actual)"
    elif data.base_pose is not None:
        t, quats, source = data.base_pose.t, data.base_pose.quaternion, "base pose (ground truth)"
    else:
        return
    rpy = np.degrees(np.array([rpy_from_quaternion(q) for q in quats]))
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for i, label in enumerate(("roll", "pitch", "yaw")):
        ax.plot(t, rpy[:, i], label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [deg]")
    ax.set_title(f"torso roll / pitch / yaw: {source}")
    ax.grid(True, alpha=0.3)
    _draw_pushes([ax], push_spans(data))
    ax.legend()
    _save(fig, out_dir, "torso_rpy", figures)


def _joint_grid(names: list[str]) -> tuple[Figure, list[Axes]]:
    cols = 1 if len(names) <= 4 else 3
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols if cols > 1 else 8, 2.0 * rows + 0.6), sharex=True,
                             squeeze=False)
    for extra in axes.flat[len(names):]:
        extra.set_visible(False)
    return fig, list(axes.flat)


def _chunks(names: list[str]) -> list[list[str]]:
    return [names[i:i + MAX_JOINTS_PER_FIGURE] for i in range(0, len(names), MAX_JOINTS_PER_FIGURE)]


def plot_joints(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    states, reference = data.joint_states, data.joint_reference
    source = states if states is not None else reference
    names = source.names if source is not None else []
    picks: tuple[tuple[str, str, Callable[[JointSeries], np.ndarray]], ...] = (
        ("positions", "rad", lambda s: s.position), ("velocities", "rad/s", lambda s: s.velocity))
    for part, chunk in enumerate(_chunks(names)):
        suffix = f"_{part + 1}" if len(names) > MAX_JOINTS_PER_FIGURE else ""
        for kind, unit, pick in picks:
            fig, axes = _joint_grid(chunk)
            for ax, name in zip(axes, chunk, strict=False):
                if reference is not None and name in reference.names:
                    ax.plot(reference.t, pick(reference)[:, reference.names.index(name)], **DESIRED)
                if states is not None and name in states.names:
                    ax.plot(states.t, pick(states)[:, states.names.index(name)], **ACTUAL)
                ax.set_ylabel(f"{name} [{unit}]", fontsize=8)
                ax.grid(True, alpha=0.3)
            axes[0].legend(loc="upper right", fontsize=8)
            axes[0].set_title(f"joint {kind}: desired vs measured")
            _save(fig, out_dir, f"joint_{kind}{suffix}", figures)
    commands = data.joint_commands
    if commands is not None and not np.isfinite(commands.effort).any():
        commands = None
    applied = states if states is not None and np.isfinite(states.effort).any() else None
    efforts = commands if commands is not None else applied
    if efforts is None:
        return
    names = efforts.names
    for part, chunk in enumerate(_chunks(names)):
        suffix = f"_{part + 1}" if len(names) > MAX_JOINTS_PER_FIGURE else ""
        fig, axes = _joint_grid(chunk)
        for ax, name in zip(axes, chunk, strict=False):
            if commands is not None and name in commands.names:
                ax.plot(commands.t, commands.effort[:, commands.names.index(name)], color="tab:red", label="commanded")
            if applied is not None and name in applied.names:
                ax.plot(applied.t, applied.effort[:, applied.names.index(name)], color="tab:gray", alpha=0.7,
                        label="applied")
            ax.set_ylabel(f"{name} [N m]", fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[0].legend(loc="upper right", fontsize=8)
        axes[0].set_title("joint efforts")
        _save(fig, out_dir, f"joint_efforts{suffix}", figures)


def plot_diagnostics(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    cond = data.scalar(analysis.CONDITION_NUMBER)
    if cond is not None and len(cond.t):
        fig, ax = plt.subplots(figsize=(8, 3.5))
        ax.semilogy(cond.t, np.where(cond.value > 0, cond.value, np.nan), color="tab:purple")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("cond(J)")
        ax.set_title("condition number of the task Jacobian")
        ax.grid(True, which="both", alpha=0.3)
        _save(fig, out_dir, "condition_number", figures)
    panels = [(topic, label, series) for topic, label in ((analysis.FILTERED_ERROR, "filtered error ‖r‖"),
                                                  (analysis.WEIGHT_NORM, "weight norm ‖Ẑ‖_F"),
                                                  (analysis.TASK_ERROR, "IK task error ‖x_d − f(q_d)‖"),
                                                  (analysis.MZN_RESIDUAL, "M-ZNN residual"))
              if (series := data.scalar(topic)) is not None and len(series.t)]
    if panels:
        fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.3 * len(panels) + 0.6), sharex=True, squeeze=False)
        for ax, (topic, label, series) in zip(axes[:, 0], panels, strict=True):
            ax.plot(series.t, series.value)
            ax.set_ylabel(label, fontsize=8)
            if topic == analysis.MZN_RESIDUAL and np.nanmin(series.value) > 0:
                ax.set_yscale("log")
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        axes[0, 0].set_title("controller and IK diagnostics")
        _save(fig, out_dir, "diagnostics", figures)


SWITCH: dict[str, Any] = {"color": "0.35", "linestyle": "--", "linewidth": 0.9, "alpha": 0.8}
SIDE_COLOURS = {"left": "tab:blue", "right": "tab:red"}


def foot_side(name: str) -> str:
    """``left`` / ``right`` for a support-foot name (``left``, ``l_foot``, ``L``...), else the name."""
    low = name.strip().lower()
    if "left" in low or low.startswith("l_") or low == "l":
        return "left"
    if "right" in low or low.startswith("r_") or low == "r":
        return "right"
    return name


def support_switches(data: RunData) -> list[tuple[float, str]]:
    """(time, new support foot) of every support switch: the changes of ``/nd_trajectory/support_foot``
    or, when that topic never changes, of the reference's ``header.frame_id`` (the support foot's frame)."""
    feet = data.support_foot
    switches = [(t, foot) for (t, foot), (_, before) in zip(feet[1:], feet[:-1], strict=True) if foot != before]
    if not switches and data.task_desired is not None:
        switches = list(data.task_desired.frame_changes[1:])
    return switches


def is_walking(data: RunData) -> bool:
    """A run with support switches or planned footsteps: it gets the walking figures."""
    return bool(support_switches(data) or data.footsteps)


def rpy_deg(quaternions: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (deg; R = Rz Ry Rx, as ``nd_common.rotations``) of (N, 4) xyzw quaternions."""
    q = quaternions / np.linalg.norm(quaternions, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    angles_deg: np.ndarray = np.degrees(np.stack([roll, pitch, yaw], axis=-1))
    return angles_deg


def _draw_switches(axes: list[Axes], switches: list[tuple[float, str]]) -> None:
    """A dashed vertical line at each support switch in every row; the new support foot named on top."""
    for k, (t, foot) in enumerate(switches):
        for ax in axes:
            ax.axvline(t, label="support switch" if k == 0 and ax is axes[0] else None, **SWITCH)
        axes[0].annotate(foot_side(foot), (t, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -2),
                         textcoords="offset points", fontsize=6, rotation=90, va="top", color="0.35")


PUSH_SPAN: dict[str, Any] = {"color": "tab:red", "alpha": 0.15, "linewidth": 0}


def push_spans(data: RunData) -> list[tuple[float, float, str]]:
    """(start, end, link) of each push on /nd_sim/pushes (none without the topic)."""
    if data.pushes is None or not len(data.pushes.t):
        return []
    from nd_tools import metrics

    return [(e["start_s"], e["end_s"], e["link"]) for e in metrics.push_events(data.pushes, metrics.tick_s(data))]


def _draw_pushes(axes: Sequence[Axes], spans: list[tuple[float, float, str]]) -> None:
    """A shaded span over each push in every row (a push of a few ms is drawn at least 20 ms wide)."""
    for k, (start, end, link) in enumerate(spans):
        for ax in axes:
            ax.axvspan(start, max(end, start + 0.02), label=f"push ({link})" if k == 0 and ax is axes[0] else None,
                       **PUSH_SPAN)


def plot_balance(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    """The measured ZMP (the feet's centre of pressure, world x and y; gaps: no load) and the pushes'
    forces over time, the pushes shaded."""
    spans = push_spans(data)
    if data.zmp is None and not spans:
        return
    rows = (["ZMP x [m]", "ZMP y [m]"] if data.zmp is not None else []) + (["push force [N]"] if spans else [])
    fig, axes = plt.subplots(len(rows), 1, figsize=(8, 2.3 * len(rows) + 0.8), sharex=True, squeeze=False)
    column = list(axes[:, 0])
    if data.zmp is not None:
        for i in range(2):
            column[i].plot(data.zmp.t, data.zmp.position[:, i], color="tab:purple", label="measured ZMP (COP)")
    if spans and data.pushes is not None:
        ax = column[-1]
        for link in dict.fromkeys(data.pushes.frames):
            rows_of = np.array([f == link for f in data.pushes.frames])
            for i, axis in enumerate(AXES):
                force = data.pushes.force[rows_of, i]
                if np.any(force != 0.0):
                    ax.step(data.pushes.t[rows_of], force, where="post", label=f"{link} F{axis}")
        ax.legend(loc="upper right", fontsize=8)
    for ax, label in zip(column, rows, strict=True):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    _draw_pushes(column, spans)
    column[0].legend(loc="upper right", fontsize=8)
    column[0].set_title("measured ZMP and pushes" if spans else "measured ZMP (the feet's centre of pressure)")
    column[-1].set_xlabel("time [s]")
    _save(fig, out_dir, "balance", figures)


#: One row of a walking figure: label, unit, pick(TaskSeries, task index) -> (N,) values.
Row = tuple[str, str, Callable[[TaskSeries, int], np.ndarray]]


def _walking_figure(data: RunData, task: str, rows: list[Row], title: str, name: str,
                    switches: list[tuple[float, str]], out_dir: Path, figures: list[Path]) -> None:
    """Desired vs actual of one task's components over time (one row each), switch lines dashed.
    ``rows``: (label, unit, pick) with pick(TaskSeries, task index) -> (N,) values."""
    series = [(s, style) for s, style in ((data.task_desired, DESIRED), (data.task_actual, ACTUAL))
              if s is not None and task in s.names and len(s.t)]
    if not series:
        return
    fig, grid = plt.subplots(len(rows), 1, figsize=(8, 2.1 * len(rows) + 0.8), sharex=True, squeeze=False)
    axes: list[Axes] = list(grid[:, 0])
    for ax, (label, unit, pick) in zip(axes, rows, strict=True):
        for s, style in series:
            ax.plot(s.t, pick(s, s.task(task)), **style)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(True, alpha=0.3)
    _draw_switches(axes, switches)
    frame = data.task_desired.frame_id if data.task_desired is not None else ""
    axes[0].set_title(f"{title} (in the support foot's frame{': ' + frame if frame and not switches else ''})")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    _save(fig, out_dir, name, figures)


def _position_rows(task: str, axes: tuple[int, ...] = (0, 1, 2)) -> list[Row]:
    def position(i: int) -> Callable[[TaskSeries, int], np.ndarray]:
        return lambda s, k: s.position[:, k, i]

    return [(f"{task} {AXES[i]}", "m", position(i)) for i in axes]


def _orientation_rows(task: str) -> list[Row]:
    def angle_deg(i: int) -> Callable[[TaskSeries, int], np.ndarray]:
        return lambda s, k: rpy_deg(s.quaternion[:, k])[:, i]

    return [(f"{task} {angle}", "deg", angle_deg(i)) for i, angle in enumerate(("roll", "pitch", "yaw"))]


def _hand_rows(data: RunData) -> list[tuple[str, str, str]]:
    names = set((data.task_desired.names if data.task_desired else []) + (data.task_actual.names if data.task_actual else []))
    return [(task, f"{side} hand x", "m") for side, task in (("right", "right_hand"), ("left", "left_hand"))
            if task in names]


def _footprint_box(ax: Axes, position: ArrayLike, yaw: float, size: tuple[float, float], colour: str, filled: bool,
                   label: str | None = None) -> None:
    from matplotlib.patches import Polygon

    length, width = size
    corners = np.array([[length, width], [-length, width], [-length, -width], [length, -width]]) / 2
    rotation = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    points = corners @ rotation.T + np.asarray(position)[:2]
    ax.add_patch(Polygon(points, closed=True, facecolor=colour if filled else "none", edgecolor=colour,
                         alpha=0.35 if filled else 0.9, linestyle="-" if filled else "--", linewidth=1.2,
                         label=label))


def _yaw_of(quaternion: np.ndarray) -> float:
    return float(np.radians(rpy_deg(np.asarray(quaternion, dtype=float)[None])[0, 2]))


def placement_errors(footsteps: Sequence[Footstep], prints: Sequence[Footprint]) -> list[float]:
    """For each planned footstep, the distance (m, horizontal) to the nearest achieved footprint of
    the same side (NaN when that side has none)."""
    errors = []
    for step in footsteps:
        same = [f.position[:2] for f in prints if foot_side(f.link) == foot_side(step.side)]
        errors.append(float(np.min(np.linalg.norm(np.array(same) - step.position[:2], axis=1))) if same else math.nan)
    return errors


def plot_footsteps(data: RunData, out_dir: Path, figures: list[Path],
                   foot_model: tuple[str | Path, tuple[str, ...]] | None = None) -> None:
    """Top view: the planned footsteps (``/nd_trajectory/footsteps``, dashed outlines, numbered) and
    the achieved footprints (ground truth: each foot's sole at every touchdown, from the base pose and
    joint states through the robot model), with the base's path."""
    from nd_tools import metrics

    prints = metrics.footprints(data, *foot_model) if foot_model is not None else []
    if not data.footsteps and not prints:
        return
    fig, ax = plt.subplots(figsize=(9, 5))
    sizes = [s.size for s in data.footsteps if s.size[0] > 0 and s.size[1] > 0]
    size = sizes[0] if sizes else None
    labelled: set[str] = set()
    for step in data.footsteps:
        side = foot_side(step.side)
        colour = SIDE_COLOURS.get(side, "tab:gray")
        label = f"planned ({side})" if ("p" + side) not in labelled else None
        labelled.add("p" + side)
        if step.size[0] > 0 and step.size[1] > 0:
            _footprint_box(ax, step.position, _yaw_of(step.quaternion), step.size, colour, False, label)
        else:
            ax.plot(*step.position[:2], marker="o", markerfacecolor="none", color=colour, linestyle="none", label=label)
        above = step.position[:2] + np.array([0.0, 0.5 * step.size[1] + 0.01])
        ax.annotate(str(step.index), above, fontsize=7, ha="center", va="bottom", color=colour)
    for footprint in prints:
        side = foot_side(footprint.link)
        colour = SIDE_COLOURS.get(side, "tab:gray")
        label = f"achieved ({side})" if ("a" + side) not in labelled else None
        labelled.add("a" + side)
        if size is not None:
            _footprint_box(ax, footprint.position, footprint.yaw, size, colour, True, label)
            label = None
        ax.plot(*footprint.position[:2], marker="x", color=colour, linestyle="none", label=label)
    if data.base_pose is not None and len(data.base_pose.t):
        ax.plot(data.base_pose.position[:, 0], data.base_pose.position[:, 1], color="tab:gray", linewidth=0.8,
                label="base (ground truth)")
    title = "footsteps, top view: planned vs achieved"
    if data.footsteps and prints:
        errors = [e for e in placement_errors(data.footsteps, prints) if math.isfinite(e)]
        if errors:
            title += f" (placement error max {1e2 * max(errors):.1f} cm, {len(prints)} touchdowns)"
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    _save(fig, out_dir, "walk_footsteps", figures)


def _foot_model_of(data: RunData) -> tuple[Path, tuple[str, ...]] | None:
    """The feet of the bag's robot from its run folder (None when it does not say)."""
    from nd_tools.run_folder import robot_description

    try:
        robot = robot_description(data.path)
    except Exception:  # a run folder that cannot be read just has no footprints
        return None
    return robot.foot_model if robot is not None else None


def plot_walking(data: RunData, out_dir: Path, figures: list[Path],
                 foot_model: tuple[str | Path, tuple[str, ...]] | None = None) -> None:
    """The floating base over time with the support switches; for a walking run (support switches or
    planned footsteps) the thesis's walking figures, desired vs actual in the support foot's frame,
    switches as dashed vertical lines: COM x/y/z (figs. 8.12 / 8.17), swing-foot position (8.13 / 8.19)
    and orientation (8.14 / 8.20), torso orientation (8.15 / 8.21), the hands' x (gait 2, fig. 8.18),
    and the footsteps from above (planned vs achieved). Each figure only when its tasks are there."""
    switches = support_switches(data)
    if data.base_pose is not None:
        fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
        axes[0].plot(data.base_pose.t, data.base_pose.position[:, 2])
        axes[0].set_ylabel("base height [m]")
        axes[1].plot(data.base_pose.t, data.base_pose.position[:, 0], label="x")
        axes[1].plot(data.base_pose.t, data.base_pose.position[:, 1], label="y")
        axes[1].set_ylabel("base position [m]")
        _draw_switches(list(axes), switches)
        _draw_pushes(list(axes), push_spans(data))
        axes[1].legend()
        axes[1].set_xlabel("time [s]")
        for ax in axes:
            ax.grid(True, alpha=0.3)
        axes[0].set_title("floating base (ground truth) and support switches")
        _save(fig, out_dir, "base", figures)
    if not is_walking(data):
        return
    _walking_figure(data, "com", _position_rows("COM"), "COM: desired vs actual", "walk_com", switches, out_dir,
                    figures)
    _walking_figure(data, "swing_foot", _position_rows("swing foot"), "swing foot position: desired vs actual",
                    "walk_swing_foot_position", switches, out_dir, figures)
    _walking_figure(data, "swing_foot", _orientation_rows("swing foot"), "swing foot orientation: desired vs actual",
                    "walk_swing_foot_orientation", switches, out_dir, figures)
    _walking_figure(data, "torso", _orientation_rows("torso"), "torso orientation: desired vs actual",
                    "walk_torso_orientation", switches, out_dir, figures)
    hands = _hand_rows(data)
    if hands:
        # one task per hand: draw each hand's x into its own row of one figure
        series = [(s, style) for s, style in ((data.task_desired, DESIRED), (data.task_actual, ACTUAL)) if s is not None]
        fig, axes = plt.subplots(len(hands), 1, figsize=(8, 2.3 * len(hands) + 0.8), sharex=True, squeeze=False)
        axes = list(axes[:, 0])
        for ax, (task, label, unit) in zip(axes, hands, strict=True):
            for s, style in series:
                if task in s.names:
                    ax.plot(s.t, s.position[:, s.task(task), 0], **style)
            ax.set_ylabel(f"{label} [{unit}]")
            ax.grid(True, alpha=0.3)
        _draw_switches(axes, switches)
        axes[0].set_title("swing hands: desired vs actual (in the support foot's frame)")
        axes[0].legend(loc="upper right", fontsize=8)
        axes[-1].set_xlabel("time [s]")
        _save(fig, out_dir, "walk_hands", figures)
    plot_footsteps(data, out_dir, figures, foot_model if foot_model is not None else _foot_model_of(data))


def plot_dnn(data: RunData, out_dir: Path, figures: list[Path]) -> None:
    dnn = data.dnn
    if dnn is None:
        return
    pairs: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]] = []  # (name, t, desired, learned)
    for label in dnn.labels:
        if not label.startswith("desired."):
            continue
        rest = label.removeprefix("desired.")
        learned_label = f"learned.{rest}"
        if learned_label in dnn.labels:
            pairs.append((rest, dnn.t, dnn.column(label), dnn.column(learned_label)))
            continue
        task, _, axis = rest.rpartition(".")
        reference = data.task_desired
        if reference is not None and task in reference.names and axis in AXES:
            ia, ib = match_times(dnn.t, reference.t)
            pairs.append((rest, dnn.t[ia], dnn.column(label)[ia],
                          reference.position[ib, reference.task(task), AXES.index(axis)]))
    if pairs:
        fig, axes = plt.subplots(len(pairs), 1, figsize=(8, 2.2 * len(pairs) + 0.6), sharex=True, squeeze=False)
        for ax, (name, t, desired, learned) in zip(axes[:, 0], pairs, strict=True):
            ax.plot(t, desired, **DESIRED)
            ax.plot(t, learned, **LEARNED)
            ax.set_ylabel(name)
            ax.grid(True, alpha=0.3)
        axes[0, 0].legend(loc="upper right")
        axes[0, 0].set_title("DNN: desired vs learned trajectory")
        axes[-1, 0].set_xlabel("time [s]")
        _save(fig, out_dir, "dnn_time", figures)
        by_task: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
        for name, _t, desired, learned in pairs:
            task, _, axis = name.rpartition(".")
            by_task.setdefault(task, {})[axis] = (desired, learned)
        for task, axes_map in by_task.items():
            plane = [a for a in AXES if a in axes_map][:2]
            if len(plane) < 2 or len(axes_map[plane[0]][0]) != len(axes_map[plane[1]][0]):
                continue
            (x_desired, x_learned), (y_desired, y_learned) = axes_map[plane[0]], axes_map[plane[1]]
            _save_plane([(x_desired, y_desired, DESIRED), (x_learned, y_learned, LEARNED)],
                        (f"{task} {plane[0]}", f"{task} {plane[1]}"), f"DNN: {task} in the {plane[0]}-{plane[1]} plane",
                        out_dir, f"dnn_plane_{task}", figures)
    # /nd_trajectory/dnn: relay_input = f*(w_RN x3), the feedback net's training target (desired);
    # feedback_input = the e the RNN received (the feedback net's output when it closes the loop)
    if "feedback_input" in dnn.labels:
        fig, ax = plt.subplots(figsize=(8, 3.5))
        target = "relay_input" if "relay_input" in dnn.labels else "feedback_input"
        ax.plot(dnn.t, dnn.column(target), **DESIRED)
        if target == "relay_input":
            ax.plot(dnn.t, dnn.column("feedback_input"), **LEARNED, linewidth=1.0)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("feedback input")
        ax.grid(True, alpha=0.3)
        ax.legend()
        ax.set_title("DNN: feedback input, desired vs learned")
        _save(fig, out_dir, "dnn_feedback", figures)
    others = [label for label in dnn.labels if not label.startswith(("desired.", "learned."))
              and label not in ("feedback_input", "relay_input")]
    if others:
        fig, axes = plt.subplots(len(others), 1, figsize=(8, 1.8 * len(others) + 0.6), sharex=True, squeeze=False)
        for ax, label in zip(axes[:, 0], others, strict=True):
            ax.plot(dnn.t, dnn.column(label))
            ax.set_ylabel(label, fontsize=8)
            ax.grid(True, alpha=0.3)
        axes[0, 0].set_title("DNN signals")
        axes[-1, 0].set_xlabel("time [s]")
        _save(fig, out_dir, "dnn_signals", figures)


def plot_run(bag: str | Path | RunData, out_dir: str | Path,
             foot_model: tuple[str | Path, tuple[str, ...]] | None = None) -> list[Path]:
    """Draw every figure the recording has data for into ``out_dir``; returns the PNG paths.
    ``foot_model`` = (URDF, foot links) for the achieved footprints of a walk (default: from the
    bag's run folder)."""
    data = bag if isinstance(bag, RunData) else analysis.load_run(bag)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures: list[Path] = []
    for draw in (plot_tasks, plot_com, plot_torso, plot_joints, plot_diagnostics, plot_dnn, plot_balance):
        draw(data, out, figures)
    plot_walking(data, out, figures, foot_model)
    return figures


def plot_comparison(runs: dict[str, str | Path | RunData], out_dir: str | Path) -> list[Path]:
    """Several runs on one figure (thesis figs. 5.10-5.13 and 7.6): cond(J) on a log axis, and the
    largest joint speed |q'| of each run, labelled by ``runs``' keys."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    loaded = {label: run if isinstance(run, RunData) else analysis.load_run(run) for label, run in runs.items()}
    figures: list[Path] = []
    for name, ylabel, title, curve in COMPARISONS:
        fig, ax = plt.subplots(figsize=(8, 3.8))
        for label, data in loaded.items():
            t_y = curve(data)
            if t_y is not None and len(t_y[0]):
                ax.semilogy(*t_y, label=label, linewidth=1.0)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        _save(fig, out, name, figures)
    return figures


def _condition_curve(data: RunData) -> tuple[np.ndarray, np.ndarray] | None:
    cond = data.scalar(analysis.CONDITION_NUMBER)
    return None if cond is None else (cond.t, np.where(cond.value > 0, cond.value, np.nan))


def _joint_speed_curve(data: RunData) -> tuple[np.ndarray, np.ndarray] | None:
    states = data.joint_states
    return None if states is None or not len(states.t) else (states.t, np.max(np.abs(states.velocity), axis=1))


#: plot_comparison's figures: (file name, y label, title, the (t, y) curve of a run or None), log y axis.
COMPARISONS = (
    ("compare_condition_number", "cond(J)", "condition number of the task Jacobian", _condition_curve),
    ("compare_joint_speed", "max_j |q_j'| [rad/s]", "largest joint speed", _joint_speed_curve),
)
