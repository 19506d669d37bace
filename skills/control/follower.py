"""Carrot following: the thesis' law by default, regulated pure pursuit as an option.

Thesis law (section on control): the carrot is where the path leaves a 0.5 m circle around the
robot (the later of the two intersections). The heading error to it drives a yaw-rate reference
saturated at 30 deg/s (faster turns lose SLAM tracking); forward speed is at most 0.25 m/s and
falls with the heading error; a first-order filter over 1/3 s smooths both references so the
balancing robot does not pitch sharply.

Regulated pure pursuit (Nav2's RPP): look-ahead grows with speed, the command follows the
pure-pursuit arc to the carrot, speed drops on tight curvature and near the goal, and a large
heading error turns the robot on the spot first.

Both stop with a zero command once the robot is within the goal tolerance of the path's end.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from bus.geometry import wrap_angle
from skills.control.path import PathError, Polyline

LAWS = ("thesis", "rpp")


class FollowerError(ValueError):
    """Follower parameters or inputs that cannot produce a command."""


@dataclass(frozen=True)
class FollowerParams:
    """Tuning of the carrot follower. Defaults are the thesis values."""

    law: str = "thesis"
    lookahead_m: float = 0.5
    max_speed_mps: float = 0.25
    max_yaw_rate_rps: float = math.radians(30.0)
    # Thesis law: yaw rate = gain x heading error. 2 v_max / L makes it match the pure-pursuit
    # arc at full speed for small errors.
    heading_gain_per_s: float = 1.0
    # Thesis law: speed = v_max x cos(heading error), zero beyond this error (turn on the spot).
    heading_stop_rad: float = math.radians(90.0)
    smoothing_tau_s: float = 1.0 / 3.0
    goal_tolerance_m: float = 0.05
    # Both laws: speed falls linearly inside this distance of the goal, to no less than
    # min_approach_speed_mps, so the final stop does not overshoot.
    approach_distance_m: float = 0.3
    min_approach_speed_mps: float = 0.03
    # RPP only.
    lookahead_time_s: float = 1.2
    min_lookahead_m: float = 0.25
    max_lookahead_m: float = 0.6
    regulated_min_radius_m: float = 0.9
    min_regulated_speed_mps: float = 0.05
    rotate_to_heading_rad: float = math.radians(60.0)
    # How far ahead of the last progress the nearest-point search may jump (m); keeps a loop or
    # a path that passes near itself from skipping ahead.
    progress_window_m: float = 1.0

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise FollowerError(f"law must be one of {LAWS}, got {self.law!r}")
        positive = ("lookahead_m", "max_speed_mps", "max_yaw_rate_rps", "heading_gain_per_s",
                    "heading_stop_rad", "goal_tolerance_m", "lookahead_time_s", "min_lookahead_m",
                    "max_lookahead_m", "regulated_min_radius_m", "progress_window_m")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise FollowerError(f"{name} must be a positive finite number, got {value}")
        if self.smoothing_tau_s < 0:
            raise FollowerError(f"smoothing_tau_s must be >= 0, got {self.smoothing_tau_s}")
        if self.min_lookahead_m > self.max_lookahead_m:
            raise FollowerError("min_lookahead_m must not exceed max_lookahead_m")


@dataclass(frozen=True)
class Command:
    """One control step's output plus the progress a skill reports."""

    speed_mps: float
    yaw_rate_rps: float
    carrot_xy: tuple[float, float]
    distance_remaining_m: float
    cross_track_m: float  # signed, positive when the robot is left of the path
    done: bool
    heading_error_rad: float = 0.0


