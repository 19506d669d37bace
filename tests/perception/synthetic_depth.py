"""Analytic depth images of a floor and axis-aligned boxes, for tests that must not need the simulator."""

from __future__ import annotations

import numpy as np

from common.camera import Intrinsics, RgbdFrame
from common.geometry import R_BODY_OPTICAL, make_transform, rotation_from_ypr


def T_world_camera_at(x_m: float, y_m: float, height_m: float, yaw_rad: float = 0.0,
                      pitch_rad: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
    """Optical camera pose from a body pose (REP-103 angles, positive pitch looks down)."""
    R_world_body = rotation_from_ypr(yaw_rad, pitch_rad, roll_rad)
    return make_transform(R_world_body @ R_BODY_OPTICAL, (x_m, y_m, height_m))


def render_depth(intrinsics: Intrinsics, T_world_camera: np.ndarray,
                 boxes: list[tuple[float, float, float, float, float, float]] = (),
                 floor: bool = True, max_depth_m: float = 10.0, noise_rng: np.random.Generator | None = None,
                 noise_at_4m_m: float = 0.0) -> np.ndarray:
    """uint16 depth (mm) of a floor at z = 0 and boxes (xmin, ymin, zmin, xmax, ymax, zmax)."""
    u, v = np.meshgrid(np.arange(intrinsics.width), np.arange(intrinsics.height))
    rays_cam = np.stack([(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy,
                         np.ones(u.shape)], axis=-1).reshape(-1, 3)
    R = T_world_camera[:3, :3]
    origin = T_world_camera[:3, 3]
    dirs = rays_cam @ R.T  # t along dirs equals optical depth
    t_hit = np.full(len(dirs), np.inf)
    if floor:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -origin[2] / dirs[:, 2]
        t_hit = np.where((t > 0) & np.isfinite(t), t, t_hit)
    for box in boxes:
        lo, hi = np.array(box[:3]), np.array(box[3:])
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (lo - origin) / dirs
            t2 = (hi - origin) / dirs
        t_near = np.nanmax(np.minimum(t1, t2), axis=1)
        t_far = np.nanmin(np.maximum(t1, t2), axis=1)
        hit = (t_far >= t_near) & (t_near > 0)
        t_hit = np.where(hit & (t_near < t_hit), t_near, t_hit)
    depth_m = t_hit
    if noise_rng is not None and noise_at_4m_m > 0:
        finite = np.isfinite(depth_m)
        noise = noise_rng.normal(0.0, 1.0, depth_m.shape) * noise_at_4m_m * (np.where(finite, depth_m, 0) / 4.0) ** 2
        depth_m = np.where(finite, depth_m + noise, np.inf)
    ok = np.isfinite(depth_m) & (depth_m <= max_depth_m) & (depth_m >= 0.4)
    depth_mm = np.where(ok, np.round(np.where(ok, depth_m, 0) * 1000.0), 0).astype(np.uint16)
    return depth_mm.reshape(intrinsics.height, intrinsics.width)


def frame_of(depth_mm: np.ndarray, intrinsics: Intrinsics, stamp_ns: int = 0) -> RgbdFrame:
    colour = np.zeros((intrinsics.height, intrinsics.width, 3), dtype=np.uint8)
    return RgbdFrame(colour, depth_mm, intrinsics, stamp_ns)
