"""`sk8o plot FILE.mcap -o out.png`: the picture of a run."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sk8o.busargs import positive_int, positive_number


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plot", help="draw a recording's run as a PNG",
        description="The last occupancy grid, every planned path (older ones lighter), the SLAM and "
        "ground-truth trajectories, the goal, and markers where mapping was paused for excessive "
        "rates and where tracking was lost; with a legend and a 1 m scale bar.")
    p.add_argument("file", type=Path, help="MCAP recording")
    p.add_argument("-o", "--output", type=Path, default=Path("run.png"), help="PNG to write (default run.png)")
    p.add_argument("--video", type=Path, default=None, metavar="OUT.mp4",
                   help="also write the run as it unfolded as an MP4 video")
    p.add_argument("--video-speed", type=positive_number, default=4.0, metavar="X",
                   help="video playback speed in x real time (default 4)")
    p.add_argument("--costmap-at", type=float, default=None, metavar="T",
                   help="instead: the navigation picture at T seconds into the recording (seen-free, unknown, "
                        "inflation, inferred walls, unseen shadows, the path and the free distance ahead)")
    p.add_argument("--window", type=positive_number, default=6.0, metavar="M",
                   help="with --costmap-at: side of the square around the robot in metres (default 6)")
    p.add_argument("--max-side", type=positive_int, default=1400, metavar="PX",
                   help="longest side of the map in pixels (default 1400; at most 120 px per metre)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from common.recording import RecordingError
    from debug.plot import NothingToPlotError, plot_recording, video_recording
    from sk8o.commands._inputs import recording_problem

    problem = recording_problem(args.file)
    if problem is not None:
        print(f"sk8o plot: {problem}", file=sys.stderr)
        return 2
    if args.costmap_at is not None:
        return _costmap(args)
    try:
        summary = plot_recording(args.file, args.output, args.max_side)
        frames = video_recording(args.file, args.video, args.video_speed) if args.video else 0
    except (RecordingError, NothingToPlotError, OSError) as exc:
        print(f"sk8o plot: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {summary.path} ({summary.width_px}x{summary.height_px} px, {summary.px_per_m:.0f} px/m): "
          f"{summary.paths} paths, {summary.slam_poses} poses, {summary.rate_pauses} rate pauses, "
          f"{summary.tracking_losses} tracking losses")
    if args.video:
        print(f"wrote {args.video} ({frames} frames at {args.video_speed:g}x real time)")
    return 0


def _costmap(args: argparse.Namespace) -> int:
    from common.recording import RecordingError
    from debug.costmap_picture import NoCostmapError, draw_costmap_at

    if args.costmap_at < 0 or not 1.0 <= args.window <= 100.0:
        print("sk8o plot: --costmap-at must be >= 0 and --window between 1 and 100 m", file=sys.stderr)
        return 2
    try:
        pic = draw_costmap_at(args.file, args.costmap_at, args.output, args.window)
    except (RecordingError, NoCostmapError, OSError) as exc:
        print(f"sk8o plot: {exc}", file=sys.stderr)
        return 2
    ahead = "" if pic.free_distance_m is None else \
        f": free ahead {pic.free_distance_m:.2f} m" + (f" ({pic.stop_reason})" if pic.stop_reason else "")
    print(f"wrote {pic.path} (navigation at t = {pic.t_s:.1f} s{ahead})")
    return 0