class CarrotFollower:
    """Stateful follower: remembers progress along the path and the smoothed references."""

    def __init__(self, params: FollowerParams | None = None) -> None:
        self.params = params or FollowerParams()
        self.reset()

    def reset(self) -> None:
        """Forget the path, the progress and the filter state (next command starts from zero)."""
        self._path: Polyline | None = None
        self._path_key: bytes | None = None
        self._s_m = 0.0
        self._speed_mps = 0.0
        self._yaw_rate_rps = 0.0
        self._done = False
        self._fresh = True

    def update(self, pose_xy_yaw: tuple[float, float, float], path_xy: np.ndarray,
               dt_s: float) -> Command:
        """Command for the robot at ``pose_xy_yaw`` (map frame) following ``path_xy`` (N, 2)."""
        x, y, yaw = (float(v) for v in pose_xy_yaw)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise FollowerError(f"pose must be finite, got {pose_xy_yaw}")
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise FollowerError(f"dt_s must be positive, got {dt_s}")
        path = self._adopt(path_xy)
        p = self.params
        here = np.array([x, y])

        if self._fresh:  # first look at this path: the robot may be anywhere along it
            projection = path.project(here)
            self._fresh = False
        else:
            projection = path.project(here, self._s_m, self._s_m + p.progress_window_m)
        self._s_m = max(self._s_m, projection.s_m)
        remaining_m = max(path.length_m - self._s_m, 0.0)
        to_end_m = float(np.linalg.norm(path.end - here))
        near_end = remaining_m <= p.lookahead_m + p.goal_tolerance_m
        if self._done or (near_end and to_end_m <= p.goal_tolerance_m):
            self._done = True
            self._speed_mps = self._yaw_rate_rps = 0.0
            return Command(0.0, 0.0, (float(path.end[0]), float(path.end[1])), 0.0,
                           projection.cross_track_m, True)

        lookahead_m = self._lookahead_m()
        carrot = self._carrot(path, here, lookahead_m, near_end)
        heading_error = float(wrap_angle(math.atan2(carrot[1] - y, carrot[0] - x) - yaw))
        if p.law == "thesis":
            speed, yaw_rate = self._thesis_law(heading_error)
        else:
            speed, yaw_rate = self._rpp_law(here, yaw, carrot, heading_error)
        speed = min(speed, self._approach_limit(to_end_m if near_end else remaining_m))
        speed, yaw_rate = self._smooth(speed, yaw_rate, dt_s)
        return Command(speed, yaw_rate, (float(carrot[0]), float(carrot[1])), remaining_m,
                       projection.cross_track_m, False, heading_error)

    # --- internals -----------------------------------------------------------------------

    def _adopt(self, path_xy: np.ndarray) -> Polyline:
        """Use the given path; a different path than last time restarts progress (not filters)."""
        arr = np.ascontiguousarray(path_xy, dtype=float)
        key = arr.tobytes() + bytes(str(arr.shape), "ascii")
        if key != self._path_key:
            try:
                self._path = Polyline(arr)
            except PathError as exc:
                raise FollowerError(str(exc)) from exc
            self._path_key = key
            self._s_m = 0.0
            self._done = False
            self._fresh = True
        assert self._path is not None
        return self._path

    def _lookahead_m(self) -> float:
        p = self.params
        if p.law == "rpp":
            return float(np.clip(abs(self._speed_mps) * p.lookahead_time_s,
                                 p.min_lookahead_m, p.max_lookahead_m))
        return p.lookahead_m

    def _carrot(self, path: Polyline, here: np.ndarray, lookahead_m: float,
                near_end: bool) -> np.ndarray:
        if near_end and np.linalg.norm(path.end - here) <= lookahead_m:
            return path.end.copy()
        found = path.exit_point(here, lookahead_m, self._s_m)
        if found is not None:
            return found[1]
        # Further than the look-ahead from the path: aim a look-ahead beyond the nearest point.
        return path.point_at(self._s_m + lookahead_m)

    def _thesis_law(self, heading_error: float) -> tuple[float, float]:
        p = self.params
        yaw_rate = float(np.clip(p.heading_gain_per_s * heading_error,
                                 -p.max_yaw_rate_rps, p.max_yaw_rate_rps))
        if abs(heading_error) >= p.heading_stop_rad:
            return 0.0, yaw_rate
        scale = max(0.0, math.cos(heading_error * (math.pi / 2.0) / p.heading_stop_rad))
        return p.max_speed_mps * scale, yaw_rate

    def _rpp_law(self, here: np.ndarray, yaw: float, carrot: np.ndarray,
                 heading_error: float) -> tuple[float, float]:
        p = self.params
        if abs(heading_error) > p.rotate_to_heading_rad:
            return 0.0, math.copysign(p.max_yaw_rate_rps, heading_error)
        rel = carrot - here
        dist_sq = float(rel @ rel)
        if dist_sq < 1e-12:
            return 0.0, 0.0
        lateral = -math.sin(yaw) * rel[0] + math.cos(yaw) * rel[1]
        curvature = 2.0 * lateral / dist_sq
        speed = p.max_speed_mps
        radius = 1.0 / abs(curvature) if curvature != 0.0 else math.inf
        if radius < p.regulated_min_radius_m:
            speed = max(speed * radius / p.regulated_min_radius_m, p.min_regulated_speed_mps)
        if abs(speed * curvature) > p.max_yaw_rate_rps:
            speed = p.max_yaw_rate_rps / abs(curvature)  # keep the arc, slow down to turn
        return speed, speed * curvature

    def _approach_limit(self, distance_m: float) -> float:
        p = self.params
        if distance_m >= p.approach_distance_m:
            return p.max_speed_mps
        return max(p.max_speed_mps * distance_m / p.approach_distance_m, p.min_approach_speed_mps)

    def _smooth(self, speed: float, yaw_rate: float, dt_s: float) -> tuple[float, float]:
        tau = self.params.smoothing_tau_s
        alpha = 1.0 if tau == 0 else 1.0 - math.exp(-dt_s / tau)
        self._speed_mps += alpha * (speed - self._speed_mps)
        self._yaw_rate_rps += alpha * (yaw_rate - self._yaw_rate_rps)
        return self._speed_mps, self._yaw_rate_rps
