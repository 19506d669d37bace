"""One depth frame -> per-cell point counts in a window of the grid around the camera.

The frame is binned into a window (the cells within reach of the camera) rather than the whole
grid, so the cost does not grow with the map. Everything is whole-array numpy: the pixel rays
come from a :class:`~perception.pointcloud.RayTable`, the pose is folded into three per-pixel
coefficients, and one ``np.bincount`` sorts every pixel into "in the height band", "floor level"
or "dropped" at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.gridmap import GridGeometry
from perception.pointcloud import RayTable


@dataclass(frozen=True)
class BandConfig:
    """Which points mark obstacles and which only show free floor."""

    band_min_m: float = 0.05  # points between band_min and band_max above the floor are obstacles
    band_max_m: float = 1.0
    floor_tolerance_m: float = 0.15  # points down to this far below the floor still show floor
    mark_max_m: float = 3.5  # obstacles further (optical depth) than this are not marked: the D455's
    # depth error grows with distance squared and passes half a cell (5 cm) near 3.2 m ...
    clear_max_m: float = 5.0  # ... and nothing further than this is used at all (floor points beyond the
    # marking range still clear the cells in front of them)

    def __post_init__(self) -> None:
        if not self.band_min_m < self.band_max_m:
            raise ValueError(f"height band needs min < max, got {self.band_min_m} .. {self.band_max_m} m")
        if not 0 < self.mark_max_m <= self.clear_max_m:
            raise ValueError(f"need 0 < mark_max_m <= clear_max_m, got {self.mark_max_m}, {self.clear_max_m}")


@dataclass
class FrameBins:
    """What one frame saw, cell by cell, inside ``window`` (a sub-grid of the map grid).

    ``band_points`` counts in-band points within the marking range, scaled by stride^2 so the
    numbers mean "points at full resolution" whatever the stride. ``seen`` marks cells with any
    usable point (floor level or in band): the ends of the free-space rays.
    """

    window: GridGeometry
    row0: int  # window cell (0, 0) is grid cell (row0, col0)
    col0: int
    band_points: np.ndarray  # float32 (h, w)
    seen: np.ndarray  # bool (h, w)
    camera_rc: tuple[float, float]  # camera position in window cell units (row, col), fractional


@dataclass
class ProjectedFrame:
    """Map-frame coordinates of the sampled pixels (same shape as the ray table)."""

    x_m: np.ndarray
    y_m: np.ndarray
    z_m: np.ndarray
    depth_mm: np.ndarray  # strided view of the input


def project_depth(depth_mm: np.ndarray, rays: RayTable, T_map_camera: np.ndarray,
                  already_sampled: bool = False) -> ProjectedFrame:
    """Map-frame x, y, z of every sampled pixel (invalid pixels land on the camera centre).

    ``already_sampled``: ``depth_mm`` is ``rays.sample(...)`` of a frame (e.g. after filtering).
    """
    d = depth_mm if already_sampled else rays.sample(depth_mm)
    if d.shape != rays.shape:
        raise ValueError(f"sampled depth {d.shape} does not match the ray table {rays.shape}")
    R = T_map_camera[:3, :3]
    t = T_map_camera[:3, 3]
    coords = []
    for k in range(3):
        # x_map = depth_m * (R_k0 * x/z + R_k1 * y/z + R_k2) + t_k, with mm -> m folded in.
        coeff = rays.x_over_z * np.float32(R[k, 0] * 1e-3)
        coeff += rays.y_over_z * np.float32(R[k, 1] * 1e-3)
        coeff += np.float32(R[k, 2] * 1e-3)
        coeff *= d
        coeff += np.float32(t[k])
        coords.append(coeff)
    return ProjectedFrame(coords[0], coords[1], coords[2], d)


def bin_projected(frame: ProjectedFrame, window: GridGeometry, row0: int, col0: int,
                  camera_xy_m: tuple[float, float], band: BandConfig, stride: int) -> FrameBins:
    """Count in-band and floor-level points per window cell.

    Precondition (the Mapper guarantees it): every point within ``band.clear_max_m`` of optical
    depth lies inside ``window``. That lets the cell index be a float32 multiply and an int32
    truncation, the same cells as ``GridGeometry.cell_of`` at a third of its cost (the hot path of
    the whole chain; a test pins the two to each other).
    """
    d = frame.depth_mm
    z = frame.z_m
    usable = (d > 0) & (d <= np.uint16(min(band.clear_max_m * 1000.0, 65535)))
    in_band = (z >= np.float32(band.band_min_m)) & (z <= np.float32(band.band_max_m))
    marking = usable & in_band & (d <= np.uint16(min(band.mark_max_m * 1000.0, 65535)))
    floor_level = usable & (z < np.float32(band.band_min_m)) & (z >= np.float32(-band.floor_tolerance_m))
    flat = _window_flat_index(frame.x_m, frame.y_m, window)
    n = window.width * window.height
    index = np.where(marking, flat, np.where(floor_level, flat + np.int32(n), np.int32(2 * n)))
    counts = np.bincount(index.ravel(), minlength=2 * n + 1)
    band_points = counts[:n].astype(np.float32).reshape(window.shape) * np.float32(stride * stride)
    seen = (counts[:n] + counts[n:2 * n]).reshape(window.shape) > 0
    cam_row = (camera_xy_m[1] - window.origin_y_m) / window.cell_size_m
    cam_col = (camera_xy_m[0] - window.origin_x_m) / window.cell_size_m
    return FrameBins(window, row0, col0, band_points, seen, (cam_row, cam_col))


def _window_flat_index(x_m: np.ndarray, y_m: np.ndarray, window: GridGeometry) -> np.ndarray:
    """row * width + col of points known to lie inside ``window`` (int32)."""
    inv_cell = np.float32(1.0 / window.cell_size_m)
    col_f = x_m - np.float32(window.origin_x_m)
    col_f *= inv_cell
    row_f = y_m - np.float32(window.origin_y_m)
    row_f *= inv_cell
    flat = row_f.astype(np.int32)
    flat *= np.int32(window.width)
    flat += col_f.astype(np.int32)
    return flat


def suppress_range_smear(band_points: np.ndarray, camera_rc: tuple[float, float], ratio: float) -> np.ndarray:
    """Copy of ``band_points`` without the cells that are depth-noise smear of a neighbour.

    Depth noise moves points along the viewing ray, so one surface at 3 m spills 10-20 % of its
    points into the cells just in front of and behind it. A cell holding less than ``ratio`` times
    the points of its neighbour along the ray (towards or away from the camera) is such spill and
    is dropped; a thin obstacle with a cell of its own, or a wall seen at a grazing angle (whose
    neighbours along the ray hold about as many points), stays.
    """
    if ratio <= 0.0:
        return band_points
    h, w = band_points.shape
    rows, cols = np.divmod(np.flatnonzero(band_points), w)  # only the few cells with points
    angle = np.arctan2(rows + 0.5 - camera_rc[0], cols + 0.5 - camera_rc[1])
    step_r = np.rint(np.sin(angle)).astype(np.int64)
    step_c = np.rint(np.cos(angle)).astype(np.int64)
    padded = np.pad(band_points, 1)
    behind = padded[rows + 1 + step_r, cols + 1 + step_c]
    front = padded[rows + 1 - step_r, cols + 1 - step_c]
    spill = band_points[rows, cols] < np.float32(ratio) * np.maximum(behind, front)
    out = band_points.copy()
    out[rows[spill], cols[spill]] = 0.0
    return out
