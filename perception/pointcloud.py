"""Depth image -> 3-D points, in the camera frame or straight into the map frame.

The ray of every pixel is computed once per (intrinsics, stride) in :class:`RayTable`, so a
frame costs a few array multiplies instead of a per-pixel unprojection (the thesis spent 67 ms
per frame on the point cloud). Depth from the D455 is rectified, so the pinhole model is used
unless the table is built with ``undistort=True``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from common.camera import Intrinsics

DEFAULT_BAND_MIN_M = 0.05
DEFAULT_BAND_MAX_M = 1.0


@dataclass(frozen=True, eq=False)
class RayTable:
    """Per-pixel ray (x/z, y/z) of the sampled pixels; the point of a pixel is depth_m * (x/z, y/z, 1).

    ``stride`` keeps every stride-th pixel in both directions, starting at pixel (0, 0).
    """

    intrinsics: Intrinsics
    stride: int
    x_over_z: np.ndarray  # float32 (rows, cols)
    y_over_z: np.ndarray  # float32 (rows, cols)

    @classmethod
    def build(cls, intrinsics: Intrinsics, stride: int = 1, undistort: bool = False) -> "RayTable":
        if stride < 1:
            raise ValueError(f"pixel stride must be >= 1, got {stride}")
        u = np.arange(0, intrinsics.width, stride, dtype=np.float64)
        v = np.arange(0, intrinsics.height, stride, dtype=np.float64)
        uu, vv = np.meshgrid(u, v)
        if undistort and any(intrinsics.distortion):
            pixels = np.stack([uu.ravel(), vv.ravel()], axis=1).reshape(-1, 1, 2)
            normalised = cv2.undistortPoints(pixels, intrinsics.K, np.asarray(intrinsics.distortion))
            xz = normalised[:, 0, 0].reshape(uu.shape)
            yz = normalised[:, 0, 1].reshape(uu.shape)
        else:
            xz = (uu - intrinsics.cx) / intrinsics.fx
            yz = (vv - intrinsics.cy) / intrinsics.fy
        return cls(intrinsics, stride, xz.astype(np.float32), yz.astype(np.float32))

    @property
    def shape(self) -> tuple[int, int]:
        return self.x_over_z.shape

    @property
    def max_range_per_depth(self) -> float:
        """Largest Euclidean range per metre of depth over all pixels (the image corners)."""
        return float(np.sqrt(self.x_over_z**2 + self.y_over_z**2 + 1.0).max())

    def sample(self, depth_mm: np.ndarray) -> np.ndarray:
        """The pixels this table covers, as a strided view of ``depth_mm``."""
        if depth_mm.shape != (self.intrinsics.height, self.intrinsics.width):
            raise ValueError(
                f"depth image is {depth_mm.shape[1]}x{depth_mm.shape[0]}, the ray table was built "
                f"for {self.intrinsics.width}x{self.intrinsics.height}"
            )
        return depth_mm[:: self.stride, :: self.stride]


def backproject(depth_mm: np.ndarray, rays: RayTable) -> np.ndarray:
    """(N, 3) float32 camera-frame points (x right, y down, z forward, metres) of the valid pixels."""
    d = rays.sample(depth_mm)
    valid = d > 0
    z_m = d[valid].astype(np.float32) * np.float32(0.001)
    return np.stack([z_m * rays.x_over_z[valid], z_m * rays.y_over_z[valid], z_m], axis=1)


def transform_points(points: np.ndarray, T_b_a: np.ndarray) -> np.ndarray:
    """Points (N, 3) in frame a -> frame b."""
    R = T_b_a[:3, :3].astype(np.float32)
    t = T_b_a[:3, 3].astype(np.float32)
    return points @ R.T + t


def map_points(depth_mm: np.ndarray, rays: RayTable, T_map_camera: np.ndarray) -> np.ndarray:
    """(N, 3) map-frame points of the valid pixels of one depth image."""
    return transform_points(backproject(depth_mm, rays), T_map_camera)


def height_band_mask(points_map: np.ndarray, min_m: float = DEFAULT_BAND_MIN_M,
                     max_m: float = DEFAULT_BAND_MAX_M) -> np.ndarray:
    """Points whose height above the floor (map z) can hit the robot: min_m <= z <= max_m."""
    if not min_m < max_m:
        raise ValueError(f"height band needs min < max, got {min_m} .. {max_m} m")
    z = points_map[:, 2]
    return (z >= min_m) & (z <= max_m)

