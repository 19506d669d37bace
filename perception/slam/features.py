"""ORB features with depth, and the two ways of matching them (guided by a pose, or brute force).

Guided matching is the hot path: map points projected with the predicted pose only compete with
keypoints near their projection, which costs a k-d tree query and a popcount instead of a full
2000 x 2000 Hamming matrix (measured about 15 ms here).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial import cKDTree

from common.camera import Intrinsics
from perception.slam.orb_levels import LevelwiseOrb

# Bits set in every byte value: Hamming distance of packed descriptors by table look-up.
_POPCOUNT_U8 = np.array([bin(v).count("1") for v in range(256)], dtype=np.uint8)


@dataclass(frozen=True)
class OrbParams:
    """ORB extractor settings; defaults are the thesis' ORB-SLAM2 values."""

    n_features: int = 2000
    scale_factor: float = 1.2
    n_levels: int = 8
    fast_threshold: int = 20
    # Pyramid levels extracted at once (perception/slam/orb_levels.py); the features are the same for
    # any count, only the time changes.
    threads: int = 2
    min_depth_m: float = 0.3
    max_depth_m: float = 8.0


@dataclass
class FrameFeatures:
    """Keypoints of one image with their descriptors and (where depth is valid) camera 3-D points."""

    uv_px: np.ndarray  # (N, 2) float32 pixel coordinates as detected
    descriptors: np.ndarray  # (N, 32) uint8
    points_camera_m: np.ndarray  # (N, 3) float64, NaN where depth is missing
    has_depth: np.ndarray  # (N,) bool
    octave: np.ndarray  # (N,) pyramid level each keypoint was found at
    uv_undistorted_px: np.ndarray  # (N, 2) the keypoints as a distortion-free pinhole would see them
    _tree: cKDTree | None = None

    @property
    def count(self) -> int:
        return int(self.uv_px.shape[0])

    @property
    def tree(self) -> cKDTree:
        """k-d tree over the keypoints, built on first use."""
        if self._tree is None:
            self._tree = cKDTree(self.uv_px, balanced_tree=False)  # sliding midpoint: quicker to build
        return self._tree


class OrbExtractor:
    """Detects ORB keypoints and lifts those with valid depth to camera-frame 3-D points."""

    def __init__(self, intrinsics: Intrinsics, params: OrbParams = OrbParams()) -> None:
        self.intrinsics = intrinsics
        self.params = params
        self._orb = LevelwiseOrb(params.n_features, params.scale_factor, params.n_levels, params.fast_threshold,
                                 threads=params.threads)
        self._K = intrinsics.K
        self._dist = np.asarray(intrinsics.distortion, dtype=np.float64)
        self._distorted = bool(np.any(self._dist != 0.0))

    def extract(self, grey: np.ndarray, depth_m: np.ndarray) -> FrameFeatures:
        uv, octave, descriptors = self._orb.detect_and_compute(grey)
        if uv.shape[0] == 0:
            return FrameFeatures(np.zeros((0, 2), np.float32), np.zeros((0, 32), np.uint8),
                                 np.zeros((0, 3)), np.zeros(0, bool), np.zeros(0, np.int32),
                                 np.zeros((0, 2)))
        z = sample_depth_m(depth_m, uv)
        has_depth = np.isfinite(z) & (z >= self.params.min_depth_m) & (z <= self.params.max_depth_m)
        xy = self.normalised(uv)
        points = np.full((uv.shape[0], 3), np.nan)
        points[has_depth, 0] = xy[has_depth, 0] * z[has_depth]
        points[has_depth, 1] = xy[has_depth, 1] * z[has_depth]
        points[has_depth, 2] = z[has_depth]
        K = self._K
        uv_undistorted = np.column_stack((xy[:, 0] * K[0, 0] + K[0, 2], xy[:, 1] * K[1, 1] + K[1, 2]))
        return FrameFeatures(uv, descriptors, points, has_depth, octave, uv_undistorted)

    def normalised(self, uv_px: np.ndarray) -> np.ndarray:
        """Pixel coordinates to undistorted normalised image coordinates (x/z, y/z)."""
        if self._distorted:
            return cv2.undistortPoints(uv_px.reshape(-1, 1, 2).astype(np.float64), self._K,
                                       self._dist).reshape(-1, 2)
        i = self.intrinsics
        return np.column_stack(((uv_px[:, 0] - i.cx) / i.fx, (uv_px[:, 1] - i.cy) / i.fy))


