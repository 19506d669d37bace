"""The tracker contract every SLAM backend fulfils, so the perception node does not care which runs.

A tracker works in its own map frame: the first camera pose it accepts is the identity (as in
ORB-SLAM). ``T_map_camera`` maps camera optical coordinates (x right, y down, z forward) into that
frame. The floor-aligned map (docs/architecture.md, Frames and units) is made on top of this by the perception node.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np


class TrackingState(str, enum.Enum):
    """What the robot may do with the pose: only ``ok`` and ``relocalised`` carry a usable pose."""

    INITIALISING = "initialising"
    OK = "ok"
    LOST = "lost"
    RELOCALISED = "relocalised"

    @property
    def has_pose(self) -> bool:
        return self in (TrackingState.OK, TrackingState.RELOCALISED)


class SlamInputError(ValueError):
    """A frame the tracker cannot use at all (wrong shape, dtype or mismatched sizes)."""


class SlamBackendUnavailable(RuntimeError):
    """A backend was chosen that cannot run here (missing package, vocabulary or settings)."""


@dataclass(frozen=True)
class TrackQuality:
    """How well the frame was tracked: PnP inliers among the tentative 2-D/3-D matches."""

    inliers: int = 0
    matches: int = 0
    features: int = 0


@dataclass(frozen=True)
class TrackResult:
    """One frame's answer. ``T_map_camera`` is the last good pose when the state has no pose."""

    state: TrackingState
    T_map_camera: np.ndarray
    quality: TrackQuality
    reason: str = ""
    stamp_s: float = 0.0
    keyframe_added: bool = False
    loop_closed: bool = False


@runtime_checkable
class Tracker(Protocol):
    """An RGB-D visual tracker: colour RGB uint8 (H, W, 3), depth metres float32 (H, W)."""

    def track(self, colour_rgb: np.ndarray, depth_m: np.ndarray, stamp_s: float) -> TrackResult: ...

    def reset(self) -> None: ...


def validate_frame(colour_rgb: np.ndarray, depth_m: np.ndarray) -> None:
    """Raise :class:`SlamInputError` for frames no backend can interpret."""
    if not isinstance(colour_rgb, np.ndarray) or not isinstance(depth_m, np.ndarray):
        raise SlamInputError("colour and depth must be numpy arrays")
    if colour_rgb.dtype != np.uint8 or colour_rgb.ndim != 3 or colour_rgb.shape[2] != 3:
        raise SlamInputError(
            f"colour must be uint8 (H, W, 3) RGB, got {colour_rgb.dtype} {colour_rgb.shape}")
    if depth_m.ndim != 2 or not np.issubdtype(depth_m.dtype, np.floating):
        raise SlamInputError(f"depth must be float metres (H, W), got {depth_m.dtype} {depth_m.shape}")
    if colour_rgb.shape[:2] != depth_m.shape:
        raise SlamInputError(
            f"colour {colour_rgb.shape[1]}x{colour_rgb.shape[0]} and depth "
            f"{depth_m.shape[1]}x{depth_m.shape[0]} differ in size; align depth to colour first")
