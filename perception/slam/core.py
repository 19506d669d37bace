"""The SLAM tracker behind ``slam/pose`` and ``slam/tracking``, with no bus in sight.

``SlamCore.process(frame)`` runs the chosen tracker on one RGB-D frame and returns the pose in
the floor-aligned map frame, the 2-D robot pose, the yaw/pitch/roll rates and the tracking state
with its reason. Every failure inside the tracker becomes ``lost`` (the robot stops) with the
error text as the reason; nothing is raised to the node. The messages themselves are built in
``perception/slam/messages.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from common.camera import Intrinsics, RgbdFrame
from common.geometry import R_BODY_OPTICAL, make_transform, pose2d_from_camera
from perception.slam.factory import make_tracker
from perception.slam.rates import ZERO_RATES, AngularRates, RateEstimator
from perception.slam.types import SlamInputError, Tracker, TrackingState, TrackQuality

# Until the floor is known the map is the first camera's frame turned to x forward, z up.
T_MAP_SLAM_LEVEL = make_transform(R_BODY_OPTICAL, (0.0, 0.0, 0.0))


@dataclass(frozen=True)
class SlamOutput:
    stamp_ns: int
    state: TrackingState
    T_map_camera: np.ndarray  # floor-aligned map frame (last good pose when the state has none)
    pose2d: tuple[float, float, float]  # x m, y m, yaw rad
    rates: AngularRates
    quality: TrackQuality
    reason: str
    state_changed: bool
    keyframe_added: bool = False
    loop_closed: bool = False


class SlamCore:
    """One tracker plus the frame and rate book-keeping the node needs."""

    def __init__(self, backend: str = "orb", config: dict[str, Any] | None = None,
                 T_map_slam: np.ndarray = T_MAP_SLAM_LEVEL) -> None:
        self.backend = backend
        self.config = dict(config or {})
        self.T_map_slam = np.asarray(T_map_slam, dtype=np.float64)
        self.rates = RateEstimator()
        self.errors = 0
        self._tracker: Tracker | None = None
        self._intrinsics: Intrinsics | None = None
        self._state: TrackingState | None = None
        self._T_map_camera = self.T_map_slam.copy()

    @property
    def tracker(self) -> Tracker | None:
        return self._tracker

    def set_floor_alignment(self, T_map_slam: np.ndarray) -> None:
        """Floor-aligned map <- tracker map, from the floor plane (perception/floor)."""
        self.T_map_slam = np.asarray(T_map_slam, dtype=np.float64)

    def reset(self) -> None:
        if self._tracker is not None:
            self._tracker.reset()
        self.rates.reset()
        self._state = None

    def process(self, frame: RgbdFrame) -> SlamOutput:
        stamp_s = frame.stamp_ns * 1e-9
        try:
            tracker = self._tracker_for(frame.intrinsics)
            result = tracker.track(frame.colour, frame.depth_m, stamp_s)
            state, quality, reason = result.state, result.quality, result.reason
            T_slam_camera = result.T_map_camera
            keyframe, loop = result.keyframe_added, result.loop_closed
        except SlamInputError as exc:
            state, quality, reason, T_slam_camera = self._failed_state(), TrackQuality(), f"bad frame: {exc}", None
            keyframe = loop = False
        except Exception as exc:  # a backend fault must stop the robot, not the node
            self.errors += 1
            state, quality, T_slam_camera = self._failed_state(), TrackQuality(), None
            reason = f"tracker error {type(exc).__name__}: {exc}"
            keyframe = loop = False
        if state.has_pose and T_slam_camera is not None:
            self._T_map_camera = self.T_map_slam @ T_slam_camera
            rates = self.rates.update(stamp_s, self._T_map_camera)
        else:
            self.rates.reset()
            rates = ZERO_RATES
        changed = state is not self._state
        self._state = state
        return SlamOutput(frame.stamp_ns, state, self._T_map_camera.copy(),
                          pose2d_from_camera(self._T_map_camera), rates, quality, reason, changed,
                          keyframe, loop)

    def _failed_state(self) -> TrackingState:
        if self._state is None or self._state is TrackingState.INITIALISING:
            return TrackingState.INITIALISING
        return TrackingState.LOST

    def _tracker_for(self, intrinsics: Intrinsics) -> Tracker:
        """The tracker for this camera; a new camera model restarts the map (and says so once)."""
        previous = self._intrinsics
        if self._tracker is not None and intrinsics == previous:
            return self._tracker
        self._tracker = make_tracker(self.backend, self.config, intrinsics=intrinsics)
        self._intrinsics = intrinsics
        if previous is not None:
            raise SlamInputError(f"camera intrinsics changed ({previous.width}x{previous.height} -> "
                                 f"{intrinsics.width}x{intrinsics.height}); the map was restarted")
        return self._tracker
