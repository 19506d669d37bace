"""The inputs a tick sees, frozen once per tick.

A tick sees only an `InputSnapshot`: the newest pose, tracking state, grid, floor and perception
status, plus the operator commands that arrived since the last tick. Skills never read the bus, so a
tick is a function of (snapshot, clock, tree state) and a recording can reproduce it
(docs/architecture.md, Time and determinism).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import cast

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import FUTURE_STAMP_TOLERANCE_S, nanoseconds
from common.gridmap import FREE, OCCUPIED, GridGeometry, classify
from common.received import Received
from skills.control.motion import Odometry

_FUTURE_TOLERANCE_NS = nanoseconds(FUTURE_STAMP_TOLERANCE_S)


@dataclass(frozen=True)
class GridView:
    """A decoded occupancy grid (log-odds) with its geometry and the message it came from."""

    log_odds: np.ndarray
    geometry: GridGeometry
    seq: int
    stamp_ns: int

    def known_cells(self) -> int:
        """Cells seen free or occupied: counted once per grid (map_while_stationary asks every tick)."""
        return self._known_cells

    @functools.cached_property
    def _known_cells(self) -> int:  # a view never changes once made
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
        return self._odometry

    @functools.cached_property
    def _odometry(self) -> Odometry | None:  # asked by the motion memory and the stall check, every tick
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
        return self.pose_problem(stale_after_s) is None

    def pose_age_s(self) -> float:
        """How old the newest pose is on this clock: inf when there is none or it cannot be trusted.

        It is judged from the moment it was received, or from its data timestamp when that is older
        (the SLAM's latency counts). A data timestamp further ahead of the receipt than
        FUTURE_STAMP_TOLERANCE_S is invalid, never fresh: a skewed or faulty sender must not keep
        a dead pose source looking alive.
        """
        r = self.latest.get("slam/pose")
        if r is None:
            return math.inf
        data_ns, received_ns = self._pose_stamp_ns, cast(int, r.received_ns)  # set by Received itself
        if data_ns - received_ns > _FUTURE_TOLERANCE_NS:
            return math.inf
        return (self.now_ns - min(received_ns, data_ns)) / 1e9

    def pose_problem(self, stale_after_s: float) -> str | None:
        """Why the newest pose may not be driven on (None when it may)."""
        r = self.latest.get("slam/pose")
        if r is None:
            return "no pose yet"
        ahead_s = (self._pose_stamp_ns - cast(int, r.received_ns)) / 1e9
        if ahead_s > FUTURE_STAMP_TOLERANCE_S:
            return f"pose stamped {ahead_s:.2f} s in the future (tolerance {FUTURE_STAMP_TOLERANCE_S:g} s)"
        age_s = self.pose_age_s()
        if not 0.0 <= age_s <= stale_after_s:
            return f"pose {age_s:.2f} s old"
        return None

    @functools.cached_property
    def _pose_stamp_ns(self) -> int:
        """The newest pose's data timestamp: the tracking guard, the motion memory and the stall check each
        ask how fresh the pose is, every tick (a snapshot never changes once taken)."""
        r = self.latest["slam/pose"]
        return r.msg.timestamp.ToNanoseconds()

    def robot_xy_yaw(self) -> tuple[float, float, float] | None:
        return self._robot_xy_yaw

    @functools.cached_property
    def _robot_xy_yaw(self) -> tuple[float, float, float] | None:  # asked by most skills, every tick
        pose = self.pose
        if pose is None:
            return None
        return pose.robot.x_m, pose.robot.y_m, pose.robot.yaw_rad

    def refs(self) -> list[m.InputRef]:
        return [input_ref(r) for _, r in sorted(self.latest.items())] + [input_ref(c) for c in self.commands]


def input_ref(r: Received) -> m.InputRef:
    """What `sk8o rerun` needs to find the message again and hand it over as the executive got it."""
    return m.InputRef(topic=r.topic, seq=r.seq, stamp_ns=r.stamp_ns, received_ns=r.received_ns or 0,
                      sender=r.sender)
