"""``nd render``: pictures of the robot drawn offline from a recording (thesis fig. 8.16).

The robot of the bag's run folder (``params.yaml`` / ``scenario.yaml``: the simulator's URDF, fixed
or floating base, start pose, ground plane) is loaded into a PyBullet client in DIRECT mode through
the simulator's own ``SimWorld``; at each frame time the base is put at the recorded
``/nd_sim/base_pose`` and the joints at the recorded ``/joint_states`` (the latest sample at or
before the frame time; nothing is simulated) and PyBullet's TinyRenderer (software, no display)
draws it. The camera looks at the robot from ``yaw`` / ``pitch`` at a distance that fits it; it
follows the base horizontally (``follow``) or stays where it frames the whole motion (``fixed``).

Outputs: a filmstrip PNG (a grid of frames, each labelled with its sim time, like the thesis's
image sequences) and a video (MP4, H.264, through imageio-ffmpeg's bundled ffmpeg; an animated GIF
when that is not available or asked for). The video's frames are streamed to the encoder, so a
long run needs no more memory than a short one.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nd_common.errors import NdError
from nd_tools import analysis
from nd_tools.analysis import RunData
from nd_tools.run_folder import RobotDescription, robot_description, run_folder

if TYPE_CHECKING:  # Pillow loads when a frame is drawn
    from PIL import ImageFont

DEFAULT_FPS = 12.0
DEFAULT_SIZE = (480, 360)
DEFAULT_FILMSTRIP_FRAMES = 12
MAX_FILMSTRIP_FRAMES = 60
GIF_MAX_FRAMES = 400
FOV_DEG = 45.0
FILMSTRIP_NAME = "filmstrip.png"
VIDEO_STEM = "video"


class RenderError(NdError):
    """A recording cannot be rendered (no joint states, no robot description...)."""


# -- frame scheduling --------------------------------------------------------------------------------
def frame_times(t_start: float, t_end: float, step_s: float) -> np.ndarray:
    """t_start, t_start + step, ... up to t_end; a last time up to 5 % of a step past t_end counts (a
    run of 6 s has stamps 0 ... 5.999 s: its frames every 2 s are 0, 2, 4, 6)."""
    if step_s <= 0:
        raise RenderError("the frame step must be positive", step_s=step_s)
    if t_end < t_start:
        return np.zeros(0)
    n = math.floor((t_end - t_start) / step_s + 0.05) + 1
    return t_start + step_s * np.arange(n)


def nice_step(span_s: float, frames: int) -> float:
    """The smallest round step (1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 x 10^k) that fits ``frames`` frames
    (both ends included) in ``span_s``: readable times on a filmstrip (0, 3, 6 s ... rather than
    0, 2.68, 5.36 s)."""
    if frames < 2 or span_s <= 0:
        return max(span_s, 1e-3)
    raw = span_s / (frames - 1)
    exponent = math.floor(math.log10(raw))
    for mantissa in (1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0):
        step = mantissa * 10.0**exponent
        if step >= raw * (1 - 1e-9):
            return step
    return 10.0 ** (exponent + 1)


def filmstrip_times(t_start: float, t_end: float, frames: int = DEFAULT_FILMSTRIP_FRAMES,
                    every_s: float | None = None) -> np.ndarray:
    """Sim times of the filmstrip's frames: every ``every_s`` from the start or, without it, at most
    ``frames`` frames on a round step (``nice_step``). More than MAX_FILMSTRIP_FRAMES is an error."""
    step = every_s if every_s else nice_step(t_end - t_start, frames)
    times = frame_times(t_start, t_end, step)
    if len(times) > MAX_FILMSTRIP_FRAMES:
        raise RenderError(f"the filmstrip would have {len(times)} frames (at most {MAX_FILMSTRIP_FRAMES}); "
                          "choose a larger --every", every_s=step, span_s=round(t_end - t_start, 3))
    return times


def video_times(t_start: float, t_end: float, fps: float, speed: float = 1.0) -> np.ndarray:
    """Sim times of the video's frames: ``fps`` frames per video second, ``speed`` sim seconds each."""
    if fps <= 0 or speed <= 0:
        raise RenderError("fps and speed must be positive", fps=fps, speed=speed)
    return frame_times(t_start, t_end, speed / fps)


