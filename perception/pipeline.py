"""The perception process in one object: pose (SLAM or ground truth), floor, mapping.

Frames go in; `slam/pose`, `slam/tracking` and `perception/floor` messages come out, and the grid
is ready for `map/grid` at any time. SLAM tracks in its own frame (the first camera); once the floor
is known, poses are turned into the floor-aligned map frame, and only then is anything mapped, so the
grid never holds points placed with a tilted frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from common.camera import RgbdFrame
from perception.core import PerceptionConfig, PerceptionCore
from perception.floor_anchor import FloorAnchor
from perception.slam import RateEstimator, SlamCore
from perception.slam.messages import pose_message, slam_tracking_message, tracking_message

POSE_SOURCES = ("slam", "truth")


@dataclass
class FrameOutputs:
    pose: m.SlamPose | None
    tracking: m.TrackingStatus
    tracking_changed: bool
    floor: m.FloorPlane | None


class PerceptionPipeline:
    def __init__(self, pose_source: str = "slam", config: PerceptionConfig | None = None,
                 slam_backend: str = "orb", slam_config: dict | None = None,
                 integrate_beside: bool = False) -> None:
        """``integrate_beside``: map each frame on a worker thread while the caller goes on
        (``PerceptionCore``); the grid is the same either way."""
        if pose_source not in POSE_SOURCES:
            raise ValueError(f"pose source must be one of {POSE_SOURCES}, got {pose_source!r}")
        self.pose_source = pose_source
        self.core = PerceptionCore(config, integrate_beside=integrate_beside)
        self.slam = SlamCore(slam_backend, slam_config) if pose_source == "slam" else None
        self.truth_rates = RateEstimator()
        self.anchor = FloorAnchor() if pose_source == "slam" else None
        self.aligned = False
        self.map_id = "lockstep"  # one SLAM session per run; a fixed name keeps runs byte-identical
        self._last_state: int | None = None

    def control(self, msg: m.PerceptionControl) -> None:
        """A ``perception/control`` request: ``PerceptionCore.apply_control``, the one switch."""
        self.core.apply_control(msg)

    def process(self, frame: RgbdFrame, T_map_camera_truth: np.ndarray | None = None) -> FrameOutputs:
        stamp = frame.stamp_ns
        if self.slam is not None:
            out = self.slam.process(frame)
            tracking = slam_tracking_message(out, self.slam.backend)
            T = out.T_map_camera if out.state.has_pose else None
            if T is not None and self.aligned:
                if self.anchor is None:  # made together with self.slam
                    raise RuntimeError("a SLAM pose source without its floor anchor")
                T = self.anchor.correct(frame, T)
            rates = out.rates
        else:
            if T_map_camera_truth is None:
                raise ValueError("pose source 'truth' needs the true camera pose")
            tracking = tracking_message(m.TrackingStatus.OK, stamp, "truth")
            T = T_map_camera_truth
            rates = self.truth_rates.update(stamp * 1e-9, T)
        state = tracking.state
        usable = T is not None and (self.aligned or self.slam is None)
        pose = pose_message(T, stamp, rates, self.pose_source, self.map_id) if usable and T is not None else None
        self.core.on_frame(frame, T if usable else None, stamp)
        floor = None
        if self.core.floor_changed:
            self.core.floor_changed = False
            floor = self.core.floor_message(stamp)
            if self.core.floor is not None and self.slam is not None and not self.aligned:
                # SLAM's frame is the first camera's; the robot stood still while the floor was fitted.
                self.slam.set_floor_alignment(self.core.floor.T_map_camera)
                self.aligned = True
        changed = state != self._last_state
        self._last_state = state
        return FrameOutputs(pose, tracking, changed, floor)
