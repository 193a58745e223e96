"""``nd render BAG``: the robot drawn offline from a recording, as a filmstrip PNG and a video."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nd_tools.commands import Subparsers

NAME = "render"


def _even(text: str) -> int:
    value = int(text)
    if value < 16:
        raise argparse.ArgumentTypeError("at least 16 pixels")
    return value + (value % 2)  # H.264 needs even sizes


# nd_tools.render's defaults, spelled out so that `nd --help` does not import it (numpy, the bag reader)
DEFAULT_FPS = 12.0
DEFAULT_SIZE = (480, 360)
DEFAULT_FILMSTRIP_FRAMES = 12
DEFAULT_YAW_DEG = 25.0


def add_parser(subparsers: Subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        NAME, help="render the robot from a recording (PyBullet TinyRenderer): filmstrip PNG + MP4/GIF",
        description="Pose the run's robot (URDF and base from the params.yaml / scenario.yaml beside the bag) "
                    "at the recorded /nd_sim/base_pose and /joint_states, and draw it offline.")
    parser.add_argument("bag", help="bag folder or .mcap file (of an nd run folder, or give --urdf)")
    parser.add_argument("-o", "--output", type=Path, metavar="DIR",
                        help="folder for filmstrip.png and video.mp4 (default: <run folder>/render)")
    parser.add_argument("--fps", type=float, default=DEFAULT_FPS, help="video frames per second (%(default)s)")
    parser.add_argument("--speed", type=float, default=1.0,
                        help="sim seconds per video second (%(default)s: real time; 4 = four times faster)")
    parser.add_argument("--width", type=_even, default=DEFAULT_SIZE[0], help="frame width (%(default)s)")
    parser.add_argument("--height", type=_even, default=DEFAULT_SIZE[1], help="frame height (%(default)s)")
    parser.add_argument("--every", type=float, metavar="S",
                        help=f"filmstrip: a frame every S sim seconds (default: {DEFAULT_FILMSTRIP_FRAMES} "
                             "frames on a round step)")
    parser.add_argument("--frames", type=int, default=DEFAULT_FILMSTRIP_FRAMES,
                        help="filmstrip frames when --every is not given (%(default)s)")
    parser.add_argument("--columns", type=int, help="filmstrip frames per row (default: 4, or one row up to 6)")
    parser.add_argument("--start", type=float, metavar="S", help="first sim time to draw")
    parser.add_argument("--end", type=float, metavar="S", help="last sim time to draw")
    parser.add_argument("--camera", choices=("follow", "fixed"), default="follow",
                        help="follow the base (default) or keep the whole motion in view")
    parser.add_argument("--yaw", type=float, default=DEFAULT_YAW_DEG,
                        help="camera yaw, deg (%(default)s; 0 looks along +y: a walk along +x goes left to right; "
                             "90 looks at the robot's front)")
    parser.add_argument("--pitch", type=float, help="camera pitch, deg (< 0: from above; default -15, or -89 "
                                                    "for a robot that moves in a horizontal plane)")
    parser.add_argument("--distance", type=float, metavar="M", help="camera distance (default: fits the robot)")
    parser.add_argument("--no-shadow", action="store_true", help="no shadows (about twice as fast)")
    parser.add_argument("--video", choices=("auto", "mp4", "gif", "none"), default="auto",
                        help="video format (auto: MP4 when imageio-ffmpeg is there, else GIF)")
    parser.add_argument("--no-filmstrip", action="store_true", help="only the video")
    parser.add_argument("--urdf", help="robot URDF when the bag has no run folder (path, or relative to "
                                       "nd_model/robots, e.g. atlas/atlas.urdf)")
    parser.add_argument("--fixed-base", action="store_true", help="with --urdf: the robot's base is fixed")
    return parser


def run(args: argparse.Namespace) -> int:
    from nd_model.robots import resolve_urdf
    from nd_tools import render
    from nd_tools.run_folder import RobotDescription

    robot = None
    if args.urdf:
        robot = RobotDescription(urdf=resolve_urdf(args.urdf, "--urdf"), fixed_base=args.fixed_base,
                                 ground_plane=not args.fixed_base)
    options = render.RenderOptions(
        fps=args.fps, width=args.width, height=args.height, speed=args.speed, every_s=args.every,
        filmstrip_frames=args.frames, columns=args.columns, video=args.video, filmstrip=not args.no_filmstrip,
        camera=render.Camera(args.camera, args.yaw, args.pitch, args.distance, not args.no_shadow),
        start_s=args.start, end_s=args.end)
    result = render.render(args.bag, args.output, options, robot=robot)
    if result.filmstrip:
        print(f"filmstrip: {result.filmstrip} ({len(result.filmstrip_times_s)} frames)")
    if result.video:
        print(f"video: {result.video} ({result.video_frames} frames at {result.video_fps:g} fps, "
              f"{result.video_speed:g}x)")
    span = result.sim_span_s[1] - result.sim_span_s[0]
    print(f"rendered {span:.1f} s of the run in {result.wall_time_s:.1f} s wall "
          f"({result.render_ms_per_frame:.0f} ms per frame, {result.size[0]}x{result.size[1]})", file=sys.stderr)
    return 0
