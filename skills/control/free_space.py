"""How far the robot may drive along its path on cells the camera has seen free.

The rule (docs/navigation.md): the footprint's centre may advance along the path while every cell
within the footprint radius is seen free and no occupied cell lies within the footprint radius plus
the clearance margin plus half a cell (the planner's blocked radius, so the two agree), or nearer than
the robot already is. Cells under the robot's current footprint count as free: it stands there, and the
camera never sees the floor under itself. The first sample that breaks the rule ends the free
distance; the follower stops before it and turns to look at it.

The follower asks three times a tick, and nearly always nothing is ahead. Those answers come from what
each costmap keeps about itself (cells that pass the rule outright, a summed-area table of the cells
that do not): a box round the samples, or a stretch of the path, holding no such cell passes as a
whole. Only samples that may fail go through the rule cell by cell; the answers are the same.
"""

from __future__ import annotations

import functools
import math
import weakref
from bisect import bisect_left, bisect_right
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from common.gridmap import FREE, GridGeometry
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
    clear: np.ndarray  # flat, the grid with a ring of cells round it: passes the rule outright (_all_clear)
    origin: np.ndarray  # the grid's origin (x, y)
    ring: np.ndarray  # (column, row) of the ring's far side: (width, height); its near side is -1
    strides: np.ndarray  # (1, width + 2): a (column, row) pair's offset in ``clear``, less ``first``
    first: int  # where cell (0, 0) sits in ``clear``
    unclear_before: np.ndarray  # summed-area table of the ringed grid's cells that are not clear
    boxes: "_Boxes"  # box questions answered from it
    here: tuple[tuple[float, float], float] = ((np.nan, np.nan), np.inf)  # last robot point, its distance
    path_cover: "_PathCover | None" = None  # the last path asked about (_stretch_clear)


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
        clear = np.zeros((g.height + 2, g.width + 2), dtype=bool)  # the ring: outside the map, never clear
        clear[1:-1, 1:-1] = seen_free & (costmap.occupied_distance_m > costmap.keep_out_m - 1e-9)
        unclear_before = np.zeros((g.height + 3, g.width + 3), dtype=np.int64)  # [i, j]: in rows < i, cols < j
        unclear_before[1:, 1:] = np.cumsum(np.cumsum(~clear, axis=0), axis=1)
        found = _LOOKUPS[costmap] = _Lookups(
            seen_free.ravel(), costmap.occupied_distance_m.ravel(), clear.ravel(),
            np.array([g.origin_x_m, g.origin_y_m]), np.array([g.width, g.height], dtype=np.int64),
            np.array([1, g.width + 2], dtype=np.int64), g.width + 3, unclear_before, _Boxes(g, unclear_before))
    return found


_ROUNDING_M = 1e-9
"""How far a sample may lie from where its maths puts it (float rounding is a millionth of this)."""

_PIECE_M = 0.1
"""Longest piece of a stretch that one box vouches for: short pieces make tight boxes."""


