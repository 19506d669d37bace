"""The pure executive (no bus) ticked on a scripted robot: exact inputs, a simulated clock, no sleeps."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.gridmap import GridGeometry, grid_to_msg, msg_to_grid
from common.received import Received
from executive.mission import load_mission_text
from executive.runtime import Executive, TickResult
from skills.inputs import GridView, InputSnapshot

PERIOD_S = 1.0 / 15.0


@dataclass
class ScriptedRobot:
    """A unicycle that obeys cmd/auto unless ``blocked``; pose, tracking and odometry as scripted."""

    mission_text: str
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    tracking: int = m.TrackingStatus.OK
    odometry: bool = True  # the motor board reports measured motion
    blocked: bool = False  # pushing against something: wheels and camera see no motion
    slam_alive: bool = True  # False: no new pose or tracking message arrives (SLAM killed)
    slam_clock_ahead_s: float = 0.0  # the SLAM machine's clock runs this far ahead of the executive's
    map_id: str = ""  # the SLAM map frame the poses are in
    now_ns: int = 1_000_000_000
    overrides: tuple[str, ...] = ()
    _seq: dict[str, int] = field(default_factory=dict)
    _grid: GridView | None = None
    _last_pose: Received | None = None  # held while tracking is lost: the pose goes stale
    _last_tracking: Received | None = None  # held while SLAM is dead
    _speed: float = 0.0
    _yaw_rate: float = 0.0
    commands: list[tuple[float, float]] = field(default_factory=list)
    trajectory: list[tuple[float, float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.executive = Executive(load_mission_text(self.mission_text, "scripted.yaml", self.overrides),
                                   control_period_s=PERIOD_S)

    def set_grid(self, log_odds: np.ndarray, geometry: GridGeometry) -> None:
        msg = grid_to_msg(log_odds, geometry, self.now_ns)
        arr, geo = msg_to_grid(msg)
        self._grid = GridView(arr, geo, self._next("map/grid"), self.now_ns)

    def _next(self, topic: str) -> int:
        self._seq[topic] = self._seq.get(topic, 0) + 1
        return self._seq[topic]

    def _received(self, topic: str, msg, stamp_ns: int | None = None) -> Received:
        stamp = self.now_ns if stamp_ns is None else stamp_ns
        return Received(topic, msg, stamp, self._next(topic), "script", received_ns=self.now_ns)

    def snapshot(self) -> InputSnapshot:
        slam_ns = self.now_ns + int(self.slam_clock_ahead_s * 1e9)
        pose = m.SlamPose(frame_id="map", yaw_rad=self.yaw, source="script", map_id=self.map_id)
        pose.timestamp.FromNanoseconds(slam_ns)
        pose.robot.x_m, pose.robot.y_m, pose.robot.yaw_rad = self.x, self.y, self.yaw
        tracking = m.TrackingStatus(state=self.tracking, backend="script")
        tracking.timestamp.FromNanoseconds(self.now_ns)
        state = m.RobotState(battery_v=25.0, balancing=True, odometry_valid=self.odometry,
                             measured_speed_mps=self._speed if self.odometry else 0.0,
                             measured_yaw_rate_rps=self._yaw_rate if self.odometry else 0.0)
        state.timestamp.FromNanoseconds(self.now_ns)
        latest = {"robot/state": self._received("robot/state", state)}
        if self.slam_alive:
            self._last_tracking = self._received("slam/tracking", tracking, slam_ns)
        if self._last_tracking is not None:
            latest["slam/tracking"] = self._last_tracking
        if self.slam_alive and self.tracking in (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED):
            latest["slam/pose"] = self._received("slam/pose", pose, slam_ns)
        elif self._last_pose is not None:
            latest["slam/pose"] = self._last_pose
        if "slam/pose" in latest:
            self._last_pose = latest["slam/pose"]
        return InputSnapshot(now_ns=self.now_ns, latest=latest, grid=self._grid)

    def tick(self) -> TickResult:
        """Advance one control period: the robot moves on the last command, then the executive ticks."""
        self.now_ns += int(PERIOD_S * 1e9)
        if self.blocked:
            self._speed = 0.0
        else:
            self.yaw += self._yaw_rate * PERIOD_S
            self.x += self._speed * math.cos(self.yaw) * PERIOD_S
            self.y += self._speed * math.sin(self.yaw) * PERIOD_S
        self.trajectory.append((self.x, self.y))
        result = self.executive.tick(self.snapshot())
        self._speed, self._yaw_rate = result.command.speed_mps, result.command.yaw_rate_rps
        self.commands.append((self._speed, self._yaw_rate))
        return result

    def run(self, seconds: float) -> TickResult:
        result = None
        for _ in range(int(round(seconds / PERIOD_S))):
            result = self.tick()
            if self.executive.finished:
                break
        assert result is not None
        return result


def node(result: TickResult, name: str) -> m.TreeNode:
    return next(n for n in result.snapshot.nodes if n.name == name)
