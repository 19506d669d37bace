"""A tiny textured box room rendered by ray casting, for SLAM tests that need no simulator.

The walls, floor and ceiling carry a blocky random texture keyed on world coordinates, so ORB
finds stable corners and every pixel has exact depth.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from common.camera import D455_640x480, Intrinsics
from common.geometry import R_BODY_OPTICAL, make_transform, rot_z

ROOM_MIN = np.array([-3.0, -3.0, 0.0])
ROOM_MAX = np.array([4.0, 3.0, 2.5])
CAMERA_HEIGHT_M = 0.4


def _hash_value(a: np.ndarray, b: np.ndarray, c: np.ndarray, salt: int) -> np.ndarray:
    h = (a * 73856093) ^ (b * 19349663) ^ (c * 83492791) ^ salt
    h = (h ^ (h >> 13)) * 1274126177
    return ((h ^ (h >> 16)) & 0xFF).astype(np.float32)


def render(T_world_camera: np.ndarray, intrinsics: Intrinsics,
           supersample: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Colour RGB uint8 and depth metres float32 of the room seen from a camera pose.

    Colour is rendered at twice the resolution and averaged down, so texture edges land at
    sub-pixel positions as in a real image instead of snapping to the pixel grid.
    """
    if not supersample:
        return _render_raw(T_world_camera, intrinsics)
    fine = intrinsics.scaled(2 * intrinsics.width, 2 * intrinsics.height)
    colour_fine, _ = _render_raw(T_world_camera, fine)
    colour = cv2.resize(colour_fine, (intrinsics.width, intrinsics.height), interpolation=cv2.INTER_AREA)
    _, depth_m = _render_raw(T_world_camera, intrinsics)
    return colour, depth_m


def _render_raw(T_world_camera: np.ndarray, intrinsics: Intrinsics) -> tuple[np.ndarray, np.ndarray]:
    i = intrinsics
    u, v = np.meshgrid(np.arange(i.width, dtype=np.float64), np.arange(i.height, dtype=np.float64))
    rays_cam = np.stack(((u - i.cx) / i.fx, (v - i.cy) / i.fy, np.ones_like(u)), axis=-1)
    R = T_world_camera[:3, :3]
    o = T_world_camera[:3, 3]
    d = rays_cam @ R.T
    with np.errstate(divide="ignore"):
        bound = np.where(d > 0, ROOM_MAX, ROOM_MIN)
        t_axis = (bound - o) / d
    t_axis = np.where(np.isfinite(t_axis) & (t_axis > 0), t_axis, np.inf)
    t = t_axis.min(axis=-1)
    hit = o + d * t[..., None]
    q1 = np.floor(hit / 0.06).astype(np.int64)
    q2 = np.floor(hit / 0.19).astype(np.int64)
    grey = 0.6 * _hash_value(q1[..., 0], q1[..., 1], q1[..., 2], 7) + \
        0.4 * _hash_value(q2[..., 0], q2[..., 1], q2[..., 2], 11)
    colour = np.repeat(np.clip(grey, 0, 255).astype(np.uint8)[..., None], 3, axis=-1)
    depth_m = (t * rays_cam[..., 2]).astype(np.float32)
    return colour, depth_m


def camera_pose(x_m: float, y_m: float, yaw_rad: float) -> np.ndarray:
    """T_world_camera of a level camera at the robot's camera height, heading ``yaw_rad``."""
    return make_transform(rot_z(yaw_rad) @ R_BODY_OPTICAL, (x_m, y_m, CAMERA_HEIGHT_M))


def small_intrinsics(width: int = 320, height: int = 240) -> Intrinsics:
    pinhole = Intrinsics(D455_640x480.width, D455_640x480.height, D455_640x480.fx, D455_640x480.fy,
                         D455_640x480.cx, D455_640x480.cy)
    return pinhole.scaled(width, height)


def straight_poses(n: int, step_m: float = 0.02) -> list[np.ndarray]:
    return [camera_pose(k * step_m, 0.0, 0.0) for k in range(n)]


def arc_poses(n: int, radius_m: float = 1.0, step_rad: float = math.radians(2.0)) -> list[np.ndarray]:
    """Drive a circle to the left starting at the origin heading +x."""
    out = []
    for k in range(n):
        a = k * step_rad
        out.append(camera_pose(radius_m * math.sin(a), radius_m * (1 - math.cos(a)), a))
    return out
