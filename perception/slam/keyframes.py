"""Keyframes and the database used for relocalisation and loop detection.

A keyframe keeps its map points in its own camera frame, so moving the keyframe (pose-graph
correction) moves its points with it: nothing else has to be rewritten after a loop closes. Each
point is refined by the depth of every later frame that tracks against it (:meth:`Keyframe.set_points`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from common.geometry import invert_transform
from perception.slam.features import FrameFeatures


@dataclass
class Keyframe:
    index: int
    stamp_s: float
    T_map_kf: np.ndarray
    uv_px: np.ndarray  # (M, 2) keypoints that have depth
    descriptors: np.ndarray  # (M, 32)
    points_kf_m: np.ndarray  # (M, 3) in the keyframe's camera frame
    # Information of each point's position (1 / sigma^2, in units of the depth noise's k^-2): its
    # first depth reading gives 1 / z^4, each fused observation adds its own.
    information: np.ndarray = field(default_factory=lambda: np.zeros(0))
    _cache: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.information.shape[0] != self.points_kf_m.shape[0]:
            self.information = depth_information(self.points_kf_m[:, 2])

    def set_points(self, rows: np.ndarray, points_map_m: np.ndarray, information: np.ndarray) -> None:
        """Refined positions (given in the map frame) and their information for some of the points.

        A point read once carries that one frame's depth noise (8 cm at 4 m on a D455) into every
        pose tracked against it; the tracker averages later readings in and writes them back here.
        """
        T_kf_map = invert_transform(self.T_map_kf)
        self.points_kf_m[rows] = points_map_m @ T_kf_map[:3, :3].T + T_kf_map[:3, 3]
        self.information[rows] = information
        self._cache = None

    @classmethod
    def from_features(cls, index: int, stamp_s: float, T_map_kf: np.ndarray,
                      features: FrameFeatures) -> "Keyframe":
        keep = features.has_depth
        return cls(index, stamp_s, T_map_kf.copy(), features.uv_px[keep],
                   features.descriptors[keep], features.points_camera_m[keep])

    def points_map_m(self) -> np.ndarray:
        """The points in the map frame, recomputed only after the keyframe has moved (a loop).

        Tracking reads them twice a frame for each keyframe of the local map.
        """
        if self._cache is None or not np.array_equal(self._cache[0], self.T_map_kf):
            points = self.points_kf_m @ self.T_map_kf[:3, :3].T + self.T_map_kf[:3, 3]
            self._cache = (self.T_map_kf.copy(), points)
        return self._cache[1]


def depth_information(z_m: np.ndarray) -> np.ndarray:
    """1 / sigma^2 of a depth reading, up to the sensor's constant: stereo depth noise grows as z^2."""
    return 1.0 / np.maximum(z_m, 0.1) ** 4


@dataclass
class KeyframeDatabase:
    """All keyframes of the map, plus a stacked sample of their descriptors for similarity votes."""

    sample_per_keyframe: int = 300
    keyframes: list[Keyframe] = field(default_factory=list)
    _sample_desc: list[np.ndarray] = field(default_factory=list)
    _stack: np.ndarray | None = None
    _owner: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.keyframes)

    def add(self, keyframe: Keyframe) -> None:
        if keyframe.index != len(self.keyframes):
            raise ValueError(f"keyframe index {keyframe.index} out of order ({len(self.keyframes)} held)")
        self.keyframes.append(keyframe)
        n = keyframe.descriptors.shape[0]
        step = max(1, n // self.sample_per_keyframe)
        self._sample_desc.append(keyframe.descriptors[::step][: self.sample_per_keyframe])
        self._stack = None

    def clear(self) -> None:
        self.keyframes.clear()
        self._sample_desc.clear()
        self._stack = None

    def similarity_votes(self, descriptors: np.ndarray, max_distance: int = 40) -> np.ndarray:
        """Per keyframe, how many of the query descriptors find a close twin among its sample."""
        if not self.keyframes or descriptors.shape[0] == 0:
            return np.zeros(len(self.keyframes), dtype=np.int64)
        if self._stack is None or self._owner is None:  # the two are made together
            self._stack = np.vstack(self._sample_desc)
            self._owner = np.concatenate([np.full(d.shape[0], k) for k, d in enumerate(self._sample_desc)])
        matcher = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=False)
        matches = matcher.match(descriptors, self._stack)
        train = np.array([m.trainIdx for m in matches if m.distance <= max_distance], dtype=np.int64)
        return np.bincount(self._owner[train], minlength=len(self.keyframes)) if train.size else \
            np.zeros(len(self.keyframes), dtype=np.int64)
