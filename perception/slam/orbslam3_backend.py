"""ORB-SLAM3 (RGB-D) behind the sk8o tracker interface, through the optional ``pyorbslam3`` package.

ORB-SLAM3 and its binding are GPL-3: installing the ``[orbslam3]`` extra and running this backend
makes the combined program subject to the GPL. The package is imported only when this backend is
chosen. The vocabulary path comes from configuration and is never downloaded; build one from
frames with ``sk8o slam-vocab``.

Config keys: ``vocabulary`` (path, required), ``settings`` (an ORB-SLAM3 YAML; written from the
intrinsics when absent), ``n_features`` (2000), ``scale_factor`` (1.2), ``n_levels`` (8),
``baseline_m`` (0.095, the D455's), ``th_depth`` (40 baselines: the near/far point limit).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from common.camera import Intrinsics
from common.geometry import invert_transform
from perception.slam.types import (
    SlamBackendUnavailable,
    SlamInputError,
    TrackingState,
    TrackQuality,
    TrackResult,
    validate_frame,
)

KNOWN_KEYS = {"vocabulary", "settings", "n_features", "scale_factor", "n_levels", "baseline_m",
              "th_depth", "fps"}


def settings_yaml(intrinsics: Intrinsics, n_features: int = 2000, scale_factor: float = 1.2,
                  n_levels: int = 8, baseline_m: float = 0.095, th_depth: float = 40.0,
                  fps: float = 15.0) -> str:
    """ORB-SLAM3 settings (file version 1.0) for a rectified RGB-D camera with depth in metres."""
    i = intrinsics
    return f"""%YAML:1.0
File.version: "1.0"
Camera.type: "PinHole"
Camera1.fx: {i.fx:.6f}
Camera1.fy: {i.fy:.6f}
Camera1.cx: {i.cx:.6f}
Camera1.cy: {i.cy:.6f}
Camera1.k1: 0.0
Camera1.k2: 0.0
Camera1.p1: 0.0
Camera1.p2: 0.0
Camera.width: {i.width}
Camera.height: {i.height}
Camera.fps: {int(round(fps))}
Camera.RGB: 1
Stereo.ThDepth: {th_depth:.1f}
Stereo.b: {baseline_m:.4f}
RGBD.DepthMapFactor: 1.0
ORBextractor.nFeatures: {n_features}
ORBextractor.scaleFactor: {scale_factor:.3f}
ORBextractor.nLevels: {n_levels}
ORBextractor.iniThFAST: 20
ORBextractor.minThFAST: 7
Viewer.KeyFrameSize: 0.05
Viewer.KeyFrameLineWidth: 1.0
Viewer.GraphLineWidth: 0.9
Viewer.PointSize: 2.0
Viewer.CameraSize: 0.08
Viewer.CameraLineWidth: 3.0
Viewer.ViewpointX: 0.0
Viewer.ViewpointY: -0.7
Viewer.ViewpointZ: -1.8
Viewer.ViewpointF: 500.0
"""


def _import_pyorbslam3():
    try:
        import pyorbslam3  # noqa: PLC0415 - GPL-3, optional: imported only when chosen
    except ImportError as exc:
        raise SlamBackendUnavailable(
            "the 'orbslam3' backend needs the optional package pyorbslam3 (GPL-3): "
            "pip install 'sk8o[orbslam3]', or choose the default backend 'orb'") from exc
    return pyorbslam3


class OrbSlam3Tracker:
    """Tracker protocol on ORB-SLAM3 RGB-D. ORB-SLAM3's world frame is its first camera frame."""

    name = "orbslam3"

    def __init__(self, intrinsics: Intrinsics, config: dict[str, Any]) -> None:
        unknown = sorted(set(config) - KNOWN_KEYS)
        if unknown:
            raise ValueError(f"unknown ORB-SLAM3 setting(s) {unknown}; known: {sorted(KNOWN_KEYS)}")
        vocabulary = config.get("vocabulary")
        if not vocabulary:
            raise SlamBackendUnavailable(
                "the 'orbslam3' backend needs 'vocabulary: PATH' in its config (sk8o never downloads "
                "one); build it from frames with 'sk8o slam-vocab lab:spin_30dps -o orbvoc.txt'")
        if not Path(vocabulary).is_file():
            raise SlamBackendUnavailable(f"ORB vocabulary {vocabulary} does not exist; build it with "
                                         "'sk8o slam-vocab SEQUENCE -o PATH'")
        self._pos = _import_pyorbslam3()
        self.intrinsics = intrinsics
        self._vocabulary = str(vocabulary)
        self._tmp = None
        settings = config.get("settings")
        if not settings:
            self._tmp = tempfile.TemporaryDirectory(prefix="sk8o-orbslam3-")
            settings = str(Path(self._tmp.name) / "rgbd.yaml")
            Path(settings).write_text(settings_yaml(
                intrinsics, int(config.get("n_features", 2000)), float(config.get("scale_factor", 1.2)),
                int(config.get("n_levels", 8)), float(config.get("baseline_m", 0.095)),
                float(config.get("th_depth", 40.0)), float(config.get("fps", 15.0))))
        self._settings = str(settings)
        self._slam = self._pos.Slam(self._vocabulary, self._settings, self._pos.Sensor.RGBD, use_viewer=False)
        self._was_lost = False
        self._had_pose = False
        self._T_last = np.eye(4)

    def track(self, colour_rgb: np.ndarray, depth_m: np.ndarray, stamp_s: float) -> TrackResult:
        validate_frame(colour_rgb, depth_m)
        if colour_rgb.shape[:2] != (self.intrinsics.height, self.intrinsics.width):
            raise SlamInputError(f"frame is {colour_rgb.shape[1]}x{colour_rgb.shape[0]}, settings are for "
                                 f"{self.intrinsics.width}x{self.intrinsics.height}")
        depth = np.ascontiguousarray(np.nan_to_num(depth_m, nan=0.0), dtype=np.float32)
        result = self._slam.track_rgbd(np.ascontiguousarray(colour_rgb), depth, float(stamp_s))
        S = self._pos.TrackingState
        n = int(result.num_tracked_points)
        quality = TrackQuality(inliers=n, matches=n)
        loop = bool(self._slam.map_changed())
        if result.state in (S.OK, S.OK_KLT) and result.pose_wc is not None:
            T = np.asarray(result.pose_wc, dtype=np.float64)
            state = TrackingState.RELOCALISED if self._was_lost else TrackingState.OK
            self._was_lost = False
            self._had_pose = True
            self._T_last = T
            return TrackResult(state, T.copy(), quality, "loop closed" if loop else "", stamp_s,
                               loop_closed=loop)
        reason = f"ORB-SLAM3 state {result.state.name}"
        if not self._had_pose:
            return TrackResult(TrackingState.INITIALISING, self._T_last.copy(), quality, reason, stamp_s)
        # RECENTLY_LOST still carries an extrapolated pose; the robot must not drive on it.
        self._was_lost = True
        return TrackResult(TrackingState.LOST, self._T_last.copy(), quality, reason, stamp_s)

    def reset(self) -> None:
        self._slam.reset()
        self._was_lost = False
        self._had_pose = False
        self._T_last = np.eye(4)

    def close(self) -> None:
        """Stop ORB-SLAM3's threads; the tracker cannot be used afterwards."""
        if not self._slam.is_shutdown():
            self._slam.shutdown()
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    @staticmethod
    def T_map_camera_from_cw(T_cw: np.ndarray) -> np.ndarray:
        """ORB-SLAM3's Tcw (world -> camera) as a camera pose in the map."""
        return invert_transform(T_cw)
