"""back_up: reverse along the trail the robot just drove - the one motion allowed without tracking."""

from __future__ import annotations

import math

import numpy as np
from py_trees.common import Status

from common.geometry import wrap_angle
from skills.base import Skill
from skills.control.path import Polyline
from skills.safety_rules import RETRACE_MAX_DISTANCE_M, RETRACE_MAX_SPEED_MPS, RETRACE_MAX_YAW_RATE_RPS
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "back_up",
    params=[
        Param("distance_m", "float", unit="m", default=0.3, min=0.05, max=RETRACE_MAX_DISTANCE_M,
              doc="how far to retrace the trail, at most"),
        Param("speed_mps", "float", unit="m/s", default=0.08, min=0.02, max=RETRACE_MAX_SPEED_MPS,
              doc="reverse speed"),
        Param("lookahead_m", "float", unit="m", default=0.15, min=0.05, max=0.5,
              doc="how far back along the trail the robot steers to"),
    ],
    doc="Reverse slowly along the trail just driven (ground the robot stood on) for at most distance_m; "
        "with a tracked pose, or on wheel odometry while tracking is lost (only when the motor board reports "
        "it; otherwise zero and FAILURE). SUCCESS at the distance or the trail's end.",
    reads=(),
    writes=(),
)

_MAX_TRAIL_BEND_RAD = math.radians(45.0)  # a sharper bend would need a turn on the spot: not blind
_DONE_M = 0.02


@behaviour_for("back_up")
class BackUp(Skill):
    """Retrace the trail in reverse (docs/navigation.md: the blind-retrace exception).

    Reads: the context's motion memory (trail, SLAM or odometry pose). Writes: `cmd/auto` (reverse speed
    <= 0.10 m/s, yaw rate <= 15 deg/s). SUCCESS after `distance_m` or at the trail's end; FAILURE with
    no trail, no pose to steer by (tracking lost and no odometry), or a trail bending too sharply to
    follow backwards. RUNNING while reversing. Halted: zero command.
    """

    def initialise(self) -> None:
        self._path: Polyline | None = None
        self._s_m = 0.0

    def update(self) -> Status:
        motion = self.ctx.motion
        if motion.source == "":
            self.say("no pose to retrace by: tracking lost and no wheel odometry; staying at zero")
            return Status.FAILURE
        distance_m = float(self.params["distance_m"])
        if motion.source == "odometry":  # blind: what is left of the retrace allowed per tracking loss
            left_m = RETRACE_MAX_DISTANCE_M - motion.odometry_distance_m
            if left_m < _DONE_M:
                self.say(f"already retraced {motion.odometry_distance_m:.2f} m without tracking: "
                         f"no more than {RETRACE_MAX_DISTANCE_M} m blind")
                return Status.FAILURE
            distance_m = min(distance_m, left_m)
        if self._path is None:
            points = motion.retrace_path(distance_m)
            if len(points) < 2 or Polyline(points).length_m < _DONE_M:
                self.say("no trail to back up along")
                return Status.FAILURE
            self._path = Polyline(points)
        path = self._path
        assert motion.pose is not None
        x, y, yaw = motion.pose
        here = np.array([x, y])
        self._s_m = max(self._s_m, path.project(here, self._s_m, self._s_m + 0.3).s_m)
        blind_over = motion.source == "odometry" and motion.odometry_distance_m >= RETRACE_MAX_DISTANCE_M - _DONE_M
        if path.length_m - self._s_m <= _DONE_M or blind_over:
            self.say(f"backed up {path.length_m:.2f} m on {motion.source}")
            return Status.SUCCESS
        target = path.point_at(self._s_m + float(self.params["lookahead_m"]))
        rear_error = float(wrap_angle(math.atan2(target[1] - y, target[0] - x) - (yaw + math.pi)))
        if abs(rear_error) > _MAX_TRAIL_BEND_RAD:
            self.say(f"trail bends {math.degrees(rear_error):.0f} deg behind the robot: not retracing blind")
            return Status.FAILURE
        speed = -float(self.params["speed_mps"]) * math.cos(rear_error)
        yaw_rate = float(np.clip(2.0 * rear_error, -RETRACE_MAX_YAW_RATE_RPS, RETRACE_MAX_YAW_RATE_RPS))
        self.ctx.drive(speed, yaw_rate, self.name)
        self.say(f"backing up on {motion.source}: {path.length_m - self._s_m:.2f} m to go")
        return Status.RUNNING
