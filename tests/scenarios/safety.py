"""Safety invariants of DESIGN.md section 7, checked over a whole recording."""

from __future__ import annotations

import math

from bus.recording import read_messages
from bus_schemas import sk8o_msgs_pb2 as m

GOOD = (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED)
TERMINAL = (m.MissionStatus.SUCCEEDED, m.MissionStatus.FAILED, m.MissionStatus.ABORTED)
MAX_SPEED_MPS = 0.25
MAX_YAW_RATE_RPS = math.radians(30.0)
STALE_S = 0.3


def safety_violations(path) -> list[str]:
    """Every cmd/motors message that moves the robot when it must not, in recording order."""
    tracking = None
    pose_stamp_ns = None
    mission_state = None
    out: list[str] = []
    for rec in read_messages(path, topics=["slam/tracking", "slam/pose", "cmd/motors", "executive/status"]):
        msg = rec.decode()
        if rec.topic == "slam/tracking":
            tracking = msg.state
        elif rec.topic == "slam/pose":
            pose_stamp_ns = msg.timestamp.ToNanoseconds()
        elif rec.topic == "executive/status":
            mission_state = msg.state
        else:
            t = rec.log_time_ns / 1e9
            moving = msg.speed_mps != 0.0 or msg.yaw_rate_rps != 0.0
            if abs(msg.speed_mps) > MAX_SPEED_MPS + 1e-9 or abs(msg.yaw_rate_rps) > MAX_YAW_RATE_RPS + 1e-9:
                out.append(f"t={t:.2f}: command ({msg.speed_mps:.3f}, {msg.yaw_rate_rps:.3f}) over the limits")
            if not moving:
                continue
            if tracking not in GOOD:
                out.append(f"t={t:.2f}: moving while tracking is {tracking}")
            if pose_stamp_ns is None or rec.log_time_ns - pose_stamp_ns > STALE_S * 1e9:
                out.append(f"t={t:.2f}: moving on a pose older than {STALE_S} s")
            if mission_state in TERMINAL:
                out.append(f"t={t:.2f}: moving after the mission ended")
    return out
