"""`sk8o realsense`: publish the D455 (or a RealSense recording) on camera/rgbd; write sim recordings."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sk8o.busargs import add_bus_arguments, bus_config_from_args, positive_int, positive_seconds


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "realsense", help="publish the RealSense D455 (or a .db3/.bag recording) on camera/rgbd",
        description="640x480 depth + colour at 15 Hz, depth aligned to colour, intrinsics from the device. "
        "With --recording, play a librealsense recording through the same path. With --write-sim, "
        "render simulator frames into a RealSense recording instead (no bus).")
    p.add_argument("--recording", type=Path, default=None, help="play this .db3/.bag instead of the camera")
    p.add_argument("--serial", default=None, help="camera serial number (default: the first camera)")
    p.add_argument("--width", type=positive_int, default=640)
    p.add_argument("--height", type=positive_int, default=480)
    p.add_argument("--fps", type=positive_int, default=15)
    p.add_argument("--timeout", type=positive_seconds, default=1.0, metavar="S",
                   help="camera lost after S s without frames")
    p.add_argument("--allow-usb2", action="store_true", help="do not refuse a USB 2 link (reduced modes only)")
    p.add_argument("--write-sim", type=Path, default=None, metavar="DB3",
                   help="render N simulator frames of --world into this RealSense recording and exit")
    p.add_argument("--world", default="lab", help="simulator world for --write-sim")
    p.add_argument("--frames", type=positive_int, default=30, help="number of frames for --write-sim")
    add_bus_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from robot.realsense import RealSenseError, RealSenseNode, RealSenseSettings

    if args.write_sim:
        return _write_sim(args)
    if args.recording is not None and not args.recording.is_file():  # before a session opens
        print(f"sk8o realsense: {args.recording}: no such RealSense recording", file=sys.stderr)
        return 2
    from bus.node import Bus

    try:
        settings = RealSenseSettings(width=args.width, height=args.height, fps=args.fps, serial=args.serial,
                                     recording=args.recording, timeout_s=args.timeout,
                                     require_usb3=not args.allow_usb2)
    except RealSenseError as exc:
        print(f"sk8o realsense: {exc}", file=sys.stderr)
        return 2
    bus = Bus(bus_config_from_args(args))
    try:
        node = RealSenseNode(bus, settings=settings)
    except RealSenseError as exc:
        bus.close()
        print(f"sk8o realsense: {exc}", file=sys.stderr)
        return 2
    try:
        node.spin()
    finally:
        bus.close()
    return 0


def _write_sim(args: argparse.Namespace) -> int:
    """Simulator frames along a slow turn from the world's start pose, as a RealSense recording."""
    from common.camera import D455_640x480
    from robot.realsense_recording import write_recording
    from sim.render import Renderer
    from sim.render_view import camera_pose_at
    from sim.world import WorldError, load_world

    try:
        world = load_world(args.world)
    except WorldError as exc:
        print(f"sk8o realsense --write-sim: {exc}", file=sys.stderr)
        return 2
    renderer = Renderer(world, D455_640x480.scaled(args.width, args.height), seed=0)
    x, y, yaw = renderer.world.start_pose
    step_rad = 0.5 / args.fps  # 0.5 rad/s turn
    frames = (renderer.render(camera_pose_at(x, y, yaw + i * step_rad), stamp_ns=i) for i in range(args.frames))
    try:
        n = write_recording(args.write_sim, frames, fps=args.fps)
    except OSError as exc:
        print(f"sk8o realsense --write-sim: cannot write {args.write_sim}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(f"wrote {n} frames of '{args.world}' to {args.write_sim}")
    return 0
