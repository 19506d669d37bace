"""`sk8o sim-render WORLD --pose x,y,yaw -o view.png`: what the simulated D455 sees."""

from __future__ import annotations

import argparse
import math
import sys


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sim-render", help="render the simulated camera view of a world to a PNG",
                       description="Render colour and depth (side by side, with a metre scale) "
                       "seen by the robot standing at a pose in a simulated world.")
    p.add_argument("world", help="world name (see --list) or path to a world YAML")
    p.add_argument("--pose", default=None,
                   help="x,y,yaw in the world frame: metres, metres, degrees (default: the world's start)")
    p.add_argument("-o", "--output", default="view.png", help="PNG file to write (default view.png)")
    p.add_argument("--width", type=int, default=640, help="image width in pixels (default 640)")
    p.add_argument("--height", type=int, default=480, help="image height in pixels (default 480)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    p.set_defaults(func=run)


def parse_pose(text: str) -> tuple[float, float, float]:
    """'x,y,yaw_deg' -> (x_m, y_m, yaw_rad)."""
    parts = text.split(",")
    if len(parts) != 3:
        raise ValueError(f"--pose expects x,y,yaw (three numbers separated by commas), got '{text}'")
    try:
        x, y, yaw_deg = (float(v) for v in parts)
    except ValueError:
        raise ValueError(f"--pose expects numbers x,y,yaw, got '{text}'") from None
    return x, y, math.radians(yaw_deg)


def run(args: argparse.Namespace) -> int:
    from common.camera import D455_640x480
    from sim.render_view import render_view_png
    from sim.world import WorldError, load_world

    try:
        world = load_world(args.world)
        x, y, yaw = parse_pose(args.pose) if args.pose else world.start_pose
    except (WorldError, ValueError) as exc:
        print(f"sk8o sim-render: {exc}", file=sys.stderr)
        return 2
    if args.width < 16 or args.height < 16:
        print("sk8o sim-render: --width and --height must be at least 16 pixels", file=sys.stderr)
        return 2
    intrinsics = D455_640x480
    if (args.width, args.height) != (640, 480):
        intrinsics = D455_640x480.scaled(args.width, args.height)
    out = render_view_png(world, x, y, yaw, args.output, intrinsics, seed=args.seed)
    print(f"wrote {out}")
    return 0
