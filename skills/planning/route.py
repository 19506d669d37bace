"""Questions a skill asks about an adopted route: how far off it the robot is, how much is left.

Thin wrappers over the follower's `Polyline`, so the planner and the follower measure a path the
same way (one projection, one arc length).
"""

from __future__ import annotations

import numpy as np

from skills.control.path import PROJECTION_TIE_M, Polyline


def sample_path(path_xy: np.ndarray, step_m: float) -> np.ndarray:
    """Points every ``step_m`` along a polyline, with its last vertex."""
    path_xy = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    if len(path_xy) < 2:
        return path_xy
    line = Polyline(path_xy)
    return np.vstack([line.points_at(np.arange(0.0, line.length_m, step_m)), line.end[None, :]])


def as_polyline(path: np.ndarray | Polyline) -> Polyline:
    """``path`` as a Polyline (a skill asking every tick keeps the Polyline of its adopted path)."""
    return path if isinstance(path, Polyline) else Polyline(np.asarray(path, dtype=float).reshape(-1, 2))


def distance_to_path(xy: tuple[float, ...], path: np.ndarray | Polyline) -> float:
    """Shortest distance from a point (a pose's x, y) to the polyline."""
    return abs(as_polyline(path).project(np.asarray(xy[:2])).cross_track_m)


class StrayCheck:
    """Whether a point is farther than a limit from one path, as `distance_to_path` decides it.

    Asked every tick by replan, while the robot is nearly always close to the path: the segments
    around the one found nearest last time bound the distance, and only when that bound does not
    settle it is the point projected onto the whole path (the same answer, without a numpy
    projection per tick).
    """

    def __init__(self, line: Polyline) -> None:
        self.line = line
        self._segment: int | None = None  # nearest segment of the last whole projection

    def beyond(self, xy: tuple[float, ...], limit_m: float) -> bool:
        """``distance_to_path(xy, line) > limit_m``."""
        if self._segment is not None:
            # The projection reports a segment within PROJECTION_TIE_M of the nearest one, so its
            # distance is at most the bound plus the tie (1e-9: float rounding of the bound).
            bound_m = self.line.distance_near(float(xy[0]), float(xy[1]), self._segment)
            if bound_m + PROJECTION_TIE_M + 1e-9 <= limit_m:
                return False
        projection = self.line.project(np.asarray(xy[:2]))
        self._segment = projection.segment
        return abs(projection.cross_track_m) > limit_m


def remaining_length_m(xy: tuple[float, ...], path: np.ndarray | Polyline) -> float:
    """Arc length from the path point nearest to ``xy`` to the path's end."""
    line = as_polyline(path)
    return line.length_m - line.project(np.asarray(xy[:2])).s_m
