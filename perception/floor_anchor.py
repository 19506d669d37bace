"""Hold SLAM's height, pitch and roll to the floor the camera actually sees.

Visual SLAM drifts slowly in every degree of freedom; for mapping the harmful part is the tilt and
height: 0.6 deg of pitch and 4 cm of height error (measured on a 60 s drive in the simulator) lift
the floor 3.5 m ahead above the 5 cm obstacle band, and the grid fills with false obstacles. The robot
rolls on that floor, so a floor plane fitted every few frames fixes exactly those three degrees of
freedom; x, y and yaw stay SLAM's.
"""

from __future__ import annotations

import math

import numpy as np

from common.camera import RgbdFrame
from common.geometry import rot_z
from perception.floor import FloorConfig, FloorNotFoundError, estimate_floor

# A cheaper fit than the initialisation's (every 2nd pixel of 4, fewer hypotheses): it runs often.
ANCHOR_FLOOR = FloorConfig(pixel_stride=4, ransac_iterations=80, ransac_sample_points=1500)


class FloorAnchor:
    def __init__(self, every_n_frames: int = 5, config: FloorConfig = ANCHOR_FLOOR,
                 max_correction_rad: float = math.radians(5.0), max_correction_m: float = 0.15) -> None:
        self.every = every_n_frames
        self.config = config
        self.max_rad = max_correction_rad
        self.max_m = max_correction_m
        self._count = 0
        self.delta_R = np.eye(3)
        self.delta_z_m = 0.0
        self.fits = 0
        self.misses = 0

    def correct(self, frame: RgbdFrame, T_map_camera: np.ndarray) -> np.ndarray:
        """The SLAM pose with its tilt and height taken from the floor (refreshed every n frames)."""
        self._count += 1
        if self._count % self.every == 1 or self.every == 1:
            self._refresh(frame, T_map_camera)
        T = T_map_camera.copy()
        T[:3, :3] = self.delta_R @ T_map_camera[:3, :3]
        T[2, 3] = T_map_camera[2, 3] + self.delta_z_m
        return T

    def _refresh(self, frame: RgbdFrame, T_map_camera: np.ndarray) -> None:
        try:
            floor = estimate_floor(frame.depth_mm, frame.intrinsics, config=self.config)
        except FloorNotFoundError:
            self.misses += 1  # facing a wall or covered: keep the last correction
            return
        R_slam = T_map_camera[:3, :3]
        forward = R_slam @ np.array([0.0, 0.0, 1.0])
        yaw = math.atan2(forward[1], forward[0])
        R_fixed = rot_z(yaw) @ floor.R_floor_camera
        delta_R = R_fixed @ R_slam.T
        delta_z = floor.camera_height_m - float(T_map_camera[2, 3])
        # Plausible means close to the correction in force: SLAM's own drift may grow without bound
        # over a long drive (the correction with it), but the floor does not jump between two fits.
        change = delta_R @ self.delta_R.T
        angle = math.acos(max(-1.0, min(1.0, (np.trace(change) - 1.0) / 2.0)))
        if angle > self.max_rad or abs(delta_z - self.delta_z_m) > self.max_m:
            self.misses += 1  # an implausible fit (a table top, a ramp): do not trust it
            return
        self.delta_R, self.delta_z_m = delta_R, delta_z
        self.fits += 1


__all__ = ["FloorAnchor", "ANCHOR_FLOOR"]
