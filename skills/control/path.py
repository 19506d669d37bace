"""Polyline geometry for path following: arc length, projection, circle intersection.

A path is a few hundred points at most. A query looks only at the segments it can concern (those an
arc-length window meets, those after the follower's progress): all at once with numpy, or, when they
are a few, one at a time in floats - the same IEEE operations in the same order, so the same answers,
without a dozen numpy calls on two-element arrays. What a query needs of the path alone (segment ends,
squared lengths) is worked out once, when the path is built.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from dataclasses import dataclass

import numpy as np


class PathError(ValueError):
    """A path that cannot be followed (too few points, NaN coordinates, wrong shape)."""


@dataclass(frozen=True)
class Projection:
    """Nearest point of the path to a query point, within the searched arc-length window."""

    s_m: float  # arc length of the nearest point from the path start
    point_xy: np.ndarray
    segment: int
    cross_track_m: float  # signed: positive when the query point is left of the path


PROJECTION_TIE_M = 1e-3
"""`Polyline.project`'s default tie: points this much farther than the nearest count as equally near."""

_FEW_SEGMENTS = 12
"""Windows of at most this many segments are projected in floats, longer ones with numpy."""


def _clip01(x: float) -> float:
    """numpy's clip(x, 0, 1) of one float (max first, then min; the same comparisons)."""
    x = x if x > 0.0 else 0.0
    return x if x < 1.0 else 1.0


