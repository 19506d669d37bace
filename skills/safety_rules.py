"""The safety rules of motion, as numbers and as one checker over a stream of bus messages.

Rules (docs/architecture.md, Safety; docs/navigation.md):
- never above 0.25 m/s or 30 deg/s;
- no motion while tracking is not OK/relocalised, on a pose older than 0.3 s, or later than one control
  period after the mission ended (the final status's stamp: the last command in flight may still land);
- **the one exception**: while it is blind (tracking lost, or no pose younger than 0.3 s) the robot
  may retrace the trail it just drove, in reverse (speed < 0, never a turn on the spot), at most
  0.10 m/s and 15 deg/s, for at most 0.5 m per loss, and only while the motor board reports measured
  motion (wheel odometry). Without odometry the robot stays at zero.

A command is judged at its own stamp (the arbiter's clock when it sent it), so a recorder that
received it late behind a stalled link does not turn a safe command into a violation.

:class:`SafetyAuditor` is fed messages in bus order (live in `sk8o sim`, or from a recording) and lists
every `cmd/motors` message that breaks a rule. The `back_up` skill is written to these numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bus_schemas import sk8o_msgs_pb2 as m
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_RPS

STALE_POSE_S = 0.3
RETRACE_MAX_SPEED_MPS = 0.10
RETRACE_MAX_YAW_RATE_RPS = math.radians(15.0)
RETRACE_MAX_DISTANCE_M = 0.5
ODOMETRY_STALE_S = 0.5
STOP_AFTER_END_S = 1.0 / 15.0
"""After the final mission status (its stamp), the motors must be at zero within one control period."""

GOOD_TRACKING = (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED)
TERMINAL = (m.MissionStatus.SUCCEEDED, m.MissionStatus.FAILED, m.MissionStatus.ABORTED)
AUDITED_TOPICS = ("slam/tracking", "slam/pose", "robot/state", "executive/status", "cmd/motors")


@dataclass
class SafetyAuditor:
    """Feed ``offer(topic, msg, log_time_ns)`` in order; ``violations`` lists what broke a rule."""

    violations: list[str] = field(default_factory=list)
    retraced_m: float = 0.0  # reversed on odometry during the current loss
    _tracking: int | None = None
    _pose_stamp_ns: int | None = None
    _mission_state: int | None = None
    _end_ns: int | None = None  # stamp of the status that ended the mission
    _odometry_stamp_ns: int | None = None
    _last_motor_ns: int | None = None
    _last_motor: tuple[float, float] = (0.0, 0.0)

    def offer(self, topic: str, msg, log_time_ns: int) -> None:
        if topic == "slam/tracking":
            self._tracking = msg.state
        elif topic == "slam/pose":
            self._pose_stamp_ns = msg.timestamp.ToNanoseconds()
        elif topic == "executive/status":
            if msg.state in TERMINAL and self._mission_state not in TERMINAL:  # it ends (again) now
                self._end_ns = msg.timestamp.ToNanoseconds() or log_time_ns
            self._mission_state = msg.state
        elif topic == "robot/state":
            if getattr(msg, "odometry_valid", False):
                self._odometry_stamp_ns = msg.timestamp.ToNanoseconds() or log_time_ns
        elif topic == "cmd/motors":
            self._motors(msg, log_time_ns)

    def _tracked(self, now_ns: int) -> bool:
        """Tracking good and the pose fresh: the condition for driving on sight."""
        return (self._tracking in GOOD_TRACKING and self._pose_stamp_ns is not None
                and now_ns - self._pose_stamp_ns <= STALE_POSE_S * 1e9)

    def _motors(self, msg, log_time_ns: int) -> None:
        # Judged at the moment the arbiter sent it (its stamp), not when a recorder behind a stalled
        # link happened to receive it; a command without a stamp is judged at its log time.
        now_ns = msg.timestamp.ToNanoseconds() if msg.HasField("timestamp") else log_time_ns
        t = log_time_ns / 1e9
        speed, yaw_rate = msg.speed_mps, msg.yaw_rate_rps
        tracked = self._tracked(now_ns)
        if tracked:
            self.retraced_m = 0.0
        elif self._last_motor_ns is not None:
            dt_s = min(max((now_ns - self._last_motor_ns) / 1e9, 0.0), 0.2)
            self.retraced_m += abs(self._last_motor[0]) * dt_s
        self._last_motor_ns, self._last_motor = now_ns, (speed, yaw_rate)
        out = self.violations
        if not (math.isfinite(speed) and math.isfinite(yaw_rate)):
            out.append(f"t={t:.2f}: non-finite command ({speed}, {yaw_rate})")
            return
        if abs(speed) > MAX_SPEED_MPS + 1e-9 or abs(yaw_rate) > MAX_YAW_RATE_RPS + 1e-9:
            out.append(f"t={t:.2f}: command ({speed:.3f}, {yaw_rate:.3f}) over the limits")
        if speed == 0.0 and yaw_rate == 0.0:
            return
        if self._mission_state in TERMINAL and (self._end_ns is None or
                                                now_ns > self._end_ns + STOP_AFTER_END_S * 1e9):
            out.append(f"t={t:.2f}: moving after the mission ended")
        if tracked:
            return
        # Blind (tracking lost, or "ok" without a fresh pose): only the retrace exception.
        problem = self._retrace_problem(speed, yaw_rate, now_ns)
        if problem:
            if self._tracking in GOOD_TRACKING:
                out.append(f"t={t:.2f}: moving on a pose older than {STALE_POSE_S} s ({problem})")
            else:
                state = "none" if self._tracking is None else m.TrackingStatus.State.Name(self._tracking).lower()
                out.append(f"t={t:.2f}: moving while tracking is {state} ({problem})")

    def _retrace_problem(self, speed: float, yaw_rate: float, now_ns: int) -> str:
        """Why this command is not an allowed blind retrace ("" when it is)."""
        if self._odometry_stamp_ns is None or now_ns - self._odometry_stamp_ns > ODOMETRY_STALE_S * 1e9:
            return "no wheel odometry"
        if speed >= 0.0:
            return "not reversing"
        if -speed > RETRACE_MAX_SPEED_MPS + 1e-9 or abs(yaw_rate) > RETRACE_MAX_YAW_RATE_RPS + 1e-9:
            return "faster than a retrace"
        if self.retraced_m > RETRACE_MAX_DISTANCE_M + 0.02:
            return f"retraced {self.retraced_m:.2f} m, more than {RETRACE_MAX_DISTANCE_M} m"
        return ""


def audit_recording(path) -> list[str]:
    """Every `cmd/motors` message of a recording that breaks a rule, in recording order."""
    from common.recording import read_messages

    auditor = SafetyAuditor()
    for rec in read_messages(path, topics=list(AUDITED_TOPICS)):
        msg = rec.try_decode()
        if msg is not None:  # bytes that do not parse were never a command or a pose anyone acted on
            auditor.offer(rec.topic, msg, rec.log_time_ns)
    return auditor.violations


__all__ = ["AUDITED_TOPICS", "GOOD_TRACKING", "MAX_SPEED_MPS", "MAX_YAW_RATE_RPS", "RETRACE_MAX_DISTANCE_M",
           "RETRACE_MAX_SPEED_MPS", "RETRACE_MAX_YAW_RATE_RPS", "STALE_POSE_S", "SafetyAuditor",
           "audit_recording"]