def hold_indices(sample_t: NDArray[np.float64], times: ArrayLike) -> NDArray[np.intp]:
    """For each time, the latest sample at or before it (zero-order hold; the first sample before
    the recording's first stamp)."""
    index = np.searchsorted(sample_t, np.asarray(times) + 1e-9, side="right") - 1
    held: NDArray[np.intp] = np.clip(index, 0, max(len(sample_t) - 1, 0))
    return held


# -- images ---------------------------------------------------------------------------------------
def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType
        return ImageFont.load_default()


def decimals(step_s: float) -> int:
    """Decimals that tell frames ``step_s`` apart (5 s: 0, 2.5 s: 1, 0.05 s: 2; at most 3)."""
    for d in range(4):
        if abs(round(step_s, d) - step_s) < 1e-9 * max(1.0, step_s):
            return d
    return 3


def time_label(t: float, step_s: float = 0.1) -> str:
    return f"t = {t:.{decimals(step_s)}f} s"


def label_frame(frame: np.ndarray, text: str) -> np.ndarray:
    """The frame (H, W, 3 uint8) with ``text`` in a white box in its top-left corner."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    size = max(10, frame.shape[0] // 18)
    font = _font(size)
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    pad = max(2, size // 4)
    draw.rectangle((0, 0, right - left + 2 * pad, bottom - top + 2 * pad), fill=(255, 255, 255))
    draw.text((pad - left, pad - top), text, fill=(0, 0, 0), font=font)
    return np.asarray(image)


def compose_filmstrip(frames: Sequence[np.ndarray], labels: Sequence[str], columns: int | None = None,
                      gap: int = 4) -> np.ndarray:
    """Frames of one size in a grid (``columns`` per row; default: one row up to 6 frames, else 4),
    each with its label, on a white background with ``gap`` pixels between them."""
    if not frames:
        raise RenderError("no frames to compose")
    if len(labels) != len(frames):
        raise RenderError("one label per frame", frames=len(frames), labels=len(labels))
    height, width = frames[0].shape[:2]
    if any(f.shape[:2] != (height, width) for f in frames):
        raise RenderError("filmstrip frames differ in size")
    columns = columns or (len(frames) if len(frames) <= 6 else 4)
    columns = max(1, min(columns, len(frames)))
    rows = math.ceil(len(frames) / columns)
    strip = np.full((rows * height + (rows - 1) * gap, columns * width + (columns - 1) * gap, 3), 255, np.uint8)
    for i, (frame, label) in enumerate(zip(frames, labels, strict=True)):
        r, c = divmod(i, columns)
        y, x = r * (height + gap), c * (width + gap)
        strip[y:y + height, x:x + width] = label_frame(frame[:, :, :3], label)
    return strip


def save_png(image: np.ndarray, path: Path) -> Path:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path)
    return path


# -- video ----------------------------------------------------------------------------------------
def mp4_available() -> bool:
    try:
        import imageio_ffmpeg

        return Path(imageio_ffmpeg.get_ffmpeg_exe()).is_file()
    except (ImportError, RuntimeError, OSError):
        return False


def write_mp4(frames: Iterator[np.ndarray], path: Path, fps: float, size: tuple[int, int]) -> int:
    """Stream frames (H, W, 3 uint8; W, H even) into an H.264 MP4; returns the frame count."""
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(str(path), size, fps=fps, codec="libx264", pix_fmt_in="rgb24",
                                         pix_fmt_out="yuv420p", macro_block_size=2, quality=6,
                                         ffmpeg_log_level="error")
    writer.send(None)  # start ffmpeg
    count = 0
    try:
        for frame in frames:
            writer.send(np.ascontiguousarray(frame[:, :, :3]))
            count += 1
    finally:
        writer.close()
    return count


def write_gif(frames: Iterator[np.ndarray], path: Path, fps: float) -> int:
    """An animated GIF (Pillow keeps every frame in memory until it writes: the caller caps the count)."""
    from PIL import Image

    images = [Image.fromarray(np.ascontiguousarray(f[:, :, :3])).quantize(colors=128) for f in frames]
    if not images:
        raise RenderError("no frames for the GIF")
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0)
    return len(images)


# -- the scene ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Camera:
    """Where the camera looks from: ``mode`` follow (the base, horizontally) or fixed (the whole
    motion in view); yaw/pitch in degrees as PyBullet's debug camera (yaw 0 looks along +y: a robot
    walking along +x crosses the picture from left to right; 90 looks along -x, at its front; pitch < 0
    from above); ``distance`` in metres (None: fitted to the robot and, fixed, its motion); ``pitch``
    None: 15 degrees from above, or from straight above for a robot that moves in a horizontal plane."""

    mode: str = "follow"
    yaw_deg: float = 25.0
    pitch_deg: float | None = None
    distance_m: float | None = None
    shadow: bool = True  # shadows show the feet's contact; they double the cost of a frame

    def __post_init__(self) -> None:
        if self.mode not in ("follow", "fixed"):
            raise RenderError("camera mode must be follow or fixed", mode=self.mode)


class Scene:
    """A PyBullet DIRECT client with the run's robot (and ground plane), posed from recorded states."""

    def __init__(self, robot: RobotDescription, width: int, height: int) -> None:
        import pybullet as p

        from nd_sim_bridge.world import SimWorld, WorldSpec

        self.p = p
        self.robot = robot
        self.width, self.height = width, height
        self.world = SimWorld(WorldSpec(
            urdf_path=str(robot.urdf), fixed_base=robot.fixed_base, base_position_m=robot.base_position_m,
            base_orientation_xyzw=robot.base_orientation_xyzw, initial_positions=robot.initial_positions,
            ground_plane=robot.ground_plane))
        self.client = self.world.client
        self.projection = p.computeProjectionMatrixFOV(FOV_DEG, width / height, 0.02, 100.0,
                                                       physicsClientId=self.client)

    def close(self) -> None:
        self.world.close()

    def pose(self, joints: dict[str, float], base: tuple[np.ndarray, np.ndarray] | None) -> None:
        self.world.pose(joints, *(base if base is not None else (None, None)))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box around the robot as posed now (min, max corners, m)."""
        lows, highs = [], []
        for link in range(-1, self.p.getNumJoints(self.world.robot, physicsClientId=self.client)):
            low, high = self.p.getAABB(self.world.robot, link, physicsClientId=self.client)
            lows.append(low)
            highs.append(high)
        return np.min(lows, axis=0), np.max(highs, axis=0)

    def draw(self, target: np.ndarray, distance: float, yaw: float, pitch: float, shadow: bool = True) -> np.ndarray:
        p = self.p
        view = p.computeViewMatrixFromYawPitchRoll(target.tolist(), distance, yaw, pitch, 0.0, 2,
                                                   physicsClientId=self.client)
        image = p.getCameraImage(self.width, self.height, view, self.projection, renderer=p.ER_TINY_RENDERER,
                                 lightDirection=[0.4, -0.6, 1.0], shadow=int(shadow), flags=p.ER_NO_SEGMENTATION_MASK,
                                 physicsClientId=self.client)
        return np.reshape(np.asarray(image[2], dtype=np.uint8), (self.height, self.width, 4))[:, :, :3]


@dataclass
class Poses:
    """The recorded states a frame needs, by time: joint positions by name and the base pose."""

    t: np.ndarray
    names: list[str]
    positions: np.ndarray
    base_t: np.ndarray | None = None
    base_position: np.ndarray | None = None
    base_quaternion: np.ndarray | None = None

    @classmethod
    def from_run(cls, data: RunData) -> Poses:
        states = data.joint_states
        if states is None or not len(states.t):
            topics = sorted(data.topics)
            raise RenderError(f"the bag has no {analysis.JOINT_STATES}: nothing to pose the robot with",
                              bag=str(data.path), topics=topics)
        base = data.base_pose
        return cls(states.t, list(states.names), states.position,
                   base.t if base is not None and len(base.t) else None,
                   base.position if base is not None and len(base.t) else None,
                   base.quaternion if base is not None and len(base.t) else None)

    @property
    def span(self) -> tuple[float, float]:
        return float(self.t[0]), float(self.t[-1])

    def at(self, t: float) -> tuple[dict[str, float], tuple[np.ndarray, np.ndarray] | None]:
        k = int(hold_indices(self.t, np.array([t]))[0])
        joints = {n: float(v) for n, v in zip(self.names, self.positions[k], strict=True) if math.isfinite(v)}
        base = None
        if self.base_t is not None and self.base_position is not None and self.base_quaternion is not None:
            j = int(hold_indices(self.base_t, np.array([t]))[0])
            base = (self.base_position[j], self.base_quaternion[j])
        return joints, base


@dataclass
class Framing:
    """The camera's target (and how it moves) and distance for a whole render."""

    target: np.ndarray
    distance: float
    yaw: float
    pitch: float
    follow_offset: np.ndarray | None = None  # target = base position + this (z: fixed height)

    def target_at(self, base: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
        if self.follow_offset is None or base is None:
            return self.target
        return np.array([base[0][0] + self.follow_offset[0], base[0][1] + self.follow_offset[1], self.target[2]])


def _fit_distance(extent: np.ndarray, aspect: float) -> float:
    """Distance at which the sphere around a box of this size just fits the view."""
    half_v = math.tan(math.radians(FOV_DEG) / 2)
    half_h = half_v * aspect
    radius = 0.5 * float(np.linalg.norm(extent))
    return max(radius / min(half_v, half_h), 0.3)


def plan_framing(scene: Scene, poses: Poses, camera: Camera, times: np.ndarray) -> Framing:
    """Where to look: the robot's box at the first frame (follow) or over a sample of the frames
    (fixed, and always for a fixed base: it does not walk away)."""
    sample = times if len(times) <= 40 else times[np.linspace(0, len(times) - 1, 40).astype(int)]
    boxes = []
    for t in sample:
        scene.pose(*poses.at(float(t)))
        boxes.append(scene.bounds())
    low_all, high_all = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
    follow = camera.mode == "follow" and not scene.robot.fixed_base and poses.base_t is not None
    low, high = boxes[0] if follow else (low_all, high_all)
    centre, extent = 0.5 * (low + high), high - low
    pitch = camera.pitch_deg
    if pitch is None:
        flat = extent[2] < 0.25 * max(extent[0], extent[1])
        pitch = -89.0 if flat else -15.0
    distance = camera.distance_m or _fit_distance(extent, scene.width / scene.height)
    offset = None
    if follow:
        base = poses.at(float(times[0]))[1]
        assert base is not None  # follow needs base_t, which the base pose comes with
        offset = centre - base[0]
    return Framing(centre, distance, camera.yaw_deg, pitch, offset)


# -- the command ------------------------------------------------------------------------------------
@dataclass
class RenderOptions:
    fps: float = DEFAULT_FPS
    width: int = DEFAULT_SIZE[0]
    height: int = DEFAULT_SIZE[1]
    speed: float = 1.0  # sim seconds per video second
    every_s: float | None = None  # filmstrip spacing (None: DEFAULT_FILMSTRIP_FRAMES frames on a round step)
    filmstrip_frames: int = DEFAULT_FILMSTRIP_FRAMES
    columns: int | None = None
    video: str = "auto"  # auto (MP4, else GIF), mp4, gif, none
    filmstrip: bool = True
    camera: Camera = field(default_factory=Camera)
    start_s: float | None = None
    end_s: float | None = None

    def __post_init__(self) -> None:
        if self.video not in ("auto", "mp4", "gif", "none"):
            raise RenderError("video must be auto, mp4, gif or none", video=self.video)
        if self.width < 16 or self.height < 16 or self.width % 2 or self.height % 2:
            raise RenderError("width and height must be even and at least 16 pixels (H.264 needs even sizes)",
                              width=self.width, height=self.height)


@dataclass
class RenderResult:
    filmstrip: Path | None
    video: Path | None
    filmstrip_times_s: list[float]
    video_frames: int
    video_fps: float
    video_speed: float
    size: tuple[int, int]
    wall_time_s: float
    render_ms_per_frame: float
    sim_span_s: tuple[float, float]

    def as_dict(self) -> dict[str, Any]:
        result = asdict(self)
        result["filmstrip"] = str(self.filmstrip) if self.filmstrip else None
        result["video"] = str(self.video) if self.video else None
        return result


def default_output(bag: str | Path) -> Path:
    """``<run folder>/render`` of a bag."""
    return run_folder(bag) / "render"


def render(bag: str | Path | RunData, out_dir: str | Path | None = None, options: RenderOptions | None = None,
           robot: RobotDescription | None = None) -> RenderResult:
    """Render a recording's filmstrip and video into ``out_dir`` (default ``<run folder>/render``).
    ``robot`` overrides what the run folder says (a bag recorded without ``nd run``)."""
    options = options or RenderOptions()
    started = time.perf_counter()
    wanted = (analysis.JOINT_STATES, analysis.BASE_POSE)
    data = bag if isinstance(bag, RunData) else analysis.load_run(bag, topics=wanted)
    poses = Poses.from_run(data)
    robot = robot or robot_description(data.path)
    if robot is None:
        raise RenderError("no robot description: the bag's run folder has no params.yaml or scenario.yaml "
                          "with an nd_sim_bridge section (give --urdf)", bag=str(data.path))
    out = Path(out_dir) if out_dir is not None else default_output(data.path)
    out.mkdir(parents=True, exist_ok=True)
    t0, t1 = poses.span
    t0 = max(t0, options.start_s) if options.start_s is not None else t0
    t1 = min(t1, options.end_s) if options.end_s is not None else t1
    if t1 < t0:
        raise RenderError("the time window holds no joint states", start_s=t0, end_s=t1)
    still = filmstrip_times(t0, t1, options.filmstrip_frames, options.every_s) if options.filmstrip else np.zeros(0)
    moving = video_times(t0, t1, options.fps, options.speed) if options.video != "none" else np.zeros(0)
    kind = options.video
    if kind == "auto":
        kind = "mp4" if mp4_available() else "gif"
    video_fps = options.fps
    if kind == "gif" and len(moving) > GIF_MAX_FRAMES:  # Pillow holds a GIF's frames in memory: fewer, slower
        video_fps = options.fps * GIF_MAX_FRAMES / len(moving)
        moving = moving[np.linspace(0, len(moving) - 1, GIF_MAX_FRAMES).round().astype(int)]
    scene = Scene(robot, options.width, options.height)
    drawn = 0
    draw_s = 0.0
    try:
        framing = plan_framing(scene, poses, options.camera, np.r_[still, moving] if len(moving) else still)

        def frame(t: float) -> np.ndarray:
            nonlocal drawn, draw_s
            joints, base = poses.at(t)
            scene.pose(joints, base)
            tic = time.perf_counter()
            image = scene.draw(framing.target_at(base), framing.distance, framing.yaw, framing.pitch,
                               options.camera.shadow)
            draw_s += time.perf_counter() - tic
            drawn += 1
            return image

        filmstrip_path = None
        if len(still):
            frames = [frame(float(t)) for t in still]
            step = float(still[1] - still[0]) if len(still) > 1 else 1.0
            strip = compose_filmstrip(frames, [time_label(float(t), step) for t in still], options.columns)
            filmstrip_path = save_png(strip, out / FILMSTRIP_NAME)
        video_path, count = None, 0
        if len(moving):
            labelled = (label_frame(frame(float(t)), time_label(float(t), 0.01)) for t in moving)
            if kind == "mp4":
                video_path = out / f"{VIDEO_STEM}.mp4"
                count = write_mp4(labelled, video_path, options.fps, (options.width, options.height))
            else:
                video_path = out / f"{VIDEO_STEM}.gif"
                count = write_gif(labelled, video_path, video_fps)
    finally:
        scene.close()
    return RenderResult(filmstrip_path, video_path, [round(float(t), 6) for t in still], count,
                        video_fps, options.speed, (options.width, options.height),
                        time.perf_counter() - started, 1e3 * draw_s / max(drawn, 1), (t0, t1))
