"""How far the robot may drive along its path on cells the camera has seen free.

The rule (docs/navigation.md): the footprint's centre may advance along the path while every cell
within the footprint radius is seen free and no occupied cell lies within the footprint radius plus
the clearance margin plus half a cell (the planner's blocked radius, so the two agree), or nearer than
the robot already is. Cells under the robot's current footprint count as free: it stands there, and the
camera never sees the floor under itself. The first sample that breaks the rule ends the free
distance; the follower stops before it and turns to look at it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from common.gridmap import FREE
from skills.control.path import Polyline

if TYPE_CHECKING:  # the costmap is the planning library's; only its arrays are read here
    from skills.planning.costmap import Costmap

HORIZON_M = 3.0
"""How far ahead the rule is checked: beyond the braking distance at any speed the robot drives."""
MOTION_HORIZON_S = 1.5
MIN_MOTION_REACH_M = 0.3


@dataclass(frozen=True)
class FreeAhead:
    """Free distance along the path from the robot's progress point, and what ends it."""

    distance_m: float
    blocked_xy: tuple[float, float] | None = None  # first point the footprint may not reach (None: clear)
    reason: str = ""  # "not seen free", "occupied", "outside the map"


@functools.lru_cache(maxsize=8)
def _footprint_offsets(radius_m: float, cell_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Cell offsets of the footprint: cells whose centre lies within the radius, less half a cell."""
    reach = max(radius_m - cell_m / 2.0, 0.0) / cell_m
    k = int(np.floor(reach))
    dr, dc = np.mgrid[-k:k + 1, -k:k + 1]
    keep = dr * dr + dc * dc <= reach * reach + 1e-9
    return dr[keep], dc[keep]


def _footprint_ok(costmap: "Costmap", pts: np.ndarray, robot_xy: tuple[float, float]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each footprint centre in ``pts``: (allowed, inside the map, clear of occupied cells)."""
    g = costmap.geometry
    cfg = costmap.config
    cell = g.cell_size_m
    rows, cols = g.cell_of(pts[:, 0], pts[:, 1])
    inside = g.contains(rows, cols)
    dr, dc = _footprint_offsets(cfg.robot_radius_m, cell)
    fr = rows[:, None] + dr[None, :]
    fc = cols[:, None] + dc[None, :]
    in_grid = (fr >= 0) & (fr < g.height) & (fc >= 0) & (fc < g.width)
    seen_free = np.zeros(fr.shape, dtype=bool)
    seen_free[in_grid] = costmap.classes[fr[in_grid], fc[in_grid]] == FREE
    # numpy's stubs type all(axis=...) as bool-or-array; over axis 1 of a 2-D array it is an array.
    unseen_ok: np.ndarray = seen_free.all(axis=1)  # type: ignore[assignment]
    standing = cfg.robot_radius_m + cfg.clearance_m
    near_robot = np.flatnonzero(~unseen_ok & (np.hypot(pts[:, 0] - robot_xy[0], pts[:, 1] - robot_xy[1])
                                              <= standing + cfg.robot_radius_m + cell))
    if len(near_robot):  # cells under the robot's own footprint count as seen
        cx, cy = g.centre_of(fr[near_robot], fc[near_robot])
        under = np.hypot(cx - robot_xy[0], cy - robot_xy[1]) <= standing
        unseen_ok[near_robot] = (seen_free[near_robot] | under).all(axis=1)
    r, c = np.where(inside, rows, 0), np.where(inside, cols, 0)
    near_m = costmap.occupied_distance_m[r, c]
    here_rc = g.cell_of(robot_xy[0], robot_xy[1])
    here_m = float(costmap.occupied_distance_m[here_rc]) if g.contains(*here_rc) else np.inf
    # Never nearer to an obstacle than the clearance, or than the robot already is (after a stall).
    occupied_ok = (near_m > costmap.keep_out_m - 1e-9) | (near_m >= here_m - 1e-9)
    return inside & unseen_ok & occupied_ok, inside, occupied_ok


def _first_bad(s: np.ndarray, pts: np.ndarray, ok: np.ndarray, inside: np.ndarray, occupied_ok: np.ndarray,
               step: float) -> FreeAhead:
    bad = np.flatnonzero(~ok)
    if len(bad) == 0:
        return FreeAhead(float(s[-1] - s[0]))
    i = int(bad[0])
    reason = "outside the map" if not inside[i] else ("occupied" if not occupied_ok[i] else "not seen free")
    return FreeAhead(float(max(0.0, s[i] - s[0] - step)), (float(pts[i, 0]), float(pts[i, 1])), reason)


def free_ahead(costmap: "Costmap", path: Polyline, s_from_m: float, robot_xy: tuple[float, float],
               horizon_m: float = HORIZON_M) -> FreeAhead:
    """Walk the path from arc length ``s_from_m`` in half-cell steps and apply the rule above."""
    step = costmap.geometry.cell_size_m / 2.0
    s_end = min(path.length_m, s_from_m + horizon_m)
    if s_end <= s_from_m:
        return FreeAhead(0.0)
    s = np.append(np.arange(s_from_m, s_end, step), s_end)
    pts = path.points_at(s)
    return _first_bad(s, pts, *_footprint_ok(costmap, pts, robot_xy), step)


def free_along_motion(costmap: "Costmap", pose_xy_yaw: tuple[float, float, float], speed_mps: float,
                      yaw_rate_rps: float, horizon_s: float = MOTION_HORIZON_S,
                      min_reach_m: float = MIN_MOTION_REACH_M) -> FreeAhead:
    """The same rule along the arc the command itself would drive, not the path.

    A control law that cuts a corner leaves the path it was given; this checks where the wheels are
    actually going: the unicycle arc of (speed, yaw rate) for ``horizon_s``, at least ``min_reach_m``.
    """
    step = costmap.geometry.cell_size_m / 2.0
    reach = max(abs(speed_mps) * horizon_s, min_reach_m)
    s = np.append(np.arange(0.0, reach, step), reach)
    x, y, yaw = pose_xy_yaw
    curvature = yaw_rate_rps / speed_mps if abs(speed_mps) > 1e-6 else 0.0
    if abs(curvature) > 1e-9:
        heading = yaw + curvature * s
        xs = x + (np.sin(heading) - np.sin(yaw)) / curvature
        ys = y - (np.cos(heading) - np.cos(yaw)) / curvature
    else:
        xs, ys = x + s * np.cos(yaw), y + s * np.sin(yaw)
    pts = np.stack([xs, ys], axis=1)
    return _first_bad(s, pts, *_footprint_ok(costmap, pts, (x, y)), step)


def free_along_segment(costmap: "Costmap", robot_xy: tuple[float, float], end_xy: tuple[float, float]
                       ) -> FreeAhead:
    """The same rule along the straight line from the robot to a point (a carrot)."""
    step = costmap.geometry.cell_size_m / 2.0
    a, b = np.asarray(robot_xy, dtype=float), np.asarray(end_xy, dtype=float)
    length = float(np.hypot(*(b - a)))
    s = np.append(np.arange(0.0, length, step), length)
    pts = a + (b - a) * (s / max(length, 1e-12))[:, None]
    return _first_bad(s, pts, *_footprint_ok(costmap, pts, robot_xy), step)


class FootprintCheck:
    """The free-space rule around one pose, in the three forms the follower asks it."""

    def __init__(self, costmap: "Costmap", pose_xy_yaw: tuple[float, float, float]) -> None:
        self.costmap = costmap
        self.pose = (float(pose_xy_yaw[0]), float(pose_xy_yaw[1]), float(pose_xy_yaw[2]))

    def along_path(self, path: Polyline, s_from_m: float) -> FreeAhead:
        return free_ahead(self.costmap, path, s_from_m, self.pose[:2])

    def along_motion(self, speed_mps: float, yaw_rate_rps: float) -> FreeAhead:
        return free_along_motion(self.costmap, self.pose, speed_mps, yaw_rate_rps)

    def to_point(self, xy: np.ndarray) -> FreeAhead:
        return free_along_segment(self.costmap, self.pose[:2], (float(xy[0]), float(xy[1])))


__all__ = ["FootprintCheck", "FreeAhead", "HORIZON_M", "free_ahead", "free_along_motion", "free_along_segment"]
