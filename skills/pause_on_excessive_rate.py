"""pause_on_excessive_rate: hold mapping and replanning while the camera turns or pitches too fast."""

from __future__ import annotations

import math

from py_trees.common import Status

from bus_schemas import sk8o_msgs_pb2 as m
from skills import keys
from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "pause_on_excessive_rate",
    category="guard",
    params=[
        Param("max_yaw_rate_dps", "float", unit="deg/s", default=45.0, min=1.0, max=360.0,
              doc="pause mapping and replanning while |yaw rate| exceeds this"),
        Param("max_pitch_rate_dps", "float", unit="deg/s", default=30.0, min=1.0, max=360.0,
              doc="pause mapping and replanning while |pitch rate| exceeds this"),
        Param("resume_after_s", "float", unit="s", default=0.2, min=0.0, max=10.0,
              doc="rates must stay below their limits this long before resuming"),
    ],
    doc="Guard: while a camera rate exceeds its limit, pause mapping (perception/control) and hold "
        "replanning; resumes when the rates are back. Motion blur smears the map above these rates.",
    reads=(),
    writes=(keys.RATE_PAUSED,),
)


@behaviour_for("pause_on_excessive_rate")
class PauseOnExcessiveRate(Skill):
    """Guard condition on the camera's yaw and pitch rates (thesis section 5.1: motion blur).

    Reads: pose rates. Writes: PAUSE_MAPPING / RESUME_MAPPING on `perception/control` at each change;
    whether it is paused (blackboard keys: SPEC.reads / SPEC.writes, enforced).
    SUCCESS while the rates are within limits (for `resume_after_s` after a pause); RUNNING while paused
    (the guarded branch is halted). Never fails. Halted: if mapping was paused, it is resumed.
    """

    def initialise(self) -> None:
        self._paused = False
        self._calm_since_ns = self.ctx.now_ns

    def update(self) -> Status:
        pose = self.ctx.inputs.pose
        if pose is None:
            return Status.SUCCESS
        yaw_dps = math.degrees(abs(pose.yaw_rate_rps))
        pitch_dps = math.degrees(abs(pose.pitch_rate_rps))
        too_fast = yaw_dps > self.params["max_yaw_rate_dps"] or pitch_dps > self.params["max_pitch_rate_dps"]
        now = self.ctx.now_ns
        if too_fast:
            self._calm_since_ns = now
            if not self._paused:
                self._paused = True
                self.ctx.counters["rate_pauses"] += 1
                self.ctx.blackboard.set(keys.RATE_PAUSED, True)
                self.ctx.request_perception(m.PerceptionControl.PAUSE_MAPPING,
                                            f"rates yaw {yaw_dps:.0f} deg/s pitch {pitch_dps:.0f} deg/s")
        elif self._paused and now - self._calm_since_ns >= self.params["resume_after_s"] * 1e9:
            self._resume("rates back within limits")
        if self._paused:
            self.say(f"paused: yaw {yaw_dps:.0f} deg/s, pitch {pitch_dps:.0f} deg/s")
            return Status.RUNNING
        self.say(f"rates ok: yaw {yaw_dps:.0f} deg/s, pitch {pitch_dps:.0f} deg/s")
        return Status.SUCCESS

    def _resume(self, reason: str) -> None:
        self._paused = False
        self.ctx.blackboard.set(keys.RATE_PAUSED, False)
        self.ctx.request_perception(m.PerceptionControl.RESUME_MAPPING, reason)

    def terminate(self, new_status: Status) -> None:
        if getattr(self, "_paused", False) and new_status == Status.INVALID:
            self._resume("rate guard halted")
