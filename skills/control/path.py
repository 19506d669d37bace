"""Polyline geometry for path following: arc length, projection, circle intersection.

Every query works on all segments at once; a path is a few hundred points at most.
"""

from __future__ import annotations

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

    @property
    def end(self) -> np.ndarray:
        end: np.ndarray = self.points[-1]
        return end

    def point_at(self, s_m: float) -> np.ndarray:
        """Point at arc length ``s_m`` (clamped to the path)."""
        s = min(max(s_m, 0.0), self.length_m)
        k = int(np.clip(np.searchsorted(self.s_start, s, side="right") - 1, 0, len(self.seg_len) - 1))
        if self.seg_len[k] == 0.0:
            start: np.ndarray = self.starts[k].copy()
            return start
        point: np.ndarray = self.starts[k] + self.deltas[k] * ((s - self.s_start[k]) / self.seg_len[k])
        return point

    def points_at(self, s_m: np.ndarray) -> np.ndarray:
        """Points at many arc lengths at once (clamped to the path), (N, 2)."""
        s = np.clip(np.asarray(s_m, dtype=float), 0.0, self.length_m)
        knots = np.append(self.s_start, self.length_m)
        return np.stack([np.interp(s, knots, self.points[:, 0]), np.interp(s, knots, self.points[:, 1])], axis=1)

    def project(self, xy: np.ndarray, s_min_m: float = 0.0, s_max_m: float = np.inf,
                tie_m: float = 1e-3) -> Projection:
        """Nearest path point whose arc length lies in [s_min_m, s_max_m].

        Points within ``tie_m`` of the nearest distance count as equally near and the earliest
        wins, so a closed loop starts at its beginning, not at its end.
        """
        p = np.asarray(xy, dtype=float)
        if not np.all(np.isfinite(p)):
            raise PathError(f"cannot project a non-finite point {p.tolist()} onto the path")
        length_sq = np.maximum(self.seg_len**2, 1e-18)
        t = np.einsum("ij,ij->i", p - self.starts, self.deltas) / length_sq
        # Clamp each segment's foot point into the allowed arc-length window.
        t_lo = np.clip((s_min_m - self.s_start) / np.maximum(self.seg_len, 1e-18), 0.0, 1.0)
        t_hi = np.clip((s_max_m - self.s_start) / np.maximum(self.seg_len, 1e-18), 0.0, 1.0)
        usable = (self.s_start + self.seg_len >= s_min_m) & (self.s_start <= s_max_m)
        if not usable.any():
            usable[:] = True
            t_lo[:], t_hi[:] = 0.0, 1.0
        t = np.clip(t, t_lo, t_hi)
        feet = self.starts + t[:, None] * self.deltas
        dist = np.linalg.norm(feet - p, axis=1)
        dist[~usable] = np.inf
        k = int(np.flatnonzero(dist <= dist.min() + tie_m)[0])
        d = self.deltas[k]
        rel = p - feet[k]
        side = np.sign(d[0] * rel[1] - d[1] * rel[0]) if self.seg_len[k] > 0 else 1.0
        return Projection(float(self.s_start[k] + t[k] * self.seg_len[k]), feet[k], k,
                          float(side * dist[k]))

    def exit_point(self, centre_xy: np.ndarray, radius_m: float, s_from_m: float) -> tuple[float, np.ndarray] | None:
        """First point after ``s_from_m`` where the path leaves the circle, as (s, xy), or None.

        This is the thesis' carrot: of the two intersections of the look-ahead circle with the
        path, the later one, searched from the robot's current progress onward.
        """
        c = np.asarray(centre_xy, dtype=float)
        rel = self.starts - c
        a = np.maximum(self.seg_len**2, 1e-18)
        b = 2.0 * np.einsum("ij,ij->i", self.deltas, rel)
        cc = np.einsum("ij,ij->i", rel, rel) - radius_m**2
        disc = b * b - 4.0 * a * cc
        with np.errstate(invalid="ignore"):
            t_exit = (-b + np.sqrt(disc)) / (2.0 * a)
        s_exit = self.s_start + t_exit * self.seg_len
        valid = (disc >= 0.0) & (t_exit >= 0.0) & (t_exit <= 1.0) & (s_exit >= s_from_m) & (self.seg_len > 0)
        if not valid.any():
            return None
        k = int(np.flatnonzero(valid)[np.argmin(s_exit[valid])])
        return float(s_exit[k]), self.starts[k] + t_exit[k] * self.deltas[k]
