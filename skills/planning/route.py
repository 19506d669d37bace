"""Questions a skill asks about an adopted route: how far off it the robot is, how much is left.

Thin wrappers over the follower's `Polyline`, so the planner and the follower measure a path the
same way (one projection, one arc length).
"""

from __future__ import annotations

import numpy as np

from skills.control.path import Polyline


def sample_path(path_xy: np.ndarray, step_m: float) -> np.ndarray:
    """Points every ``step_m`` along a polyline, with its last vertex."""
    path_xy = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    if len(path_xy) < 2:
        return path_xy
    line = Polyline(path_xy)
    return np.vstack([line.points_at(np.arange(0.0, line.length_m, step_m)), line.end[None, :]])


def distance_to_path(xy: tuple[float, ...], path_xy: np.ndarray) -> float:
    """Shortest distance from a point (a pose's x, y) to the polyline."""
    return abs(Polyline(np.asarray(path_xy, dtype=float).reshape(-1, 2)).project(np.asarray(xy[:2])).cross_track_m)


def remaining_length_m(xy: tuple[float, ...], path_xy: np.ndarray) -> float:
    """Arc length from the path point nearest to ``xy`` to the path's end."""
    line = Polyline(np.asarray(path_xy, dtype=float).reshape(-1, 2))
    return line.length_m - line.project(np.asarray(xy[:2])).s_m
