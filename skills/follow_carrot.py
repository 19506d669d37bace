"""follow_carrot: drive along the blackboard path with the carrot law, looking before it drives."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from skills import keys
from skills.base import Skill
from skills.control import LAWS, CarrotFollower, FollowerParams
from skills.control.free_space import FootprintCheck
from skills.control.stall import StallDetector, StallParams
from skills.params import COSTMAP_PARAMS, MAX_SPEED_MPS, MAX_YAW_RATE_DPS, TOLERANCE
from skills.planning_step import costmap_for
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "follow_carrot",
    params=[
        Param("lookahead_m", "float", unit="m", default=0.5, min=0.1, max=2.0,
              doc="radius of the carrot circle around the camera"),
        Param("max_speed_mps", "float", unit="m/s", default=MAX_SPEED_MPS, min=0.0, max=MAX_SPEED_MPS,
              doc="forward speed at zero heading error"),
        Param("max_yaw_rate_dps", "float", unit="deg/s", default=MAX_YAW_RATE_DPS, min=0.0,
              max=MAX_YAW_RATE_DPS, doc="yaw-rate command saturation"),
        Param("filter_time_constant_s", "float", unit="s", default=1.0 / 3.0, min=0.0, max=2.0,
              doc="first-order smoothing of the commands (thesis: averaging over 1/3 s)"),
        TOLERANCE,
        Param("no_progress_timeout_s", "float", unit="s", default=10.0, min=0.5, max=600.0,
              doc="fail when the distance to the goal has not shrunk for this long"),
        Param("law", "str", default="thesis", choices=LAWS,
              doc="thesis: fixed 0.5 m carrot (cuts sharp corners); rpp: regulated pure pursuit"),
        Param("look_before_driving", "bool", default=True,
              doc="limit speed to stop before cells not seen free, and turn to look at them"),
        Param("braking_time_s", "float", unit="s", default=1.0, min=0.2, max=10.0,
              doc="speed <= (free distance ahead - 5 cm) / this"),
        Param("turn_in_place_deg", "float", default=40.0, min=5.0, max=180.0,
              doc="heading error (degrees) above which the robot stops and turns on the spot"),
        Param("turn_resume_deg", "float", default=15.0, min=0.0, max=180.0,
              doc="heading error (degrees) below which it drives again"),
        Param("stall_window_s", "float", unit="s", default=1.0, min=0.0, max=10.0,
              doc="commanded forward motion that wheels or camera do not confirm for this long is a "
                  "stall (0: off)"),
        *COSTMAP_PARAMS,
    ],
    doc="Drive along the blackboard path with the carrot law, publishing cmd/auto; turns in place on a large "
        "heading error and stops before cells not seen free; RUNNING until within tolerance_m of the goal "
        "(SUCCESS); FAILURE on no progress or a stall (cells ahead marked occupied); zero command on every "
        "termination.",
    reads=(keys.PATH, keys.PATH_ID, keys.MARKED_OBSTACLES),
    writes=(keys.CARROT, keys.CROSS_TRACK_M, keys.FREE_AHEAD_M, keys.MARKED_OBSTACLES),
)

# How far ahead of the footprint a stall marks the cells it could not see as occupied.
STALL_MARK_DEPTH_M = 0.1


@behaviour_for("follow_carrot")
class FollowCarrot(Skill):
    """Steer towards a carrot on the path at the control rate, never into space not seen free.

    Reads: pose, grid, `robot/state` (measured motion), the path. Writes: `cmd/auto` (speed, yaw rate),
    the carrot and tracking figures, and `marked_obstacles` on a stall. Blackboard keys: SPEC.reads /
    SPEC.writes, enforced.
    SUCCESS within `tolerance_m` of the path's end; FAILURE when there is no path, when the distance to
    the goal has not shrunk for `no_progress_timeout_s`, or on a stall ("stalled: ..."). RUNNING otherwise
    (also while stopped before unseen cells, turning to look at them).
    Halted or finished: zero command and the follower's filter is reset.
    """

    def initialise(self) -> None:
        p = self.params
        self.follower = CarrotFollower(FollowerParams(
            law=p["law"], lookahead_m=p["lookahead_m"], max_speed_mps=p["max_speed_mps"],
            max_yaw_rate_rps=math.radians(p["max_yaw_rate_dps"]), smoothing_tau_s=p["filter_time_constant_s"],
            goal_tolerance_m=p["tolerance_m"], braking_time_s=p["braking_time_s"],
            turn_in_place_rad=math.radians(p["turn_in_place_deg"]),
            turn_resume_rad=math.radians(min(p["turn_resume_deg"], p["turn_in_place_deg"]))))
        self.stall = StallDetector(StallParams(window_s=p["stall_window_s"])) if p["stall_window_s"] > 0 else None
        self._best_remaining_m = math.inf
        self._progress_ns = self.ctx.now_ns
        self._path_id = None
        self._commanded_mps = 0.0

    def update(self) -> Status:
        path = self.ctx.blackboard.get(keys.PATH)
        pose = self.ctx.inputs.robot_xy_yaw()
        if path is None or len(path) < 2:
            self.say("no path to follow")
            return Status.FAILURE
        if pose is None:
            self.say("no pose")
            return Status.RUNNING
        path_id = self.ctx.blackboard.get(keys.PATH_ID)
        if path_id != self._path_id:  # a new plan: progress is measured along it from here on
            self._path_id = path_id
            self.follower.reset()
            self._best_remaining_m = math.inf
            self._progress_ns = self.ctx.now_ns
        stalled = self._stalled(pose)
        if stalled is not None:
            self._mark_ahead(pose)
            self.say(stalled)
            return Status.FAILURE
        costmap = self._costmap()
        if costmap is False:
            self.say("no map to check the way ahead against: not driving")
            self._commanded_mps = 0.0
            return Status.RUNNING
        check = FootprintCheck(costmap, pose) if costmap is not None else None
        cmd = self.follower.update(pose, np.asarray(path), self.ctx.control_period_s, check=check)
        if cmd.done:
            self.say("at the end of the path")
            return Status.SUCCESS
        self.ctx.drive(cmd.speed_mps, cmd.yaw_rate_rps, self.name)
        self._commanded_mps = cmd.speed_mps
        self.ctx.blackboard.set(keys.CROSS_TRACK_M, round(cmd.cross_track_m, 3))
        self.ctx.blackboard.set(keys.CARROT, (round(cmd.carrot_xy[0], 3), round(cmd.carrot_xy[1], 3)))
        if cmd.free is not None:
            self.ctx.blackboard.set(keys.FREE_AHEAD_M, round(cmd.free.distance_m, 2))
        if cmd.distance_remaining_m < self._best_remaining_m - 0.05:
            self._best_remaining_m = cmd.distance_remaining_m
            self._progress_ns = self.ctx.now_ns
        elif self.ctx.now_ns - self._progress_ns > self.params["no_progress_timeout_s"] * 1e9:
            why = ""
            if cmd.free is not None and cmd.free.blocked_xy is not None and cmd.speed_limit_mps == 0.0:
                bx, by = cmd.free.blocked_xy
                why = f"; stopped before cells {cmd.free.reason} at ({bx:.2f}, {by:.2f})"
            self.say(f"no progress for {self.params['no_progress_timeout_s']:.0f} s "
                     f"({cmd.distance_remaining_m:.2f} m to go{why})")
            return Status.FAILURE
        state = f", {cmd.mode}" if cmd.mode else ""
        self.say(f"{cmd.distance_remaining_m:.2f} m to go, cross-track {cmd.cross_track_m * 100:.0f} cm{state}")
        return Status.RUNNING

    def _costmap(self):
        """The grid's costmap; None when looking before driving is off; False when on but there is no map."""
        if not self.params["look_before_driving"]:
            return None
        grid = self.ctx.inputs.grid
        if grid is None:
            return False
        return costmap_for(self.ctx, grid, self.params)

    def _stalled(self, pose: tuple[float, float, float]) -> str | None:
        if self.stall is None:
            return None
        inputs = self.ctx.inputs
        odometry = inputs.odometry()
        fresh_odometry = odometry is not None and 0 <= inputs.now_ns - odometry.stamp_ns <= 0.5e9
        return self.stall.update(self.ctx.now_s, self._commanded_mps,
                                 odometry.speed_mps if fresh_odometry and odometry is not None else None,
                                 (pose[0], pose[1]) if inputs.tracked() else None)

    def _mark_ahead(self, pose: tuple[float, float, float]) -> None:
        """Cells across the footprint's front, just beyond it, become occupied for the planner."""
        x, y, yaw = pose
        r = float(self.params["robot_radius_m"])
        ahead = r + STALL_MARK_DEPTH_M / 2
        lateral = np.linspace(-r, r, 5)
        cx, cy = x + ahead * math.cos(yaw), y + ahead * math.sin(yaw)
        marks = [(round(cx - off * math.sin(yaw), 3), round(cy + off * math.cos(yaw), 3)) for off in lateral]
        board = self.ctx.blackboard
        board.set(keys.MARKED_OBSTACLES, list(board.get(keys.MARKED_OBSTACLES, [])) + marks)

    def terminate(self, new_status: Status) -> None:
        self._commanded_mps = 0.0
        if hasattr(self, "follower"):
            self.follower.reset()
        stall: StallDetector | None = getattr(self, "stall", None)  # terminate may run before initialise
        if stall is not None:
            stall.reset()