class Polyline:
    """A path as map-frame points with cumulative arc length; zero-length legs are dropped."""

    def __init__(self, points_xy: np.ndarray) -> None:
        pts = np.asarray(points_xy, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 1:
            raise PathError(f"path must be an (N, 2) array of map points, got shape {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise PathError("path contains NaN or infinite coordinates")
        keep = np.ones(len(pts), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9
        pts = pts[keep]
        if len(pts) == 1:
            pts = np.vstack([pts, pts])  # a single point: a zero-length path at the goal
        self.points = pts
        self.starts = pts[:-1]
        self.deltas = np.diff(pts, axis=0)
        self.seg_len = np.linalg.norm(self.deltas, axis=1)
        self.s_start = np.concatenate([[0.0], np.cumsum(self.seg_len)])[:-1]
        self.length_m = float(self.seg_len.sum())
        self.end_xy: tuple[float, float] = (float(pts[-1, 0]), float(pts[-1, 1]))
        # Per segment, fixed with the path: the divisors the queries use and where each segment ends.
        # Arc length only grows along the path, so the segments meeting a window are a contiguous run.
        self._s_end = self.s_start + self.seg_len
        self._len_sq = np.maximum(self.seg_len**2, 1e-18)
        self._len_div = np.maximum(self.seg_len, 1e-18)
        self._knots = np.append(self.s_start, self.length_m)
        self._s_start_list: list[float] = self.s_start.tolist()
        self._s_end_list: list[float] = self._s_end.tolist()
        # The same per segment as Python floats, for windows of a few segments (the follower's
        # progress window): there a loop of float operations beats a dozen numpy calls on tiny arrays,
        # and gives the same numbers (the same IEEE operations in the same order).
        self._segments: list[tuple[float, float, float, float, float, float, float, float]] = list(zip(
            self.starts[:, 0].tolist(), self.starts[:, 1].tolist(), self.deltas[:, 0].tolist(),
            self.deltas[:, 1].tolist(), self.seg_len.tolist(), self._len_sq.tolist(), self._len_div.tolist(),
            self._s_start_list, strict=True))

    @property
    def end(self) -> np.ndarray:
        end: np.ndarray = self.points[-1]
        return end

    def point_at(self, s_m: float) -> np.ndarray:
        """Point at arc length ``s_m`` (clamped to the path)."""
        return np.array(self.xy_at(s_m))

    def xy_at(self, s_m: float) -> tuple[float, float]:
        """`point_at` as two floats: the follower asks several times a tick and does float maths with it.

        The same IEEE operations as a numpy start + delta * t, one coordinate at a time.
        """
        s = min(max(s_m, 0.0), self.length_m)
        k = min(max(bisect_right(self._s_start_list, s) - 1, 0), len(self._s_start_list) - 1)
        sx, sy, dx, dy, seg_len, _, _, s0 = self._segments[k]
        if seg_len == 0.0:
            return sx, sy
        t = (s - s0) / seg_len
        return sx + dx * t, sy + dy * t

    def points_at(self, s_m: np.ndarray) -> np.ndarray:
        """Points at many arc lengths at once (clamped to the path), (N, 2)."""
        s = np.asarray(s_m, dtype=float).clip(0.0, self.length_m)
        out = np.empty((len(s), 2))
        out[:, 0] = np.interp(s, self._knots, self.points[:, 0])
        out[:, 1] = np.interp(s, self._knots, self.points[:, 1])
        return out

    def project(self, xy: np.ndarray, s_min_m: float = 0.0, s_max_m: float = np.inf,
                tie_m: float = PROJECTION_TIE_M) -> Projection:
        """Nearest path point whose arc length lies in [s_min_m, s_max_m].

        Points within ``tie_m`` of the nearest distance count as equally near and the earliest
        wins, so a closed loop starts at its beginning, not at its end.
        """
        p = np.asarray(xy, dtype=float)
        # A point is two floats: math's check is the same answer without a numpy reduction per tick.
        finite = math.isfinite(p[0]) and math.isfinite(p[1]) if p.shape == (2,) else bool(np.all(np.isfinite(p)))
        if not finite:
            raise PathError(f"cannot project a non-finite point {p.tolist()} onto the path")
        # The usable segments: those whose arc-length span meets the window; none: every segment, whole.
        lo = bisect_left(self._s_end_list, s_min_m)
        hi = bisect_right(self._s_start_list, s_max_m)
        if lo >= hi:
            lo, hi, s_min_m, s_max_m = 0, len(self._segments), -np.inf, np.inf
        if hi - lo <= _FEW_SEGMENTS:
            return self._project_few(float(p[0]), float(p[1]), lo, hi, s_min_m, s_max_m, tie_m)
        starts, deltas, s_start = self.starts[lo:hi], self.deltas[lo:hi], self.s_start[lo:hi]
        t = np.einsum("ij,ij->i", p - starts, deltas) / self._len_sq[lo:hi]
        # Clamp each segment's foot point into the allowed arc-length window.
        t = t.clip(((s_min_m - s_start) / self._len_div[lo:hi]).clip(0.0, 1.0),
                   ((s_max_m - s_start) / self._len_div[lo:hi]).clip(0.0, 1.0))
        feet = starts + t[:, None] * deltas
        dist = np.linalg.norm(feet - p, axis=1)
        i = int((dist <= np.minimum.reduce(dist) + tie_m).argmax())  # the first of the nearest
        k = lo + i
        dx, dy = float(deltas[i, 0]), float(deltas[i, 1])
        foot = feet[i]
        rx, ry = float(p[0] - foot[0]), float(p[1] - foot[1])
        cross = dx * ry - dy * rx
        side = (1.0 if cross > 0 else -1.0 if cross < 0 else 0.0) if self.seg_len[k] > 0 else 1.0
        return Projection(float(s_start[i] + t[i] * self.seg_len[k]), foot, k, float(side * dist[i]))

    def _project_few(self, px: float, py: float, lo: int, hi: int, s_min_m: float, s_max_m: float,
                     tie_m: float) -> Projection:
        """`project` over segments lo..hi-1, one at a time in floats (the same operations)."""
        found: list[tuple[float, float, float, float]] = []  # (distance, foot x, foot y, t) per segment
        for sx, sy, dx, dy, _, len_sq, len_div, s0 in self._segments[lo:hi]:
            t = ((px - sx) * dx + (py - sy) * dy) / len_sq
            t_lo, t_hi = _clip01((s_min_m - s0) / len_div), _clip01((s_max_m - s0) / len_div)
            t = t if t > t_lo else t_lo
            t = t if t < t_hi else t_hi
            fx, fy = sx + t * dx, sy + t * dy
            ex, ey = fx - px, fy - py
            found.append((math.sqrt(ex * ex + ey * ey), fx, fy, t))
        nearest = min(d for d, _, _, _ in found) + tie_m
        i = next(i for i, f in enumerate(found) if f[0] <= nearest)  # the first of the nearest
        dist, fx, fy, t = found[i]
        k = lo + i
        _, _, dx, dy, seg_len, _, _, s0 = self._segments[k]
        rx, ry = px - fx, py - fy
        cross = dx * ry - dy * rx
        side = (1.0 if cross > 0 else -1.0 if cross < 0 else 0.0) if seg_len > 0 else 1.0
        return Projection(s0 + t * seg_len, np.array([fx, fy]), k, side * dist)

    def distance_near(self, px: float, py: float, segment: int) -> float:
        """Distance from (px, py) to the nearest of segments ``segment`` - 1 .. ``segment`` + 1 (in floats).

        An upper bound on the distance to the whole path, to float rounding: enough to tell a point that
        is surely near the path without projecting onto every segment.
        """
        nearest = math.inf
        for sx, sy, dx, dy, _, len_sq, _, _ in self._segments[max(segment - 1, 0):segment + 2]:
            t = _clip01(((px - sx) * dx + (py - sy) * dy) / len_sq)
            ex, ey = sx + t * dx - px, sy + t * dy - py
            nearest = min(nearest, math.sqrt(ex * ex + ey * ey))
        return nearest

    def exit_point(self, centre_xy: np.ndarray, radius_m: float, s_from_m: float) -> tuple[float, np.ndarray] | None:
        """First point after ``s_from_m`` where the path leaves the circle, as (s, xy), or None.

        This is the thesis' carrot: of the two intersections of the look-ahead circle with the
        path, the later one, searched from the robot's current progress onward.
        """
        c = np.asarray(centre_xy, dtype=float)
        # A segment ending before s_from_m has no exit after it (an exit lies on its segment), and the
        # exits of later segments lie no earlier: the first segment with one has the first. The next
        # few segments are tried one at a time in floats, the rest (if need be) all at once.
        lo = bisect_left(self._s_end_list, s_from_m)
        cx, cy = float(c[0]), float(c[1])
        r_sq = radius_m**2
        few = min(lo + _FEW_SEGMENTS, len(self._segments))
        for k in range(lo, few):
            sx, sy, dx, dy, seg_len, len_sq, _, s0 = self._segments[k]
            rx, ry = sx - cx, sy - cy
            b = 2.0 * (dx * rx + dy * ry)
            disc = b * b - 4.0 * len_sq * ((rx * rx + ry * ry) - r_sq)
            if not disc >= 0.0:
                continue
            t_exit = (-b + math.sqrt(disc)) / (2.0 * len_sq)
            s_exit = s0 + t_exit * seg_len
            if t_exit >= 0.0 and t_exit <= 1.0 and s_exit >= s_from_m and seg_len > 0:
                return s_exit, np.array([sx + t_exit * dx, sy + t_exit * dy])
        lo = few
        starts, deltas, seg_len_a = self.starts[lo:], self.deltas[lo:], self.seg_len[lo:]
        rel = starts - c
        a = self._len_sq[lo:]
        b_a = 2.0 * np.einsum("ij,ij->i", deltas, rel)
        cc = np.einsum("ij,ij->i", rel, rel) - r_sq
        disc_a = b_a * b_a - 4.0 * a * cc
        with np.errstate(invalid="ignore"):
            t_a = (-b_a + np.sqrt(disc_a)) / (2.0 * a)
        s_a = self.s_start[lo:] + t_a * seg_len_a
        valid = (disc_a >= 0.0) & (t_a >= 0.0) & (t_a <= 1.0) & (s_a >= s_from_m) & (seg_len_a > 0)
        if not valid.any():
            return None
        k = int(np.flatnonzero(valid)[np.argmin(s_a[valid])])
        return float(s_a[k]), starts[k] + t_a[k] * deltas[k]
