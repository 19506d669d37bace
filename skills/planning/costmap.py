"""What the robot may drive through: the footprint-inflated grid, inferred walls and unseen shadows.

One :class:`Costmap` is built per grid message and shared by the planner, the blockage check and the
follower's free-distance limit, so all three agree on the same rules (docs/navigation.md):

- **blocked**: cells whose centre is nearer than the footprint radius plus the clearance margin (plus
  half a cell, for where inside its cell an obstacle may stand) to an occupied cell. A path of cell
  centres outside ``blocked`` keeps ``radius + margin`` from every occupied cell.
- **inferred walls**: unknown cells on a straight gap shorter than ``infer_gap_m`` between two
  occupied cells (directional morphological closings, applied to unknown cells only). They are a
  hypothesis: the search crosses them only in its last pass, when nothing else reaches the goal, and
  the follower never drives onto them before the camera has seen them. A wall seen on both sides of an
  unseen stretch is assumed to go on until the camera sees through it; cells seen free are never
  inferred, so an open door that was seen stays open.
- **shadow**: unknown cells within ``shadow_reach_m`` of an occupied cell - the unseen ends and backs of
  obstacles. The planner avoids them when it can and charges them when it cannot.
- **outline**: the convex hull of every occupied (and inferred) cell - the room as far as its walls have
  been seen. When the goal lies inside it, unknown cells outside it are closed to the planner: a route
  may not leave the room through a stretch of wall the camera has not seen and come back in elsewhere.
  A goal outside the outline (beyond the seen walls, across a hall) keeps the optimistic routing.
- **distances** from every cell to the nearest occupied (or inferred) cell, for the footprint checks of
  the free-distance limit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from common.gridmap import OCCUPIED, UNKNOWN, GridGeometry, classify
from skills.planning.inflation import inflate
from skills.planning.result import PlanningError

ROBOT_RADIUS_M = 0.16
"""SK8O is 0.32 m wide: its footprint is a 0.16 m circle about the wheel axle's midpoint."""
CLEARANCE_M = 0.05
"""Margin kept beyond the footprint from any occupied cell."""


