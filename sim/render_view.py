"""A picture of what the simulated camera sees: colour and colourised depth side by side.

For people: checking a world file, the README, bug reports. Depth uses the turbo colour map
with a metre scale; invalid depth (0) is black.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from common.camera import D455_640x480, Intrinsics, RgbdFrame
from common.geometry import make_transform, rot_z
from sim.render import Renderer
from sim.robot import RobotParams
from sim.world import World


def camera_pose_at(x: float, y: float, yaw_rad: float, params: RobotParams | None = None) -> np.ndarray:
    """T_world_camera of the robot standing upright at (x, y, yaw) in the world frame."""
    params = params or RobotParams()
    T_world_body = make_transform(rot_z(yaw_rad), (x, y, params.axle_height_m))
    return T_world_body @ params.T_body_camera()


def depth_legend_image(depth_mm: np.ndarray, max_m: float) -> np.ndarray:
    """BGR turbo colouring of a depth image (0 = black) plus a vertical scale bar in metres."""
    h = depth_mm.shape[0]
    scaled = np.clip(depth_mm.astype(np.float32) * (255.0 / (max_m * 1000.0)), 0, 255).astype(np.uint8)
    coloured = cv2.applyColorMap(scaled, cv2.COLORMAP_TURBO)
    coloured[depth_mm == 0] = 0
    bar_w = 70
    bar = np.full((h, bar_w, 3), 255, np.uint8)
    top, bottom = 20, h - 20
    ramp = np.linspace(255, 0, bottom - top).astype(np.uint8)[:, None]
    bar[top:bottom, 6:22] = cv2.applyColorMap(np.repeat(ramp, 16, axis=1), cv2.COLORMAP_TURBO)
    step_m = 1.0 if max_m <= 6 else 2.0
    for m in np.arange(0.0, max_m + 1e-9, step_m):
        row = int(round(bottom - (bottom - top) * m / max_m))
        cv2.line(bar, (22, row), (28, row), (0, 0, 0), 1)
        cv2.putText(bar, f"{m:.0f} m", (30, row + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (0, 0, 0), 1,
                    cv2.LINE_AA)
    cv2.putText(bar, "0=none", (4, h - 5), cv2.FONT_HERSHEY_SIMPLEX, 0.35, (0, 0, 0), 1, cv2.LINE_AA)
    return np.hstack([coloured, bar])


def view_image(frame: RgbdFrame, title: str = "") -> np.ndarray:
    """BGR image: colour | depth + scale, with an optional title strip."""
    valid = frame.depth_mm[frame.depth_mm > 0]
    max_m = max(2.0, math.ceil(float(np.percentile(valid, 99)) / 1000.0)) if valid.size else 10.0
    colour = cv2.cvtColor(frame.colour, cv2.COLOR_RGB2BGR)
    body = np.hstack([colour, depth_legend_image(frame.depth_mm, max_m)])
    if not title:
        return body
    strip = np.full((24, body.shape[1], 3), 255, np.uint8)
    cv2.putText(strip, title, (6, 17), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([strip, body])


def render_view_png(world: World, x: float, y: float, yaw: float, out_path: str | Path,
                    intrinsics: Intrinsics = D455_640x480, seed: int = 0,
                    params: RobotParams | None = None) -> Path:
    """Render the view of a robot standing at (x, y, yaw rad, world frame) and write a PNG."""
    out_path = Path(out_path)
    frame = Renderer(world, intrinsics, seed=seed).render(camera_pose_at(x, y, yaw, params))
    title = (f"{world.name}  pose x={x:.2f} m y={y:.2f} m yaw={math.degrees(yaw):.0f} deg  "
             f"{intrinsics.width}x{intrinsics.height}  left: colour, right: depth")
    out_path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out_path), view_image(frame, title)):
        raise OSError(f"could not write image to {out_path}")
    return out_path
