"""What the robot remembers of its own motion: the trail it drove and a dead-reckoned pose.

The trail is the ground the footprint has just covered - known free because the robot stood on it -
which is the one place the robot may go while it cannot see (retracing it in reverse, slowly, for a
bounded distance: docs/navigation.md). While SLAM tracks, the pose is SLAM's; while it does not, and
only when the motor board reports measured motion, the pose is the last tracked one plus the
integrated wheel odometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.geometry import wrap_angle

MAX_ODOMETRY_STEP_S = 0.2  # a gap in the motor board's reports is not integrated as motion


@dataclass(frozen=True)
class Odometry:
    """Measured forward speed and yaw rate from the motor board, with their stamp."""

    speed_mps: float
    yaw_rate_rps: float
    stamp_ns: int


class MotionMemory:
    """Trail of driven map points (newest last) and the best pose estimate for retracing it."""

    def __init__(self, trail_length_m: float = 3.0, spacing_m: float = 0.05,
                 odometry_timeout_s: float = 0.5) -> None:
        self.trail_length_m = trail_length_m
        self.spacing_m = spacing_m
        self.odometry_timeout_ns = int(odometry_timeout_s * 1e9)
        self._trail: list[tuple[float, float]] = []
        self._legs = np.zeros(0)  # the lengths of the trail's legs, kept in step with it (never rebuilt)
        self.pose: tuple[float, float, float] | None = None
        self.source = ""  # "slam", "odometry" or "" (no pose to trust)
        self.odometry_distance_m = 0.0  # driven on odometry alone since tracking was last good
        self._last_ns: int | None = None

    def observe(self, now_ns: int, slam_pose: tuple[float, float, float] | None, tracked: bool,
                odometry: Odometry | None) -> None:
        """Update from one tick's inputs (``tracked``: tracking good and the pose fresh)."""
        dt_s = 0.0 if self._last_ns is None else (now_ns - self._last_ns) / 1e9
        self._last_ns = now_ns
        if tracked and slam_pose is not None:
            self.pose = (float(slam_pose[0]), float(slam_pose[1]), float(slam_pose[2]))
            self.source = "slam"
            self.odometry_distance_m = 0.0
            self._add(self.pose[0], self.pose[1])
            return
        fresh = odometry is not None and 0 <= now_ns - odometry.stamp_ns <= self.odometry_timeout_ns
        if self.pose is None or not fresh:
            self.source = ""
            return
        assert odometry is not None
        step_s = min(max(dt_s, 0.0), MAX_ODOMETRY_STEP_S)
        x, y, yaw = self.pose
        mid = yaw + 0.5 * odometry.yaw_rate_rps * step_s
        ds = odometry.speed_mps * step_s
        self.pose = (x + ds * math.cos(mid), y + ds * math.sin(mid),
                     float(wrap_angle(yaw + odometry.yaw_rate_rps * step_s)))
        self.source = "odometry"
        self.odometry_distance_m += abs(ds)
        self._add(self.pose[0], self.pose[1])

    def _add(self, x: float, y: float) -> None:
        trail = self._trail
        if trail:
            near = self._first_near(x, y)
            if near is not None and near < len(trail) - 1:
                keep = near + 1
                del trail[keep:]  # back over ground already on the trail: it is retraced
                self._legs = self._legs[:keep - 1]
                return
            if near is not None:  # the newest point itself is near: nothing new
                return
            last_x, last_y = trail[-1]
            # One leg's np.hypot, the same number the whole trail's vectorised np.hypot gives it.
            self._legs = np.append(self._legs, np.hypot(x - last_x, y - last_y))
        trail.append((x, y))
        while len(trail) > 2 and self._legs.sum() > self.trail_length_m:
            trail.pop(0)
            self._legs = self._legs[1:]

    def _first_near(self, x: float, y: float) -> int | None:
        """Index of the first trail point nearer than the spacing to (x, y) (np.hypot's distance), or None.

        Squared distances in floats settle all but the points at the spacing itself, to within a
        millionth; those few are measured with np.hypot, as a whole-trail numpy pass would.
        """
        spacing = self.spacing_m
        inside_sq, outside_sq = (spacing * (1.0 - 1e-6)) ** 2, (spacing * (1.0 + 1e-6)) ** 2
        for i, (px, py) in enumerate(self._trail):
            dx, dy = px - x, py - y
            d_sq = dx * dx + dy * dy
            if d_sq < inside_sq or (d_sq <= outside_sq and np.hypot(dx, dy) < spacing):
                return i
        return None

    def trail_xy(self) -> np.ndarray:
        """(N, 2) map points of the trail, oldest first."""
        return np.asarray(self._trail, dtype=float).reshape(-1, 2)

    def retrace_path(self, distance_m: float) -> np.ndarray:
        """The trail backwards from the robot for at most ``distance_m`` (newest point first)."""
        pts = self.trail_xy()[::-1]
        if self.pose is not None:
            pts = np.vstack([[self.pose[0], self.pose[1]], pts])
        if len(pts) < 2:
            return pts
        seg = np.hypot(*np.diff(pts, axis=0).T)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        keep = s <= distance_m + 1e-9
        out = pts[keep]
        if not keep.all() and s[keep][-1] < distance_m:
            k = int(np.count_nonzero(keep))
            t = (distance_m - s[k - 1]) / max(seg[k - 1], 1e-12)
            out = np.vstack([out, pts[k - 1] + t * (pts[k] - pts[k - 1])])
        return out


__all__ = ["MotionMemory", "Odometry"]
