"""The perception behaviour as plain method calls: frames + map-frame poses -> floor, grid, status.

``PerceptionCore`` has no bus and no clock reads: it is what the tests drive, and what both the
perception node (``perception/node.py``, the bus adapter) and the lockstep pipeline
(``perception/pipeline.py``) wrap. With ``integrate_beside=True`` (the lockstep simulator) a frame's
integration runs on a worker thread while the caller goes on, and anything that reads or changes the
map waits for it first, so the grid is exactly what a serial run builds. ``apply_control`` is the one
switch for ``perception/control``: PAUSE_MAPPING / RESUME_MAPPING (with a reason), INIT_FLOOR
(re-estimate the floor from the next frames), RESET_MAP, CLEAR_REGION (forget a disc of cells).
"""

from __future__ import annotations

import math
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import RgbdFrame
from common.geometry import quaternion_from_rotation
from common.gridmap import UNKNOWN, classify, grid_to_msg
from perception.floor import FloorAverager, FloorConfig, FloorEstimate, FloorNotFoundError
from perception.mapping import Mapper, MapperConfig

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

    def __init__(self, config: PerceptionConfig | None = None, integrate_beside: bool = False) -> None:
        self.config = config or PerceptionConfig()
        self._mapper = Mapper(self.config.mapper)
        self._worker = ThreadPoolExecutor(1, thread_name_prefix="mapping") if integrate_beside else None
        self._pending: Future | None = None
        self.counters = PerceptionCounters()
        self.mapping_enabled = True
        self.pause_reason = ""
        self.floor: FloorEstimate | None = None
        self.floor_error = ""
        self.floor_changed = False
        self._averager: FloorAverager | None = None

    @property
    def mapper(self) -> Mapper:
        """The mapper, once the integration in flight (if any) has finished."""
        self._settle()
        return self._mapper

    def _settle(self) -> None:
        pending, self._pending = self._pending, None
        if pending is not None:
            pending.result()  # an integration's exception surfaces here, in the caller's thread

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
        self._settle()
        self._mapper = Mapper(self.config.mapper, floor=self.floor)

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
        mapper = self.mapper  # the previous frame's integration first: frames go in in order
        if self._worker is not None:
            self._pending = self._worker.submit(mapper.integrate, frame, np.array(T_map_camera, dtype=float))
        else:
            mapper.integrate(frame, T_map_camera)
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


__all__ = ["MAX_CLEAR_RADIUS_M", "POSE_TOPICS", "PerceptionConfig", "PerceptionCore", "PerceptionCounters"]
