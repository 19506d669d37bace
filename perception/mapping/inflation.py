"""Grow obstacles by the robot's size so a planner can treat the robot as a point.

Two methods, both returning a bool "blocked" array of the grid's shape:

- ``inflate_block``: the thesis' square, every occupied cell becomes a (2k+1) x (2k+1) block
  (k = 2 cells: at least 20 cm clearance for the 32 cm robot at 10 cm cells);
- ``inflate_radius``: every cell whose centre lies within ``radius_m`` of an occupied cell's
  centre, from an exact Euclidean distance transform (robot radius 0.16 m + margin).
"""

from __future__ import annotations

import cv2
import numpy as np

from bus.gridmap import OCCUPIED_ABOVE

ROBOT_RADIUS_M = 0.16
DEFAULT_MARGIN_M = 0.05
THESIS_BLOCK_CELLS = 2


def occupied_from_log_odds(log_odds: np.ndarray, occupied_above: float = OCCUPIED_ABOVE) -> np.ndarray:
    return log_odds > occupied_above


def inflate_block(occupied: np.ndarray, cells: int = THESIS_BLOCK_CELLS) -> np.ndarray:
    """Occupied cells grown to (2 cells + 1)-square blocks."""
    if cells < 0:
        raise ValueError(f"inflation must be >= 0 cells, got {cells}")
    src = np.ascontiguousarray(occupied, dtype=np.uint8)
    if cells == 0:
        return src.astype(bool)
    kernel = np.ones((2 * cells + 1, 2 * cells + 1), dtype=np.uint8)
    return cv2.dilate(src, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0).astype(bool)


def inflate_radius(occupied: np.ndarray, cell_size_m: float,
                   radius_m: float = ROBOT_RADIUS_M + DEFAULT_MARGIN_M) -> np.ndarray:
    """Cells within ``radius_m`` (centre to centre) of any occupied cell."""
    if radius_m < 0 or cell_size_m <= 0:
        raise ValueError(f"need radius >= 0 and cell size > 0, got {radius_m} m, {cell_size_m} m")
    free = np.ascontiguousarray(~np.asarray(occupied, dtype=bool), dtype=np.uint8)
    if free.all():
        return np.zeros(free.shape, dtype=bool)
    distance_cells = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return distance_cells <= np.float32(radius_m / cell_size_m + 1e-4)


def inflate(occupied: np.ndarray, cell_size_m: float, method: str = "radius",
            radius_m: float = ROBOT_RADIUS_M + DEFAULT_MARGIN_M, block_cells: int = THESIS_BLOCK_CELLS) -> np.ndarray:
    """``method`` = "block" (thesis) or "radius" (distance transform)."""
    if method == "block":
        return inflate_block(occupied, block_cells)
    if method == "radius":
        return inflate_radius(occupied, cell_size_m, radius_m)
    raise ValueError(f"unknown inflation method {method!r}; use 'block' or 'radius'")
