"""Carrot following: the thesis' law by default, regulated pure pursuit as an option.

Thesis law (section on control): the carrot is where the path leaves a 0.5 m circle around the
robot (the later of the two intersections). The heading error to it drives a yaw-rate reference
saturated at 30 deg/s (faster turns lose SLAM tracking); forward speed is at most 0.25 m/s and
falls with the heading error; a first-order filter over 1/3 s smooths both references so the
balancing robot does not pitch sharply.

Regulated pure pursuit (Nav2's RPP): look-ahead grows with speed, the command follows the
pure-pursuit arc to the carrot, speed drops on tight curvature and near the goal, and a large
heading error turns the robot on the spot first.

Both laws share two rules that keep the camera ahead of the wheels (docs/navigation.md):
- **turn in place**: when the heading error to the path (its direction ``turn_preview_m`` ahead of
  the robot) exceeds ``turn_in_place_rad`` the robot stops and turns on the spot until the error is
  below ``turn_resume_rad``, so it faces (and its camera sees) where it is about to drive instead of
  sweeping an arc into unseen space;
- **free-distance limit**: given how far along the path the footprint stays on cells seen free
  (:func:`skills.control.free_space.free_ahead`), forward speed is capped so the robot stops
  ``stop_margin_m`` short of the first cell that is not, within ``braking_time_s``; stopped there,
  it turns to look at that cell. The same rule is applied along the arc the command itself would
  drive (:func:`~skills.control.free_space.free_along_motion`): a law that cuts a corner towards an
  obstacle is slowed, and stopped and turned to the path's direction, before its footprint gets there.

Both stop with a zero command once the robot is within the goal tolerance of the path's end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.geometry import wrap_angle
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_RPS
from skills.control.free_space import FootprintCheck, FreeAhead
from skills.control.path import PathError, Polyline

LAWS = ("thesis", "rpp")


def _clip(value: float, low: float, high: float) -> float:
    """numpy's clip of one float (the same comparisons, without a numpy call per control step)."""
    value = value if value > low else low
    return value if value < high else high


class FollowerError(ValueError):
    """Follower parameters or inputs that cannot produce a command."""