def sample_depth_m(depth_m: np.ndarray, uv_px: np.ndarray, max_step: float = 0.05) -> np.ndarray:
    """Depth at sub-pixel keypoints: bilinear in inverse depth (exact on planes), NaN at edges.

    Rounding to the nearest pixel costs centimetres on the far floor, where depth changes fast
    from row to row; where the four neighbours disagree by more than ``max_step`` (relative) the
    keypoint sits on a depth edge and gets no depth at all.
    """
    h, w = depth_m.shape
    u = np.clip(uv_px[:, 0].astype(np.float64), 0, w - 1.001)
    v = np.clip(uv_px[:, 1].astype(np.float64), 0, h - 1.001)
    c0 = u.astype(np.int64)  # u, v >= 0, so truncation is the floor
    r0 = v.astype(np.int64)
    fu = u - c0
    fv = v - r0
    top_left = r0 * w + c0
    quad = depth_m.ravel()[np.stack((top_left, top_left + 1, top_left + w, top_left + w + 1), axis=1)]
    quad = quad.astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        gu, gv = 1.0 - fu, 1.0 - fv
        inverse = gu * gv / quad[:, 0] + fu * gv / quad[:, 1] + gu * fv / quad[:, 2] + fu * fv / quad[:, 3]
        z = 1.0 / inverse
        nearest = quad.min(axis=1)
        spread = (quad.max(axis=1) - nearest) / nearest
    bad = ~(nearest > 0) | ~np.isfinite(quad).all(axis=1) | ~(spread <= max_step)
    z[bad] = np.nan
    return z


def hamming(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamming distances between packed descriptors, broadcasting over leading axes.

    Descriptors are compared as 64-bit words with numpy's popcount, about 3x faster than a byte
    look-up table on the matching hot path.
    """
    if a.shape[-1] % 8 == 0 and b.shape[-1] % 8 == 0:
        wa = np.ascontiguousarray(a).view(np.uint64)
        wb = np.ascontiguousarray(b).view(np.uint64)
        return np.bitwise_count(np.bitwise_xor(wa, wb)).sum(axis=-1, dtype=np.int32)
    return _POPCOUNT_U8[np.bitwise_xor(a, b)].sum(axis=-1, dtype=np.int32)


@dataclass(frozen=True)
class Matches:
    """Index pairs (query into the map side, train into the frame side) and their distances."""

    query: np.ndarray
    train: np.ndarray
    distance: np.ndarray

    @property
    def count(self) -> int:
        return int(self.query.shape[0])


def _unique_train(query: np.ndarray, train: np.ndarray, dist: np.ndarray) -> Matches:
    """Keep, for every frame keypoint claimed more than once, the closest claim only."""
    order = np.lexsort((dist, train))
    query, train, dist = query[order], train[order], dist[order]
    first = np.ones(train.shape[0], dtype=bool)
    first[1:] = train[1:] != train[:-1]
    return Matches(query[first], train[first], dist[first])


def guided_match(projected_uv_px: np.ndarray, map_descriptors: np.ndarray, frame: FrameFeatures,
                 radius_px: float, max_distance: int = 64, ratio: float = 0.9,
                 candidates: int = 6) -> Matches:
    """Match projected map points to the frame's keypoints within ``radius_px`` of the projection."""
    empty = Matches(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int32))
    if projected_uv_px.shape[0] == 0 or frame.count == 0:
        return empty
    k = min(candidates, frame.count)
    _, idx = frame.tree.query(projected_uv_px, k=k, distance_upper_bound=radius_px)
    idx = idx.reshape(projected_uv_px.shape[0], k)
    valid = idx < frame.count
    safe = np.where(valid, idx, 0)
    dist = hamming(map_descriptors[:, None, :], frame.descriptors[safe])  # (M, k)
    dist[~valid] = 10_000
    rows = np.arange(dist.shape[0])
    first = np.argmin(dist, axis=1)  # the first of equals, as a stable sort would put it
    best = dist[rows, first]
    best_idx = safe[rows, first]
    if k > 1:
        dist[rows, first] = 10_000
        second = dist.min(axis=1)
    else:
        second = np.full_like(best, 10_000)
    keep = (best <= max_distance) & (best < ratio * second)
    query = np.flatnonzero(keep)
    return _unique_train(query, best_idx[keep].astype(np.int64), best[keep])


_BF = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=False)


def brute_force_match(query_descriptors: np.ndarray, train_descriptors: np.ndarray,
                      max_distance: int = 64, ratio: float = 0.8) -> Matches:
    """Pose-free matching with Lowe's ratio test, for relocalisation and loop checks."""
    empty = Matches(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int32))
    if query_descriptors.shape[0] < 2 or train_descriptors.shape[0] < 2:
        return empty
    pairs = _BF.knnMatch(query_descriptors, train_descriptors, k=2)
    rows = [(p[0].queryIdx, p[0].trainIdx, p[0].distance, p[1].distance) for p in pairs if len(p) == 2]
    if not rows:
        return empty
    arr = np.array(rows, dtype=np.float64)
    keep = (arr[:, 2] <= max_distance) & (arr[:, 2] < ratio * arr[:, 3])
    arr = arr[keep]
    return _unique_train(arr[:, 0].astype(np.int64), arr[:, 1].astype(np.int64),
                         arr[:, 2].astype(np.int32))
