"""Obstacle inflation and clearance cost for the planner.

Perception publishes the grid un-inflated; the planner grows obstacles itself from the log-odds
grid it receives. The thesis grows
every occupied cell to a 5 x 5 block (2 cells each side, 20 cm at 10 cm cells) for the 32 cm
robot: that is ``inflate(occupied, 2)`` with the default square shape.
"""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage

from skills.planning.result import PlanningError

SHAPES = ("square", "disc")


def inflate(occupied: np.ndarray, radius_cells: float, shape: str = "square") -> np.ndarray:
    """Cells within ``radius_cells`` of an occupied cell (square = Chebyshev, disc = Euclidean).

    Distances are between cell centres; a disc radius may be fractional (a footprint in metres over
    the cell size), a square one is rounded down to whole cells.
    """
    if radius_cells < 0:
        raise PlanningError(f"inflation radius must be >= 0 cells, got {radius_cells}")
    if shape not in SHAPES:
        raise PlanningError(f"inflation shape must be one of {SHAPES}, got {shape!r}")
    occupied = np.asarray(occupied, dtype=bool)
    k = int(np.floor(radius_cells + 1e-9))
    if k == 0 or not occupied.any():
        return occupied.copy()
    if shape == "square":
        element = np.ones((2 * k + 1, 2 * k + 1), dtype=np.uint8)
    else:
        yy, xx = np.mgrid[-k:k + 1, -k:k + 1]
        element = (xx * xx + yy * yy <= radius_cells * radius_cells + 1e-9).astype(np.uint8)
    return cv2.dilate(occupied.astype(np.uint8), element, borderType=cv2.BORDER_CONSTANT, borderValue=0).astype(bool)


def clearance_cost(blocked: np.ndarray, cell_size_m: float, *, reach_m: float = 0.5,
                   decay_per_m: float = 6.0, weight: float = 2.0) -> np.ndarray:
    """Per-cell extra cost that falls off with distance from the blocked cells (Nav2-style).

    cost = weight * exp(-decay * d) for cells nearer than ``reach_m`` to a blocked cell, else 0,
    with d the distance in metres beyond the blocked region. A* multiplies each move's length by
    (1 + cost), so a path keeps off walls unless the detour is longer than the cost it saves.
    """
    if reach_m < 0 or decay_per_m < 0 or weight < 0:
        raise PlanningError("clearance reach, decay and weight must be non-negative")
    blocked = np.asarray(blocked, dtype=bool)
    if not blocked.any():
        return np.zeros(blocked.shape)
    distance_m: np.ndarray = (ndimage.distance_transform_edt(~blocked) - 1.0).clip(min=0.0) * cell_size_m
    cost = weight * np.exp(-decay_per_m * distance_m)
    cost[distance_m >= reach_m] = 0.0
    cost[blocked] = 0.0
    return cost
