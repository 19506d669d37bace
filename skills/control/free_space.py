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
import weakref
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


@dataclass
class _Lookups:
    """What the rule needs of one costmap, per cell: worked out on its first use and kept with it."""

    seen_free: np.ndarray  # flat: every cell of a footprint centred here lies in the grid and is seen free
    occupied_distance_m: np.ndarray  # flat view of the costmap's distances
    here: tuple[tuple[float, float], float] = ((np.nan, np.nan), np.inf)  # last robot point, its distance


_LOOKUPS: "weakref.WeakKeyDictionary[Costmap, _Lookups]" = weakref.WeakKeyDictionary()


def footprint_seen_free(costmap: "Costmap") -> np.ndarray:
    """Per cell (rows x columns): every cell of a footprint centred there lies in the grid and is seen free.

    A pure function of the costmap (which is never changed once built), computed on its first use and
    kept with it: the follower asks about a few dozen footprint centres three times a tick, and one
    read of this array answers each instead of one read per footprint cell. A new grid is a new
    costmap, so a new array.
    """
    return _lookups(costmap).seen_free.reshape(costmap.geometry.shape)


def _lookups(costmap: "Costmap") -> _Lookups:
    found = _LOOKUPS.get(costmap)
    if found is None:
        g = costmap.geometry
        dr, dc = _footprint_offsets(costmap.config.robot_radius_m, g.cell_size_m)
        k = int(max(np.abs(dr).max(), np.abs(dc).max()))
        padded = np.zeros((g.height + 2 * k, g.width + 2 * k), dtype=bool)  # beyond the grid: not seen
        padded[k:k + g.height, k:k + g.width] = costmap.classes == FREE
        seen_free = np.ones(g.shape, dtype=bool)
        for a, b in zip(dr.tolist(), dc.tolist(), strict=True):
            seen_free &= padded[k + a:k + a + g.height, k + b:k + b + g.width]
        found = _LOOKUPS[costmap] = _Lookups(seen_free.ravel(), costmap.occupied_distance_m.ravel())
    return found


def _distance_here(costmap: "Costmap", lookups: _Lookups, robot_xy: tuple[float, float]) -> float:
    """Distance from the robot's cell to the nearest occupied one (inf off the grid); the last one is kept."""
    xy = (float(robot_xy[0]), float(robot_xy[1]))
    if lookups.here[0] != xy:
        g = costmap.geometry
        here_rc = g.cell_of(xy[0], xy[1])
        here_m = float(costmap.occupied_distance_m[here_rc]) if g.contains(*here_rc) else np.inf
        lookups.here = (xy, here_m)
    return lookups.here[1]


def _footprint_ok(costmap: "Costmap", pts: np.ndarray, robot_xy: tuple[float, float]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each footprint centre in ``pts``: (allowed, inside the map, clear of occupied cells)."""
    g = costmap.geometry
    cfg = costmap.config
    cell = g.cell_size_m
    lookups = _lookups(costmap)
    rows, cols = g.cell_of(pts[:, 0], pts[:, 1])
    inside = g.contains(rows, cols)
    flat = np.where(inside, rows * g.width + cols, 0)
    unseen_ok = lookups.seen_free[flat] & inside
    standing = cfg.robot_radius_m + cfg.clearance_m
    unseen = (~unseen_ok).nonzero()[0]
    if len(unseen):
        near_robot = unseen[np.hypot(pts[unseen, 0] - robot_xy[0], pts[unseen, 1] - robot_xy[1])
                            <= standing + cfg.robot_radius_m + cell]
        if len(near_robot):  # cells under the robot's own footprint count as seen: each cell looked at
            dr, dc = _footprint_offsets(cfg.robot_radius_m, cell)
            fr = rows[near_robot, None] + dr[None, :]
            fc = cols[near_robot, None] + dc[None, :]
            in_grid = (fr >= 0) & (fr < g.height) & (fc >= 0) & (fc < g.width)
            seen_free = np.zeros(fr.shape, dtype=bool)
            seen_free[in_grid] = costmap.classes[fr[in_grid], fc[in_grid]] == FREE
            cx, cy = g.centre_of(fr, fc)
            under = np.hypot(cx - robot_xy[0], cy - robot_xy[1]) <= standing
            unseen_ok[near_robot] = (seen_free | under).all(axis=1)
    near_m = lookups.occupied_distance_m[flat]
    here_m = _distance_here(costmap, lookups, robot_xy)
    # Never nearer to an obstacle than the clearance, or than the robot already is (after a stall).
    occupied_ok = (near_m > costmap.keep_out_m - 1e-9) | (near_m >= here_m - 1e-9)
    return inside & unseen_ok & occupied_ok, inside, occupied_ok


def _first_bad(s: np.ndarray, pts: np.ndarray, ok: np.ndarray, inside: np.ndarray, occupied_ok: np.ndarray,
               step: float) -> FreeAhead:
    i = int(ok.argmin())  # the first False
    if ok[i]:
        return FreeAhead(float(s[-1] - s[0]))
    reason = "outside the map" if not inside[i] else ("occupied" if not occupied_ok[i] else "not seen free")
    return FreeAhead(float(max(0.0, s[i] - s[0] - step)), (float(pts[i, 0]), float(pts[i, 1])), reason)


def free_ahead(costmap: "Costmap", path: Polyline, s_from_m: float, robot_xy: tuple[float, float],
               horizon_m: float = HORIZON_M) -> FreeAhead:
    """Walk the path from arc length ``s_from_m`` in half-cell steps and apply the rule above."""
    step = costmap.geometry.cell_size_m / 2.0
    s_end = min(path.length_m, s_from_m + horizon_m)
    if s_end <= s_from_m:
        return FreeAhead(0.0)
    s = np.concatenate((np.arange(s_from_m, s_end, step), (s_end,)))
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
    s = np.concatenate((np.arange(0.0, reach, step), (reach,)))
    x, y, yaw = pose_xy_yaw
    curvature = yaw_rate_rps / speed_mps if abs(speed_mps) > 1e-6 else 0.0
    if abs(curvature) > 1e-9:
        heading = yaw + curvature * s
        xs = x + (np.sin(heading) - np.sin(yaw)) / curvature
        ys = y - (np.cos(heading) - np.cos(yaw)) / curvature
    else:
        xs, ys = x + s * np.cos(yaw), y + s * np.sin(yaw)
    pts = np.empty((len(s), 2))
    pts[:, 0], pts[:, 1] = xs, ys
    return _first_bad(s, pts, *_footprint_ok(costmap, pts, (x, y)), step)


def free_along_segment(costmap: "Costmap", robot_xy: tuple[float, float], end_xy: tuple[float, float]
                       ) -> FreeAhead:
    """The same rule along the straight line from the robot to a point (a carrot)."""
    step = costmap.geometry.cell_size_m / 2.0
    a, b = np.asarray(robot_xy, dtype=float), np.asarray(end_xy, dtype=float)
    length = float(np.hypot(*(b - a)))
    s = np.concatenate((np.arange(0.0, length, step), (length,)))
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
