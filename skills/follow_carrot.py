"""follow_carrot: drive along the blackboard path with the thesis' carrot law."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from skills.base import Skill
from skills.control import LAWS, CarrotFollower, FollowerParams
from skills.params import MAX_SPEED_MPS, MAX_YAW_RATE_DPS, TOLERANCE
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
    ],
    doc="Drive along the blackboard path with the carrot law, publishing cmd/auto; RUNNING until within "
        "tolerance_m of the goal (SUCCESS); FAILURE when no progress; zero command on every termination.",
)


@behaviour_for("follow_carrot")
class FollowCarrot(Skill):
    """Steer towards a carrot 0.5 m ahead on the path at the control rate.

    Reads: pose, blackboard `path`. Writes: `cmd/auto` (speed, yaw rate); blackboard `carrot`,
    `cross_track_m`.
    SUCCESS within `tolerance_m` of the path's end; FAILURE when there is no path, or the distance to the
    goal has not shrunk for `no_progress_timeout_s`. RUNNING otherwise.
    Halted or finished: zero command and the follower's filter is reset.
    """

    def initialise(self) -> None:
        p = self.params
        self.follower = CarrotFollower(FollowerParams(
            law=p["law"], lookahead_m=p["lookahead_m"], max_speed_mps=p["max_speed_mps"],
            max_yaw_rate_rps=math.radians(p["max_yaw_rate_dps"]), smoothing_tau_s=p["filter_time_constant_s"],
            goal_tolerance_m=p["tolerance_m"]))
        self._best_remaining_m = math.inf
        self._progress_ns = self.ctx.now_ns
        self._path_id = None

    def update(self) -> Status:
        path = self.ctx.blackboard.get("path")
        pose = self.ctx.inputs.robot_xy_yaw()
        if path is None or len(path) < 2:
            self.say("no path to follow")
            return Status.FAILURE
        if pose is None:
            self.say("no pose")
            return Status.RUNNING
        path_id = self.ctx.blackboard.get("path_id")
        if path_id != self._path_id:  # a new plan: progress is measured along it from here on
            self._path_id = path_id
            self.follower.reset()
            self._best_remaining_m = math.inf
            self._progress_ns = self.ctx.now_ns
        cmd = self.follower.update(pose, np.asarray(path), self.ctx.control_period_s)
        if cmd.done:
            self.say("at the end of the path")
            return Status.SUCCESS
        self.ctx.drive(cmd.speed_mps, cmd.yaw_rate_rps, self.name)
        self.ctx.blackboard.set("cross_track_m", round(cmd.cross_track_m, 3))
        if cmd.distance_remaining_m < self._best_remaining_m - 0.05:
            self._best_remaining_m = cmd.distance_remaining_m
            self._progress_ns = self.ctx.now_ns
        elif self.ctx.now_ns - self._progress_ns > self.params["no_progress_timeout_s"] * 1e9:
            self.say(f"no progress for {self.params['no_progress_timeout_s']:.0f} s "
                     f"({cmd.distance_remaining_m:.2f} m to go)")
            return Status.FAILURE
        self.say(f"{cmd.distance_remaining_m:.2f} m to go, cross-track {cmd.cross_track_m * 100:.0f} cm")
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if hasattr(self, "follower"):
            self.follower.reset()