@dataclass(frozen=True)
class FollowerParams:
    """Tuning of the carrot follower. Defaults are the thesis values."""

    law: str = "thesis"
    lookahead_m: float = 0.5
    max_speed_mps: float = MAX_SPEED_MPS
    max_yaw_rate_rps: float = MAX_YAW_RATE_RPS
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
    # Both laws: turn on the spot above this heading error, drive again below the resume angle.
    turn_in_place_rad: float = math.radians(40.0)
    turn_resume_rad: float = math.radians(15.0)
    turn_preview_m: float = 0.2  # the path's direction this far ahead of the robot's projection
    # Free-distance limit: speed <= (free distance - stop margin) / braking time.
    braking_time_s: float = 1.0
    stop_margin_m: float = 0.05
    # Stopped before unseen cells: turn to look at them while they are more than this off the heading.
    look_tolerance_rad: float = math.radians(10.0)
    # How far ahead of the last progress the nearest-point search may jump (m); keeps a loop or
    # a path that passes near itself from skipping ahead.
    progress_window_m: float = 1.0

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise FollowerError(f"law must be one of {LAWS}, got {self.law!r}")
        positive = ("lookahead_m", "max_speed_mps", "max_yaw_rate_rps", "heading_gain_per_s",
                    "heading_stop_rad", "goal_tolerance_m", "lookahead_time_s", "min_lookahead_m",
                    "max_lookahead_m", "regulated_min_radius_m", "progress_window_m", "turn_in_place_rad",
                    "braking_time_s", "look_tolerance_rad")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise FollowerError(f"{name} must be a positive finite number, got {value}")
        if self.smoothing_tau_s < 0:
            raise FollowerError(f"smoothing_tau_s must be >= 0, got {self.smoothing_tau_s}")
        if self.min_lookahead_m > self.max_lookahead_m:
            raise FollowerError("min_lookahead_m must not exceed max_lookahead_m")
        if not 0.0 <= self.turn_resume_rad <= self.turn_in_place_rad:
            raise FollowerError("turn_resume_rad must lie between 0 and turn_in_place_rad")
        if not (math.isfinite(self.stop_margin_m) and self.stop_margin_m >= 0):
            raise FollowerError(f"stop_margin_m must be >= 0, got {self.stop_margin_m}")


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
    # Why the speed is what it is: "" (the law), "turning in place", "looking", "limited by free space".
    mode: str = ""
    speed_limit_mps: float = math.inf
    free: FreeAhead | None = None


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
        self._turning = False

    def update(self, pose_xy_yaw: tuple[float, float, float], path_xy: np.ndarray,
               dt_s: float, check: FootprintCheck | None = None) -> Command:
        """Command for the robot at ``pose_xy_yaw`` (map frame) following ``path_xy`` (N, 2).

        ``check`` applies the free-space rule (:mod:`skills.control.free_space`) around this pose: along
        the path, to the carrot, and along the arc the command would drive. None drives without it.
        """
        x, y, yaw = float(pose_xy_yaw[0]), float(pose_xy_yaw[1]), float(pose_xy_yaw[2])
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw)):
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
        end_x, end_y = path.end_xy
        end_dx, end_dy = end_x - x, end_y - y
        to_end_m = math.sqrt(end_dx * end_dx + end_dy * end_dy)  # what np.linalg.norm works out, in floats
        near_end = remaining_m <= p.lookahead_m + p.goal_tolerance_m
        if self._done or (near_end and to_end_m <= p.goal_tolerance_m):
            self._done = True
            self._speed_mps = self._yaw_rate_rps = 0.0
            return Command(0.0, 0.0, (end_x, end_y), 0.0,
                           projection.cross_track_m, True)

        free = check.along_path(path, self._s_m) if check is not None else None
        lookahead_m = self._lookahead_m()
        carrot = self._carrot(path, here, to_end_m, lookahead_m, near_end)
        if check is not None:
            carrot = self._reachable_carrot(path, here, carrot, check)
        carrot_x, carrot_y = float(carrot[0]), float(carrot[1])
        heading_error = float(wrap_angle(math.atan2(carrot_y - y, carrot_x - x) - yaw))
        # The error to the path itself (its direction just ahead of the robot) decides turning in place:
        # at a corner the robot pivots on the corner, not where the carrot first swings round it.
        ahead_x, ahead_y = self._towards(path, self._s_m + p.turn_preview_m, x, y)
        path_error = float(wrap_angle(math.atan2(ahead_y, ahead_x) - yaw)) \
            if float(np.hypot(ahead_x, ahead_y)) > 0.02 else heading_error
        mode = ""
        if abs(path_error) > p.turn_in_place_rad or (self._turning and abs(path_error) > p.turn_resume_rad):
            self._turning = True
            mode = "turning in place"
            speed, yaw_rate = 0.0, self._turn_rate(path_error)
        else:
            self._turning = False
            if p.law == "thesis":
                speed, yaw_rate = self._thesis_law(heading_error)
            else:
                speed, yaw_rate = self._rpp_law(here, yaw, carrot, heading_error)
        speed = min(speed, self._approach_limit(to_end_m if near_end else remaining_m))
        limit = self._free_space_limit(free)
        if limit <= 0.0 and free is not None and free.blocked_xy is not None and not self._turning:
            look_error = float(wrap_angle(math.atan2(free.blocked_xy[1] - y, free.blocked_xy[0] - x) - yaw))
            if abs(look_error) > p.look_tolerance_rad:
                mode = "looking"
                yaw_rate = self._turn_rate(look_error)
        speed, yaw_rate = self._smooth(speed, yaw_rate, dt_s)
        if speed > limit:  # a hard cap after the filter: the filter must not carry the robot on
            speed = self._speed_mps = limit
            mode = mode or "limited by free space"
        if check is not None and speed > 0.0:
            arc_limit = self._free_space_limit(check.along_motion(speed, yaw_rate))
            if speed > arc_limit:
                # The law's arc cuts in towards an obstacle: follow the path's own direction instead
                # (the path is clear), on the spot if even that arc is not.
                tangent_x, tangent_y = self._towards(path, self._s_m + 0.15, x, y)
                along_path = self._turn_rate(float(wrap_angle(math.atan2(tangent_y, tangent_x) - yaw)))
                path_limit = self._free_space_limit(check.along_motion(speed, along_path))
                if path_limit > arc_limit:
                    yaw_rate, arc_limit = along_path, path_limit
                elif arc_limit == 0.0 and not self._turning:
                    yaw_rate = along_path
                speed = self._speed_mps = min(speed, arc_limit)
                self._yaw_rate_rps = yaw_rate
                mode = "limited by the footprint check"
        return Command(speed, yaw_rate, (carrot_x, carrot_y), remaining_m,
                       projection.cross_track_m, False, heading_error, mode, limit, free)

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

    @staticmethod
    def _towards(path: Polyline, s_m: float, x: float, y: float) -> tuple[float, float]:
        """The vector from (x, y) to the path's point at ``s_m``: what numpy's point - here gives."""
        px, py = path.xy_at(s_m)
        return px - x, py - y

    def _carrot(self, path: Polyline, here: np.ndarray, to_end_m: float, lookahead_m: float,
                near_end: bool) -> np.ndarray:
        """Where the path leaves the look-ahead circle; ``to_end_m``: the robot's distance to the path's end."""
        if near_end and to_end_m <= lookahead_m:
            return path.end.copy()
        found = path.exit_point(here, lookahead_m, self._s_m)
        if found is not None:
            return found[1]
        # Further than the look-ahead from the path: aim a look-ahead beyond the nearest point.
        return path.point_at(self._s_m + lookahead_m)

    def _reachable_carrot(self, path: Polyline, here: np.ndarray, carrot: np.ndarray,
                          check: FootprintCheck) -> np.ndarray:
        """The carrot, pulled back along the path until the straight line to it keeps the footprint clear.

        A carrot round a corner would have the robot cut it towards the obstacle it rounds; the nearer
        carrot takes it to the corner first, where it turns on the spot.
        """
        def clear(point: np.ndarray) -> bool:
            ahead = check.to_point(point)
            return ahead.blocked_xy is None or ahead.reason == "not seen free"  # unseen: the limit handles it

        if clear(carrot):
            return carrot
        s_carrot = path.project(carrot, self._s_m, self._s_m + self.params.progress_window_m + 1.0).s_m
        for s_m in np.arange(s_carrot - 0.05, self._s_m, -0.05):
            point = path.point_at(float(s_m))
            if clear(point):
                return point
        return path.point_at(self._s_m + 0.05)

    def _turn_rate(self, heading_error: float) -> float:
        p = self.params
        return _clip(p.heading_gain_per_s * heading_error, -p.max_yaw_rate_rps, p.max_yaw_rate_rps)

    def _free_space_limit(self, free: FreeAhead | None) -> float:
        """Highest forward speed that still stops before the first cell not seen free."""
        if free is None or free.blocked_xy is None:
            return math.inf
        p = self.params
        room_m = free.distance_m - p.stop_margin_m
        return max(0.0, room_m / p.braking_time_s) if room_m > 0.005 else 0.0

    def _thesis_law(self, heading_error: float) -> tuple[float, float]:
        p = self.params
        yaw_rate = _clip(p.heading_gain_per_s * heading_error, -p.max_yaw_rate_rps, p.max_yaw_rate_rps)
        if abs(heading_error) >= p.heading_stop_rad:
            return 0.0, yaw_rate
        scale = max(0.0, math.cos(heading_error * (math.pi / 2.0) / p.heading_stop_rad))
        return p.max_speed_mps * scale, yaw_rate

    def _rpp_law(self, here: np.ndarray, yaw: float, carrot: np.ndarray,
                 heading_error: float) -> tuple[float, float]:
        p = self.params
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