class _Boxes:
    """Whether a map box meets a cell that fails the rule outright, from a summed-area table of such cells.

    Four reads answer for any box; off the map, the ring's cells are never clear.
    """

    def __init__(self, geometry: GridGeometry, unclear_before: np.ndarray) -> None:
        self._origin_x, self._origin_y = geometry.origin_x_m, geometry.origin_y_m
        self._cell = geometry.cell_size_m
        self._last_column, self._last_row = geometry.width + 1, geometry.height + 1  # the far side of the ring
        self._unclear_before = unclear_before  # [i, j]: cells not clear in ringed rows < i, columns < j

    def clear(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Every footprint centre in [x0, x1] x [y0, y1] (map metres) passes the rule outright."""
        cell = self._cell
        try:  # the ringed grid's columns and rows: the grid's own plus one
            c0 = math.floor((x0 - _ROUNDING_M - self._origin_x) / cell) + 1
            c1 = math.floor((x1 + _ROUNDING_M - self._origin_x) / cell) + 1
            r0 = math.floor((y0 - _ROUNDING_M - self._origin_y) / cell) + 1
            r1 = math.floor((y1 + _ROUNDING_M - self._origin_y) / cell) + 1
        except (ValueError, OverflowError):  # not finite: the rule itself says what it makes of it
            return False
        # Clamped onto the ringed grid (a box beyond it keeps a ring cell); the table's far corner is one on.
        last_c, last_r = self._last_column, self._last_row
        c0 = 0 if c0 < 0 else last_c if c0 > last_c else c0
        r0 = 0 if r0 < 0 else last_r if r0 > last_r else r0
        c1 = 1 if c1 < 0 else last_c + 1 if c1 > last_c else c1 + 1
        r1 = 1 if r1 < 0 else last_r + 1 if r1 > last_r else r1 + 1
        u = self._unclear_before.item
        return bool(u(r1, c1) - u(r0, c1) - u(r1, c0) + u(r0, c0) == 0)


def _segment_clear(costmap: "Costmap", ax: float, ay: float, bx: float, by: float) -> bool:
    """Every point of the straight line from a to b passes the rule outright.

    Its bounding box first (open space); near an obstacle, one box per short piece (tight boxes).
    """
    boxes = _lookups(costmap).boxes
    if boxes.clear(min(ax, bx), min(ay, by), max(ax, bx), max(ay, by)):
        return True
    pieces = math.ceil(math.hypot(bx - ax, by - ay) / _PIECE_M)
    if pieces <= 1:
        return False
    x0, y0 = ax, ay
    for i in range(1, pieces + 1):
        x1, y1 = (ax + (bx - ax) * i / pieces, ay + (by - ay) * i / pieces) if i < pieces else (bx, by)
        if not boxes.clear(min(x0, x1), min(y0, y1), max(x0, x1), max(y0, y1)):
            return False
        x0, y0 = x1, y1
    return True


def _arc_clear(costmap: "Costmap", x: float, y: float, yaw: float, curvature: float, reach_m: float) -> bool:
    """Every point of the arc `free_along_motion` samples passes the rule outright.

    No point of a piece of arc lies farther from the piece's midpoint than half its length: a box that
    wide round the midpoint (widened by what rounding can move the samples where the curvature is
    slight), for the whole arc first, then for short pieces.
    """
    if abs(curvature) <= 1e-9:  # `free_along_motion` drives it straight
        return _segment_clear(costmap, x, y, x + reach_m * math.cos(yaw), y + reach_m * math.sin(yaw))
    boxes = _lookups(costmap).boxes
    rounding_m = 1e-6 + 1e-14 / abs(curvature)
    pieces = math.ceil(reach_m / _PIECE_M)
    return _arc_pieces_clear(boxes, x, y, yaw, curvature, reach_m, 1, rounding_m) or (
        pieces > 1 and _arc_pieces_clear(boxes, x, y, yaw, curvature, reach_m, pieces, rounding_m))


def _arc_pieces_clear(boxes: _Boxes, x: float, y: float, yaw: float, curvature: float, reach_m: float,
                      pieces: int, rounding_m: float) -> bool:
    """The arc cut into ``pieces`` equal pieces, each held by the box round its midpoint."""
    half = reach_m / pieces / 2.0
    reach = half + rounding_m
    sin_yaw, cos_yaw = math.sin(yaw), math.cos(yaw)
    for i in range(pieces):
        heading = yaw + curvature * (2 * i + 1) * half
        mx = x + (math.sin(heading) - sin_yaw) / curvature
        my = y - (math.cos(heading) - cos_yaw) / curvature
        if not boxes.clear(mx - reach, my - reach, mx + reach, my + reach):
            return False
    return True


@dataclass(frozen=True)
class _PathCover:
    """One path against one costmap: which of its short straight pieces pass the rule outright."""

    path: Polyline
    starts: list[float]  # arc length where each piece starts (the last entry: the path's end)
    unclear_before: np.ndarray  # [i]: how many of pieces 0 .. i - 1 meet a cell that is not clear


def _path_cover(costmap: "Costmap", path: Polyline) -> _PathCover:
    """The path cut at its vertices and every half cell, each piece's box read from the summed-area table."""
    g = costmap.geometry
    cuts = np.union1d(np.arange(0.0, path.length_m, g.cell_size_m / 2.0), np.append(path.s_start, path.length_m))
    ends = path.points_at(cuts)
    lo, hi = np.minimum(ends[:-1], ends[1:]), np.maximum(ends[:-1], ends[1:])
    origin = np.array([g.origin_x_m, g.origin_y_m])
    ring = np.array([g.width + 1, g.height + 1])
    c0, r0 = np.clip(np.floor((lo - _ROUNDING_M - origin) / g.cell_size_m) + 1, 0, ring).astype(np.int64).T
    c1, r1 = np.clip(np.floor((hi + _ROUNDING_M - origin) / g.cell_size_m) + 1, 0, ring).astype(np.int64).T
    u = _lookups(costmap).unclear_before
    unclear = (u[r1 + 1, c1 + 1] - u[r0, c1 + 1] - u[r1 + 1, c0] + u[r0, c0]) > 0
    unclear_before = np.zeros(len(unclear) + 1, dtype=np.int64)
    unclear_before[1:] = np.cumsum(unclear)
    return _PathCover(path, cuts.tolist(), unclear_before)


def _stretch_clear(costmap: "Costmap", path: Polyline, s_from_m: float, s_to_m: float) -> bool:
    """Every point of ``path`` between the two arc lengths passes the rule outright.

    Between two cuts (`_path_cover`) the path is straight, so the box of the cut points holds it; the
    cover is kept with the costmap for the path last asked about.
    """
    lookups = _lookups(costmap)
    cover = lookups.path_cover
    if cover is None or cover.path is not path:
        cover = lookups.path_cover = _path_cover(costmap, path)
    last = len(cover.starts) - 2  # the last piece
    if last < 0:
        return False
    first_piece = min(max(bisect_right(cover.starts, s_from_m) - 1, 0), last)
    last_piece = min(max(bisect_left(cover.starts, s_to_m) - 1, 0), last)
    u = cover.unclear_before
    return bool(u.item(last_piece + 1) - u.item(first_piece) == 0)


def _all_clear(costmap: "Costmap", pts: np.ndarray) -> bool:
    """Every footprint centre in ``pts`` passes the rule outright: in the map, its footprint seen free and
    beyond the keep-out distance of every occupied cell.

    The common case (nothing ahead), answered in a handful of numpy calls instead of the full rule's two
    dozen. False decides nothing: the samples then go through the full rule (`_footprint_ok`), which may
    still allow them (cells under the robot, a robot already nearer an obstacle than the clearance). The
    cells are the ones `GridGeometry.cell_of` gives (the same operations on both columns at once).
    """
    lookups = _lookups(costmap)
    cells = np.floor((pts - lookups.origin) / costmap.geometry.cell_size_m).astype(np.int64)  # (column, row)
    np.minimum(np.maximum(cells, -1, out=cells), lookups.ring, out=cells)  # a centre off the map: on the ring
    clear = lookups.clear[cells @ lookups.strides + lookups.first]
    return int(np.count_nonzero(clear)) == len(clear)  # what .all() says, without its Python-level wrapper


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


def _walk(costmap: "Costmap", s: np.ndarray, pts: np.ndarray, robot_xy: tuple[float, float], step: float
          ) -> FreeAhead:
    """The rule along footprint centres ``pts`` at arc lengths ``s``: the full rule only when one may fail."""
    if _all_clear(costmap, pts):
        return FreeAhead(float(s[-1] - s[0]))
    return _first_bad(s, pts, *_footprint_ok(costmap, pts, robot_xy), step)


def free_ahead(costmap: "Costmap", path: Polyline, s_from_m: float, robot_xy: tuple[float, float],
               horizon_m: float = HORIZON_M) -> FreeAhead:
    """Walk the path from arc length ``s_from_m`` in half-cell steps and apply the rule above."""
    step = costmap.geometry.cell_size_m / 2.0
    s_end = min(path.length_m, s_from_m + horizon_m)
    if s_end <= s_from_m:
        return FreeAhead(0.0)
    if _stretch_clear(costmap, path, s_from_m, s_end):  # what the samples below would all say
        return FreeAhead(float(s_end - s_from_m))
    s = np.concatenate((np.arange(s_from_m, s_end, step), (s_end,)))
    pts = path.points_at(s)
    return _walk(costmap, s, pts, robot_xy, step)


def free_along_motion(costmap: "Costmap", pose_xy_yaw: tuple[float, float, float], speed_mps: float,
                      yaw_rate_rps: float, horizon_s: float = MOTION_HORIZON_S,
                      min_reach_m: float = MIN_MOTION_REACH_M) -> FreeAhead:
    """The same rule along the arc the command itself would drive, not the path.

    A control law that cuts a corner leaves the path it was given; this checks where the wheels are
    actually going: the unicycle arc of (speed, yaw rate) for ``horizon_s``, at least ``min_reach_m``.
    """
    step = costmap.geometry.cell_size_m / 2.0
    reach = max(abs(speed_mps) * horizon_s, min_reach_m)
    x, y, yaw = pose_xy_yaw
    curvature = yaw_rate_rps / speed_mps if abs(speed_mps) > 1e-6 else 0.0
    if _arc_clear(costmap, x, y, yaw, curvature, reach):  # what the samples below would all say
        return FreeAhead(float(reach))
    s = np.concatenate((np.arange(0.0, reach, step), (reach,)))
    if abs(curvature) > 1e-9:
        heading = yaw + curvature * s
        xs = x + (np.sin(heading) - np.sin(yaw)) / curvature
        ys = y - (np.cos(heading) - np.cos(yaw)) / curvature
    else:
        xs, ys = x + s * np.cos(yaw), y + s * np.sin(yaw)
    pts = np.empty((len(s), 2))
    pts[:, 0], pts[:, 1] = xs, ys
    return _walk(costmap, s, pts, (x, y), step)


def free_along_segment(costmap: "Costmap", robot_xy: tuple[float, float], end_xy: tuple[float, float]
                       ) -> FreeAhead:
    """The same rule along the straight line from the robot to a point (a carrot)."""
    step = costmap.geometry.cell_size_m / 2.0
    ax, ay, bx, by = float(robot_xy[0]), float(robot_xy[1]), float(end_xy[0]), float(end_xy[1])
    length = float(np.hypot(bx - ax, by - ay))
    if _segment_clear(costmap, ax, ay, bx, by):
        return FreeAhead(length)  # what the samples below would all say
    a, b = np.asarray(robot_xy, dtype=float), np.asarray(end_xy, dtype=float)
    s = np.concatenate((np.arange(0.0, length, step), (length,)))
    pts = a + (b - a) * (s / max(length, 1e-12))[:, None]
    return _walk(costmap, s, pts, robot_xy, step)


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
