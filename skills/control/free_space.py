"""How far the robot may drive along its path on cells the camera has seen free.

The rule (docs/navigation.md): the footprint's centre may advance along the path while every cell
within the footprint radius is seen free and no occupied cell lies within the footprint radius plus
the clearance margin (or nearer than the robot already is). Cells under the robot's current
footprint count as free: it stands there, and the camera never sees the floor under itself. The first sample that breaks the rule
ends the free distance; the follower stops before it and turns to look at it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from bus.gridmap import FREE
from skills.control.path import Polyline

if TYPE_CHECKING:  # the costmap is the planning library's; only its arrays are read here
    from skills.planning.costmap import Costmap

HORIZON_M = 3.0
"""How far ahead the rule is checked: beyond the braking distance at any speed the robot drives."""


@dataclass(frozen=True)
class FreeAhead:
    """Free distance along the path from the robot's progress point, and what ends it."""

    distance_m: float
    blocked_xy: tuple[float, float] | None = None  # first point the footprint may not reach (None: clear)
    reason: str = ""  # "not seen free", "occupied", "outside the map"


def free_ahead(costmap: "Costmap", path: Polyline, s_from_m: float, robot_xy: tuple[float, float],
               horizon_m: float = HORIZON_M) -> FreeAhead:
    """Walk the path from arc length ``s_from_m`` in half-cell steps and apply the rule above."""
    g = costmap.geometry
    cfg = costmap.config
    cell = g.cell_size_m
    step = cell / 2.0
    s_end = min(path.length_m, s_from_m + horizon_m)
    if s_end <= s_from_m:
        return FreeAhead(0.0)
    s = np.append(np.arange(s_from_m, s_end, step), s_end)
    pts = np.array([path.point_at(float(v)) for v in s])
    rows, cols = g.cell_of(pts[:, 0], pts[:, 1])
    inside = g.contains(rows, cols)
    # Footprint cells of every sample: the cells whose centre lies within the radius, less half a cell.
    reach = max(cfg.robot_radius_m - cell / 2.0, 0.0) / cell
    k = int(np.floor(reach))
    dr, dc = np.mgrid[-k:k + 1, -k:k + 1]
    keep = dr * dr + dc * dc <= reach * reach + 1e-9
    fr = rows[:, None] + dr[keep][None, :]
    fc = cols[:, None] + dc[keep][None, :]
    in_grid = g.contains(fr, fc)
    seen_free = np.zeros(fr.shape, dtype=bool)
    seen_free[in_grid] = costmap.classes[fr[in_grid], fc[in_grid]] == FREE
    cx, cy = g.centre_of(fr, fc)
    under_robot = np.hypot(cx - robot_xy[0], cy - robot_xy[1]) <= cfg.robot_radius_m + cfg.clearance_m
    unseen_ok = (seen_free | under_robot).all(axis=1)
    r, c = np.where(inside, rows, 0), np.where(inside, cols, 0)
    near_m = costmap.occupied_distance_m[r, c]
    here_rc = g.cell_of(robot_xy[0], robot_xy[1])
    here_m = float(costmap.occupied_distance_m[here_rc]) if g.contains(*here_rc) else np.inf
    # Never nearer to an obstacle than the clearance, or than the robot already is (after a stall).
    occupied_ok = (near_m > cfg.robot_radius_m + cfg.clearance_m - 1e-9) | (near_m >= here_m - 1e-9)
    ok = inside & unseen_ok & occupied_ok
    bad = np.flatnonzero(~ok)
    if len(bad) == 0:
        return FreeAhead(float(s_end - s_from_m))
    i = int(bad[0])
    reason = "outside the map" if not inside[i] else ("occupied" if not occupied_ok[i] else "not seen free")
    return FreeAhead(float(max(0.0, s[i] - s_from_m - step)), (float(pts[i, 0]), float(pts[i, 1])), reason)


__all__ = ["FreeAhead", "HORIZON_M", "free_ahead"]
