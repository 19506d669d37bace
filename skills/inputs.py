"""The inputs a tick sees, frozen once per tick.

A tick sees only an `InputSnapshot`: the newest pose, tracking state, grid, floor and perception
status, plus the operator commands that arrived since the last tick. Skills never read the bus, so a
tick is a function of (snapshot, clock, tree state) and a recording can reproduce it
(docs/architecture.md, Time and determinism).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bus.gridmap import FREE, OCCUPIED, GridGeometry, classify
from bus.node import Received
from bus_schemas import sk8o_msgs_pb2 as m
from skills.control.motion import Odometry



@dataclass(frozen=True)
class GridView:
    """A decoded occupancy grid (log-odds) with its geometry and the message it came from."""

    log_odds: np.ndarray
    geometry: GridGeometry
    seq: int
    stamp_ns: int

    def known_cells(self) -> int:
        c = classify(self.log_odds)
        return int(np.count_nonzero((c == FREE) | (c == OCCUPIED)))


@dataclass(frozen=True)
class InputSnapshot:
    now_ns: int
    latest: dict[str, Received] = field(default_factory=dict)
    commands: tuple[Received, ...] = ()
    grid: GridView | None = None

    @property
    def pose(self) -> m.SlamPose | None:
        r = self.latest.get("slam/pose")
        return r.msg if r else None

    @property
    def tracking(self) -> m.TrackingStatus | None:
        r = self.latest.get("slam/tracking")
        return r.msg if r else None

    @property
    def floor(self) -> Received | None:
        return self.latest.get("perception/floor")

    @property
    def perception(self) -> m.PerceptionStatus | None:
        r = self.latest.get("perception/status")
        return r.msg if r else None

    @property
    def robot_state(self) -> m.RobotState | None:
        r = self.latest.get("robot/state")
        return r.msg if r else None

    def odometry(self) -> Odometry | None:
        """Measured motion from the motor board, when it reports it (``odometry_valid``)."""
        r = self.latest.get("robot/state")
        if r is None or not getattr(r.msg, "odometry_valid", False):
            return None
        return Odometry(float(r.msg.measured_speed_mps), float(r.msg.measured_yaw_rate_rps),
                        r.msg.timestamp.ToNanoseconds() or r.stamp_ns)

    def tracked(self, stale_after_s: float = 0.3) -> bool:
        """Tracking good and the pose fresh: the condition for driving (docs/architecture.md, Safety)."""
        tracking = self.tracking
        if tracking is None or tracking.state not in (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED):
            return False
        return 0.0 <= self.pose_age_s() <= stale_after_s

    def pose_age_s(self) -> float:
        """Age of the newest pose by its data timestamp (inf when there is none)."""
        pose = self.pose
        if pose is None:
            return math.inf
        return (self.now_ns - pose.timestamp.ToNanoseconds()) / 1e9

    def robot_xy_yaw(self) -> tuple[float, float, float] | None:
        pose = self.pose
        if pose is None:
            return None
        return pose.robot.x_m, pose.robot.y_m, pose.robot.yaw_rad

    def refs(self) -> list[m.InputRef]:
        out = [m.InputRef(topic=t, seq=r.seq, stamp_ns=r.stamp_ns) for t, r in sorted(self.latest.items())]
        out += [m.InputRef(topic=c.topic, seq=c.seq, stamp_ns=c.stamp_ns) for c in self.commands]
        return out
