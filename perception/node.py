"""The perception node: frames + map-frame poses -> floor, occupancy grid, status.

``PerceptionCore`` is the whole behaviour as plain method calls (no bus, no threads, no clock
reads): it is what the tests drive. ``PerceptionNode`` is the thin bus adapter around it:

- reads ``camera/rgbd`` and the pose (``sim/truth`` now, ``slam/pose`` once SLAM runs) through
  rings of one, and integrates every ``integrate_every``-th new frame on a worker timer;
- publishes ``map/grid`` (foxglove.Grid, log-odds) every ``publish_period_s`` of the node's clock,
  ``perception/floor`` when the floor estimate changes, ``perception/status`` with each grid;
- obeys ``perception/control``: PAUSE_MAPPING / RESUME_MAPPING (with a reason), INIT_FLOOR
  (re-estimate the floor from the next frames), RESET_MAP, CLEAR_REGION (forget a disc of cells).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np

from bus.camera import RgbdFrame
from bus.geometry import quaternion_from_rotation, transform_from_msg
from bus.gridmap import UNKNOWN, classify, grid_to_msg
from bus_schemas import sk8o_msgs_pb2 as m
from perception.floor import FloorAverager, FloorConfig, FloorEstimate, FloorNotFoundError
from perception.mapping import Mapper, MapperConfig
from perception.sources import frame_from_msg

POSE_TOPICS = ("sim/truth", "slam/pose")


@dataclass(frozen=True)
class PerceptionConfig:
    mapper: MapperConfig = field(default_factory=MapperConfig)
    floor: FloorConfig = field(default_factory=FloorConfig)
    floor_frames: int = 10
    integrate_every: int = 1  # integrate every n-th new frame
    publish_period_s: float = 1.5
    max_pose_skew_s: float = 0.1  # a pose this much older or newer than the frame is not used
    pose_topic: str = "sim/truth"
    poll_period_s: float = 1.0 / 30.0

    def __post_init__(self) -> None:
        if self.pose_topic not in POSE_TOPICS:
            raise ValueError(f"pose topic must be one of {', '.join(POSE_TOPICS)}, got {self.pose_topic!r}")
        if self.integrate_every < 1 or self.publish_period_s <= 0:
            raise ValueError("integrate_every must be >= 1 and publish_period_s > 0")


@dataclass
class PerceptionCounters:
    frames: int = 0
    integrated: int = 0
    skipped_paused: int = 0
    skipped_no_pose: int = 0
    skipped_stride: int = 0
    floor_failures: int = 0


MAX_CLEAR_RADIUS_M = 5.0  # clear_local_map forgets the robot's surroundings, never the whole map


class PerceptionCore:
    """Floor initialisation, mapping control and integration, driven by plain calls."""

    def __init__(self, config: PerceptionConfig | None = None) -> None:
        self.config = config or PerceptionConfig()
        self.mapper = Mapper(self.config.mapper)
        self.counters = PerceptionCounters()
        self.mapping_enabled = True
        self.pause_reason = ""
        self.floor: FloorEstimate | None = None
        self.floor_error = ""
        self.floor_changed = False
        self._averager: FloorAverager | None = None

    # --- control ---------------------------------------------------------------------------------
    def pause(self, reason: str) -> None:
        self.mapping_enabled = False
        self.pause_reason = reason or "paused"

    def resume(self) -> None:
        self.mapping_enabled = True
        self.pause_reason = ""

    def request_floor_init(self) -> None:
        self.floor = None
        self._averager = None

    def reset_map(self) -> None:
        self.mapper = Mapper(self.config.mapper, floor=self.floor)

    def clear_region(self, x_m: float, y_m: float, radius_m: float) -> int:
        """Forget the cells within ``radius_m`` of a map point; returns how many were known."""
        return self.mapper.grid.clear_disc(x_m, y_m, radius_m)

    def apply_control(self, msg) -> None:
        """One ``perception/control`` request (the one switch the node and the pipeline share)."""
        a, actions = msg.action, m.PerceptionControl
        if a == actions.PAUSE_MAPPING:
            self.pause(msg.reason)
        elif a == actions.RESUME_MAPPING:
            self.resume()
        elif a == actions.INIT_FLOOR:
            self.request_floor_init()
        elif a == actions.RESET_MAP:
            self.reset_map()
        elif a == actions.CLEAR_REGION and all(math.isfinite(v) for v in (msg.centre_x_m, msg.centre_y_m,
                                                                           msg.radius_m)):
            self.clear_region(msg.centre_x_m, msg.centre_y_m, min(max(msg.radius_m, 0.0), MAX_CLEAR_RADIUS_M))

    # --- data ------------------------------------------------------------------------------------
    def on_frame(self, frame: RgbdFrame, T_map_camera: np.ndarray | None, pose_stamp_ns: int | None = None) -> str:
        """Handle one frame; returns what happened ("integrated", "paused", "no_pose", "stride", "floor")."""
        self.counters.frames += 1
        if self.floor is None:
            self._feed_floor(frame)
        if not self.mapping_enabled:
            self.counters.skipped_paused += 1
            return "paused"
        if T_map_camera is None or (pose_stamp_ns is not None and abs(pose_stamp_ns - frame.stamp_ns)
                                    > self.config.max_pose_skew_s * 1e9):
            self.counters.skipped_no_pose += 1
            return "no_pose"
        if (self.counters.frames - 1) % self.config.integrate_every != 0:
            self.counters.skipped_stride += 1
            return "stride"
        self.mapper.integrate(frame, T_map_camera)
        self.counters.integrated += 1
        return "integrated"

    def _feed_floor(self, frame: RgbdFrame) -> None:
        if self._averager is None or self._averager.intrinsics != frame.intrinsics:
            self._averager = FloorAverager(frame.intrinsics, self.config.floor_frames, config=self.config.floor)
        try:
            estimate = self._averager.add(frame.depth_mm)
        except FloorNotFoundError as error:
            self.counters.floor_failures += 1
            self.floor_error = error.reason
            self.floor_changed = True
            self._averager.reset()
            return
        if estimate is not None:
            self.floor = estimate
            self.mapper.floor = estimate
            self.floor_error = ""
            self.floor_changed = True

    # --- messages --------------------------------------------------------------------------------
    def grid_message(self, stamp_ns: int):
        return grid_to_msg(self.mapper.log_odds(), self.mapper.geometry, stamp_ns)

    def floor_message(self, stamp_ns: int):

        msg = m.FloorPlane()
        msg.timestamp.FromNanoseconds(int(stamp_ns))
        if self.floor is None:
            msg.valid = False
            msg.reason = self.floor_error or "floor not initialised yet"
            return msg
        f = self.floor
        msg.valid = True
        msg.normal_camera.x, msg.normal_camera.y, msg.normal_camera.z = (float(v) for v in f.normal_camera)
        msg.camera_height_m = f.camera_height_m
        msg.camera_pitch_rad = f.pitch_rad
        msg.camera_roll_rad = f.roll_rad
        q = quaternion_from_rotation(f.R_floor_camera)
        msg.r_floor_camera.x, msg.r_floor_camera.y, msg.r_floor_camera.z, msg.r_floor_camera.w = q
        msg.method = f.method
        return msg

    def status_message(self, stamp_ns: int):

        msg = m.PerceptionStatus()
        msg.timestamp.FromNanoseconds(int(stamp_ns))
        msg.mapping_enabled = self.mapping_enabled
        msg.pause_reason = self.pause_reason
        msg.frames_integrated = self.counters.integrated
        msg.known_cells = int((classify(self.mapper.log_odds()) != UNKNOWN).sum())
        msg.integrate_ms = float(self.mapper.stats.last_ms.get("total_ms", 0.0))
        return msg

    def stats(self) -> dict:
        return {"counters": vars(self.counters).copy(), "stage_ms": self.mapper.stats.mean_ms(),
                "last_ms": dict(self.mapper.stats.last_ms), "grid_growths": self.mapper.stats.grid_growths,
                "mapping_enabled": self.mapping_enabled, "pause_reason": self.pause_reason}


T_from_msg = transform_from_msg  # 4x4 transform of a bus Transform message


def pose_from_msg(topic_name: str, msg) -> np.ndarray:
    """T_map_camera of a ``sim/truth`` or ``slam/pose`` message."""
    return T_from_msg(msg.t_map_camera)


class PerceptionNode:
    """Bus adapter of :class:`PerceptionCore` (see the module docstring for topics)."""

    def __init__(self, node, config: PerceptionConfig | None = None) -> None:

        self.node = node
        self.core = PerceptionCore(config)
        self._lock = threading.Lock()
        # Latest frame and pose, stored by quick callbacks (a slot of one: never a queue).
        self._frame = None
        self._pose = None
        self.frame_arrived = threading.Event()
        self.pose_arrived = threading.Event()
        self.control_applied = threading.Event()
        self._last_seq = -1
        node.subscribe("camera/rgbd", self._on_frame)
        node.subscribe(self.core.config.pose_topic, self._on_pose)
        node.subscribe("perception/control", self._on_control)
        node.every(self.core.config.poll_period_s, self.poll, name="integrate")
        node.every(self.core.config.publish_period_s, self.publish_grid, name="publish_grid")

    def _on_frame(self, received) -> None:
        self._frame = received
        self.frame_arrived.set()

    def _on_pose(self, received) -> None:
        self._pose = received
        self.pose_arrived.set()

    def _on_control(self, received) -> None:
        with self._lock:
            self.core.apply_control(received.msg)
        self.control_applied.set()

    def poll(self) -> bool:
        """Integrate the newest frame if it is new; True when a frame was handled."""
        received = self._frame
        if received is None or received.seq == self._last_seq:
            return False
        self._last_seq = received.seq
        self.frame_arrived.clear()
        pose = self._pose
        T = pose_from_msg(pose.topic, pose.msg) if pose is not None else None
        frame = frame_from_msg(received.msg)
        with self._lock:
            self.core.on_frame(frame, T, pose.msg.timestamp.ToNanoseconds() if pose is not None else None)
            if self.core.floor_changed:
                self.core.floor_changed = False
                self.node.publish("perception/floor", self.core.floor_message(self.node.clock.now_ns()))
        return True

    def publish_grid(self) -> None:
        """Publish map/grid and perception/status now (the timer calls this every period)."""
        now = self.node.clock.now_ns()
        with self._lock:
            grid = self.core.grid_message(now)
            status = self.core.status_message(now)
        self.node.publish("map/grid", grid, now)
        self.node.publish("perception/status", status, now)

    def stats(self) -> dict:
        with self._lock:
            return {"bus": self.node.stats(), **self.core.stats()}


def run_perception_node(bus_config=None, config: PerceptionConfig | None = None, clock=None) -> None:
    """Entry point for ``sk8o node perception``: run until SIGINT/SIGTERM."""
    from bus.node import Bus, Node

    bus = Bus(bus_config)
    node = Node("perception", bus, clock)
    PerceptionNode(node, config)
    try:
        node.spin()
    finally:
        bus.close()