@dataclass(frozen=True)
class CostmapConfig:
    """Footprint and the rules for unseen space. Defaults: SK8O's footprint, 10 cm cells."""

    robot_radius_m: float = ROBOT_RADIUS_M
    clearance_m: float = CLEARANCE_M
    inflation_cells: int | None = None  # overrides the footprint-derived radius (thesis: 2, square)
    infer_gap_m: float = 1.0
    shadow_reach_m: float = 0.5

    def __post_init__(self) -> None:
        for name in ("robot_radius_m", "clearance_m", "infer_gap_m", "shadow_reach_m"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise PlanningError(f"{name} must be a finite number >= 0, got {value}")
        if self.inflation_cells is not None and self.inflation_cells < 0:
            raise PlanningError(f"inflation_cells must be >= 0, got {self.inflation_cells}")

    def inflation_radius_cells(self, cell_size_m: float) -> float:
        """Blocked radius around an occupied cell's centre, in cells (Euclidean)."""
        if self.inflation_cells is not None:
            return float(self.inflation_cells)
        return (self.robot_radius_m + self.clearance_m) / cell_size_m + 0.5


@dataclass(frozen=True, eq=False)
class Costmap:
    """The planning and driving view of one grid (see the module docstring for each layer)."""

    geometry: GridGeometry
    classes: np.ndarray  # FREE / OCCUPIED / UNKNOWN per cell
    occupied: np.ndarray  # seen occupied, plus marked (stall) cells
    inferred: np.ndarray  # unknown cells inferred to be wall
    blocked: np.ndarray  # inflated occupied + inferred: the footprint's centre may not enter
    seen_blocked: np.ndarray  # inflated occupied only: the last-resort search may cross inferred walls
    shadow: np.ndarray  # unknown, not blocked, near an occupied cell
    inside_outline: np.ndarray  # inside the convex hull of the occupied and inferred cells
    occupied_distance_m: np.ndarray  # cell centre -> nearest occupied or inferred cell centre
    config: CostmapConfig

    @property
    def keep_out_m(self) -> float:
        """Centre distance to an occupied cell's centre that the footprint keeps (the blocked radius)."""
        return self.config.inflation_radius_cells(self.geometry.cell_size_m) * self.geometry.cell_size_m

    @property
    def outside_outline(self) -> np.ndarray:
        """Unknown cells beyond the seen outline: closed to routes towards a goal inside it."""
        outside: np.ndarray = ~self.inside_outline & (self.classes == UNKNOWN)
        return outside

    def goal_inside_outline(self, row: int | np.integer[Any], col: int | np.integer[Any]) -> bool:
        return bool(self.geometry.contains(row, col) and self.inside_outline[row, col])


def convex_outline(mask: np.ndarray) -> np.ndarray:
    """Cells inside the convex hull of the True cells of ``mask`` (empty when there are fewer than 3)."""
    rows, cols = np.nonzero(mask)
    out = np.zeros(mask.shape, dtype=np.uint8)
    if len(rows) >= 3:
        hull = cv2.convexHull(np.stack([cols, rows], axis=1).astype(np.int32))
        cv2.fillConvexPoly(out, hull, 1)
    return out.astype(bool)


def line_element(length_cells: int, angle_rad: float) -> np.ndarray:
    """Boolean structuring element: a digital line of ``length_cells`` through the middle."""
    half = length_cells // 2
    t = np.linspace(-half, half, 4 * length_cells + 1)
    rows = np.rint(t * np.sin(angle_rad)).astype(int) + half
    cols = np.rint(t * np.cos(angle_rad)).astype(int) + half
    element = np.zeros((2 * half + 1, 2 * half + 1), dtype=bool)
    element[rows, cols] = True
    return element


INFER_DIRECTIONS = 8  # line closings every 22.5 degrees


def infer_walls(classes: np.ndarray, gap_cells: float) -> np.ndarray:
    """Unknown cells on a straight gap shorter than ``gap_cells`` between two occupied cells.

    The union of morphological closings of the occupied cells with lines in eight directions: a
    line can bridge an unseen stretch of a thin wall, which a disc cannot (it slips round the
    ends). Only unknown cells are ever inferred.
    """
    occupied = classes == OCCUPIED
    length = int(np.floor(gap_cells)) + 1
    if length < 3 or not occupied.any():
        return np.zeros(classes.shape, dtype=bool)
    pad = length
    padded = np.pad(occupied.astype(np.uint8), pad)  # nothing beyond the grid is taken for wall
    closed: np.ndarray = np.zeros(padded.shape, dtype=np.uint8)
    for k in range(INFER_DIRECTIONS):
        element = line_element(length, k * np.pi / INFER_DIRECTIONS).astype(np.uint8)
        closed |= cv2.morphologyEx(padded, cv2.MORPH_CLOSE, element)  # OpenCV: ~30x scipy's closing
    inferred: np.ndarray = closed[pad:-pad, pad:-pad].astype(bool) & (classes == UNKNOWN)
    return inferred


def build_costmap(log_odds: np.ndarray, geometry: GridGeometry, config: CostmapConfig | None = None,
                  marked_xy: np.ndarray | None = None) -> Costmap:
    """All layers of one grid. ``marked_xy`` (N, 2) are map points to treat as occupied (a stall)."""
    config = config or CostmapConfig()
    if log_odds.shape != geometry.shape:
        raise PlanningError(f"grid shape {log_odds.shape} != geometry shape {geometry.shape}")
    c = geometry.cell_size_m
    classes = classify(log_odds)
    if marked_xy is not None and len(marked_xy):
        pts = np.asarray(marked_xy, dtype=float).reshape(-1, 2)
        rows, cols = geometry.cell_of(pts[:, 0], pts[:, 1])
        inside = geometry.contains(rows, cols)
        classes = classes.copy()
        classes[rows[inside], cols[inside]] = OCCUPIED
    occupied = classes == OCCUPIED
    inferred = infer_walls(classes, config.infer_gap_m / c)
    solid = occupied | inferred
    if solid.any():  # OpenCV's exact Euclidean transform: the same distances as scipy's, about 2x faster
        occupied_distance_m = cv2.distanceTransform((~solid).astype(np.uint8), cv2.DIST_L2,
                                                    cv2.DIST_MASK_PRECISE).astype(float) * c
    else:
        occupied_distance_m = np.full(classes.shape, np.inf)
    blocked = _inflate(solid, config, c)
    seen_blocked = _inflate(occupied, config, c)
    shadow = (classes == UNKNOWN) & ~blocked & (occupied_distance_m <= config.shadow_reach_m + 1e-9)
    return Costmap(geometry, classes, occupied, inferred, blocked, seen_blocked, shadow, convex_outline(solid),
                   occupied_distance_m, config)


def _inflate(mask: np.ndarray, config: CostmapConfig, cell_size_m: float) -> np.ndarray:
    """Cells whose centre is within the inflation radius of a True cell."""
    if config.inflation_cells is not None:
        # The thesis' square inflation (5 x 5 block for 2 cells), kept for missions that ask for it.
        return inflate(mask, config.inflation_cells, "square")
    return inflate(mask, config.inflation_radius_cells(cell_size_m), "disc")


__all__ = ["CLEARANCE_M", "ROBOT_RADIUS_M", "Costmap", "CostmapConfig", "build_costmap", "convex_outline",
           "infer_walls",
           "line_element"]
