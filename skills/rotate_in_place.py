"""rotate_in_place: turn on the spot by an angle, or to face the path or the goal."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from common.geometry import wrap_angle
from skills import keys
from skills.base import Skill
from skills.control.path import Polyline
from skills.params import MAX_YAW_RATE_DPS
from skills.spec import Param, behaviour_for, register_skill

TOWARDS = ("angle", "path", "goal")

SPEC = register_skill(
    "rotate_in_place",
    params=[
        Param("towards", "str", default="angle", choices=TOWARDS,
              doc="angle: turn by angle_deg; path: face the path 0.5 m ahead; goal: face the goal"),
        Param("angle_deg", "float", default=90.0, min=-720.0, max=720.0,
              doc="with towards: angle - degrees to turn, positive counter-clockwise"),
        Param("max_yaw_rate_dps", "float", unit="deg/s", default=20.0, min=1.0, max=MAX_YAW_RATE_DPS,
              doc="turn rate"),
        Param("tolerance_deg", "float", default=5.0, min=0.5, max=45.0,
              doc="done within this many degrees"),
    ],
    doc="Turn on the spot (the footprint does not move) by an angle or until facing the path or the goal; "
        "needs tracking (never turns blind). SUCCESS when turned; FAILURE when tracking is lost, there is "
        "nothing to face, or the turn takes twice as long as it should.",
    reads=(keys.PATH, keys.GOAL),
    writes=(),
)

_FACE_AHEAD_M = 0.5


@behaviour_for("rotate_in_place")
class RotateInPlace(Skill):
    """Turn on the spot; the camera looks where the robot will drive or finds features again.

    Reads: pose, tracking, the path or the goal (SPEC.reads). Writes: `cmd/auto` (zero speed, yaw rate).
    SUCCESS once turned (within `tolerance_deg`); FAILURE without tracking (zero at once), without a
    path/goal to face, or after twice the expected time. RUNNING while turning. Halted: zero command.
    """

    def initialise(self) -> None:
        self._remaining_rad: float | None = None
        self._last_yaw: float | None = None
        self._start_ns = self.ctx.now_ns
        self._budget_s = 0.0

    def update(self) -> Status:
        inputs = self.ctx.inputs
        if not inputs.tracked():
            self.say("tracking lost or pose stale: not turning blind")
            return Status.FAILURE
        pose = inputs.robot_xy_yaw()
        assert pose is not None
        if self._remaining_rad is None:
            target = self._target_turn(pose)
            if target is None:
                self.say(f"nothing to face ({self.params['towards']})")
                return Status.FAILURE
            self._remaining_rad = target
            rate = math.radians(self.params["max_yaw_rate_dps"])
            self._budget_s = 2.0 * abs(target) / rate + 2.0
        else:
            assert self._last_yaw is not None  # set on the tick that set _remaining_rad
            self._remaining_rad -= float(wrap_angle(pose[2] - self._last_yaw))
        self._last_yaw = pose[2]
        tolerance = math.radians(self.params["tolerance_deg"])
        if abs(self._remaining_rad) <= tolerance:
            self.say("turned")
            return Status.SUCCESS
        if (self.ctx.now_ns - self._start_ns) / 1e9 > self._budget_s:
            self.say(f"turn not done after {self._budget_s:.1f} s ({math.degrees(self._remaining_rad):.0f} deg left)")
            return Status.FAILURE
        rate = math.radians(self.params["max_yaw_rate_dps"])
        self.ctx.drive(0.0, float(np.clip(1.5 * self._remaining_rad, -rate, rate)), self.name)
        self.say(f"turning, {math.degrees(self._remaining_rad):.0f} deg to go")
        return Status.RUNNING

    def _target_turn(self, pose: tuple[float, float, float]) -> float | None:
        towards = self.params["towards"]
        if towards == "angle":
            return math.radians(float(self.params["angle_deg"]))
        if towards == "goal":
            point = self.ctx.goal()
        else:
            path = self.ctx.blackboard.get(keys.PATH)
            if path is None or len(path) < 2:
                return None
            line = Polyline(np.asarray(path, dtype=float))
            s_m = line.project(np.array(pose[:2])).s_m
            point = tuple(line.point_at(s_m + _FACE_AHEAD_M))
        if point is None or math.hypot(point[0] - pose[0], point[1] - pose[1]) < 1e-3:
            return None
        return float(wrap_angle(math.atan2(point[1] - pose[1], point[0] - pose[0]) - pose[2]))
