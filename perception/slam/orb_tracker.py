"""The default RGB-D tracker, built on OpenCV: ORB + depth map points, PnP against a local map.

Per frame: ORB features; map points of the recent keyframes projected with the constant-velocity
prediction and matched near their projection; PnP RANSAC + refinement; the inliers' depth averaged
into their map points; a keyframe when the view has moved on. When too few inliers remain the
tracker says ``lost`` (the robot stops) and then tries every frame to relocalise against the
keyframe database. New keyframes are checked against old ones for a loop; a verified loop adds an
edge to the pose graph, which is re-solved.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from common.camera import D455_DEPTH_SIGMA_PER_M2, Intrinsics
from common.geometry import invert_transform
from perception.slam.features import FrameFeatures, Matches, OrbExtractor, OrbParams, brute_force_match, guided_match
from perception.slam.keyframes import Keyframe, KeyframeDatabase, depth_information
from perception.slam.pnp import PnpResult, project_px, solve_pnp
from perception.slam.posegraph import Edge, optimise_pose_graph
from perception.slam.types import SlamInputError, TrackingState, TrackQuality, TrackResult, validate_frame

_NO_QUALITY = TrackQuality()  # frozen, so one shared instance is safe as a default


@dataclass(frozen=True)
class OrbTrackerConfig:
    """Thresholds of the default tracker. Pixel values are for 640 px wide images and scale."""

    orb: OrbParams = field(default_factory=OrbParams)
    min_features: int = 80
    min_depth_fraction: float = 0.02
    min_map_points: int = 80
    min_inliers: int = 30
    reprojection_px: float = 3.0
    ransac_iterations: int = 150
    search_radius_px: float = 15.0
    local_keyframes: int = 5
    keyframe_translation_m: float = 0.3
    keyframe_rotation_deg: float = 10.0
    keyframe_min_inliers: int = 200
    relocalisation_candidates: int = 4
    relocalisation_min_inliers: int = 40
    loop_closure: bool = True
    loop_min_keyframe_gap: int = 15
    loop_candidates: int = 3
    loop_min_votes: int = 12
    loop_vote_ratio: float = 1.5  # a candidate must stand out this much over the median old keyframe
    loop_min_inliers: int = 60
    loop_max_correction_m: float = 1.0
    loop_weight: float = 1.0
    # Map points average the depth of every frame whose PnP keeps them as inliers (OrbTracker._fuse);
    # a reading further than fusion_gate_sigmas from the point (in the two readings' combined
    # sigma, depth_sigma_per_m2 * z^2 each) is left out as a mismatch or an occlusion.
    fuse_map_points: bool = True
    depth_sigma_per_m2: float = D455_DEPTH_SIGMA_PER_M2
    fusion_gate_sigmas: float = 3.0
    # Frames are taken as rectified (the simulator renders an ideal pinhole); set True for a stream
    # whose pixels still carry the intrinsics' lens distortion.
    undistort: bool = False

    @classmethod
    def from_mapping(cls, values: dict) -> "OrbTrackerConfig":
        """Build from a plain config mapping, refusing unknown keys by name."""
        values = dict(values or {})
        orb_values = values.pop("orb", {}) or {}
        known = set(cls.__dataclass_fields__) - {"orb"}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown ORB tracker setting(s) {unknown}; known: {sorted(known)}")
        unknown_orb = sorted(set(orb_values) - set(OrbParams.__dataclass_fields__))
        if unknown_orb:
            raise ValueError(f"unknown ORB setting(s) {unknown_orb}; known: "
                             f"{sorted(OrbParams.__dataclass_fields__)}")
        return cls(orb=OrbParams(**orb_values), **values)


@dataclass(frozen=True)
class _MapInliers:
    """The PnP inliers of a local-map solve: keyframe and row of each map point, its keypoint, and
    the point's map position and information as matched."""

    keyframe: np.ndarray
    row: np.ndarray
    keypoint: np.ndarray
    points_map_m: np.ndarray
    information: np.ndarray


# The points one frame fused, by keypoint: (keypoint index, map position, information).
_Fused = tuple[np.ndarray, np.ndarray, np.ndarray]


def _rotation_angle_deg(R: np.ndarray) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))))


class OrbTracker:
    """Tracker protocol implementation on OpenCV ORB (see module docstring)."""

    name = "orb"

    def __init__(self, intrinsics: Intrinsics, config: OrbTrackerConfig = OrbTrackerConfig()) -> None:
        self.intrinsics = intrinsics
        self.config = config
        if not config.undistort:
            intrinsics = dataclasses.replace(intrinsics, distortion=(0.0,) * 5)
        self.intrinsics = intrinsics
        self._extractor = OrbExtractor(intrinsics, config.orb)
        self._K = intrinsics.K
        self._dist = np.asarray(intrinsics.distortion, dtype=np.float64)
        scale = intrinsics.width / 640.0
        self._reproj_px = config.reprojection_px * max(scale, 0.5)
        self._radius_px = config.search_radius_px * max(scale, 0.5)
        self.reset()

    # ---------------------------------------------------------------- public

    def reset(self) -> None:
        """Forget the map: the next usable frame starts a new one at the identity."""
        self.db = KeyframeDatabase()
        self.edges: list[Edge] = []
        self._T_last = np.eye(4)
        self._velocity = np.eye(4)
        self._lost = False
        self._recent: list[int] = []
        self._ref = -1
        self._last_loop_kf = -10**9
        self.loop_closures: list[tuple[int, int, float]] = []  # (old kf, new kf, correction m)
        self.relocalisations = 0

    @property
    def has_map(self) -> bool:
        return len(self.db) > 0

    def track(self, colour_rgb: np.ndarray, depth_m: np.ndarray, stamp_s: float) -> TrackResult:
        validate_frame(colour_rgb, depth_m)
        if colour_rgb.shape[:2] != (self.intrinsics.height, self.intrinsics.width):
            raise SlamInputError(
                f"frame is {colour_rgb.shape[1]}x{colour_rgb.shape[0]} but the tracker was built for "
                f"{self.intrinsics.width}x{self.intrinsics.height} intrinsics")
        probe = depth_m[::8, ::8]
        valid_fraction = float(np.mean((probe >= self.config.orb.min_depth_m) & np.isfinite(probe)))
        if valid_fraction < self.config.min_depth_fraction:
            return self._fail(stamp_s, f"no usable depth ({valid_fraction:.1%} of pixels valid)")
        grey = cv2.cvtColor(colour_rgb, cv2.COLOR_RGB2GRAY)
        features = self._extractor.extract(grey, depth_m)
        if features.count < self.config.min_features:
            return self._fail(stamp_s, f"too few features ({features.count} < {self.config.min_features})",
                              TrackQuality(features=features.count))
        if not self.has_map:
            return self._initialise(features, stamp_s)
        if self._lost:
            return self._relocalise(features, stamp_s)
        return self._track_local_map(features, stamp_s)

    # ---------------------------------------------------------------- states

    def _fail(self, stamp_s: float, reason: str, quality: TrackQuality = _NO_QUALITY) -> TrackResult:
        if not self.has_map:
            return TrackResult(TrackingState.INITIALISING, self._T_last.copy(), quality, reason, stamp_s)
        self._lost = True
        return TrackResult(TrackingState.LOST, self._T_last.copy(), quality, reason, stamp_s)

    def _initialise(self, features: FrameFeatures, stamp_s: float) -> TrackResult:
        n_points = int(features.has_depth.sum())
        quality = TrackQuality(features=features.count)
        if n_points < self.config.min_map_points:
            return TrackResult(TrackingState.INITIALISING, self._T_last.copy(), quality,
                               f"too few features with depth ({n_points} < {self.config.min_map_points})",
                               stamp_s)
        self._add_keyframe(features, np.eye(4), stamp_s)
        self._T_last = np.eye(4)
        self._velocity = np.eye(4)
        return TrackResult(TrackingState.OK, np.eye(4), TrackQuality(n_points, n_points, features.count),
                           f"map initialised with {n_points} points", stamp_s, keyframe_added=True)

    def _track_local_map(self, features: FrameFeatures, stamp_s: float,
                         predicted: np.ndarray | None = None) -> TrackResult:
        if predicted is None:
            predicted = self._T_last @ self._velocity
        result, matches, on_map = self._match_and_solve(features, predicted, self._local_window())
        if result is None or result.inlier_count < self.config.min_inliers:
            # The motion model may have missed (a jolt): try the reference keyframe without a pose.
            fallback, fb_matches = self._solve_against(self.db.keyframes[self._ref], features)
            if fallback is not None and fallback.inlier_count >= self.config.min_inliers:
                result, matches, on_map = self._match_and_solve(features, fallback.T_map_camera,
                                                                self._local_window())
                if result is None or result.inlier_count < fallback.inlier_count:
                    # matched to one keyframe's points, not the window's: nothing to fuse
                    result, matches, on_map = fallback, fb_matches, None
        inliers = 0 if result is None else result.inlier_count
        quality = TrackQuality(inliers, matches, features.count)
        if result is None or inliers < self.config.min_inliers:
            self._lost = True
            return TrackResult(TrackingState.LOST, self._T_last.copy(), quality,
                               f"tracking lost: {inliers} inliers < {self.config.min_inliers}", stamp_s)
        fused = self._fuse(on_map, result.T_map_camera, features) \
            if self.config.fuse_map_points and on_map is not None else None
        return self._accept(result.T_map_camera, features, quality, stamp_s, TrackingState.OK, "", fused)

    def _fuse(self, inliers: "_MapInliers", T_map_camera: np.ndarray, features: FrameFeatures) -> "_Fused":
        """This frame's depth of each inlier, averaged into its map point (in the map frame, which
        is the same average as in the keyframe's) and written back to the keyframe that holds it.

        Returns the fused points by keypoint, for a keyframe made of this frame.
        """
        with_depth = features.has_depth[inliers.keypoint]
        order = np.argsort(inliers.keyframe[with_depth], kind="stable")
        owner = inliers.keyframe[with_depth][order]
        row = inliers.row[with_depth][order]
        held_map = inliers.points_map_m[with_depth][order]
        held = inliers.information[with_depth][order]
        keypoint = inliers.keypoint[with_depth][order]
        p_cam = features.points_camera_m[keypoint]
        observed_map = p_cam @ T_map_camera[:3, :3].T + T_map_camera[:3, 3]
        observed = depth_information(p_cam[:, 2])
        gate = (self.config.fusion_gate_sigmas * self.config.depth_sigma_per_m2) ** 2
        agrees = np.sum((observed_map - held_map) ** 2, axis=1) < gate * (1.0 / held + 1.0 / observed)
        owner, row, held, observed = owner[agrees], row[agrees], held[agrees], observed[agrees]
        total = held + observed
        fused_map = (held_map[agrees] * held[:, None] + observed_map[agrees] * observed[:, None]) / total[:, None]
        keyframes, starts = np.unique(owner, return_index=True)
        ends = np.append(starts[1:], owner.shape[0]) if owner.size else starts
        for k, a, b in zip(keyframes, starts, ends, strict=True):
            self.db.keyframes[int(k)].set_points(row[a:b], fused_map[a:b], total[a:b])
        return keypoint[agrees], fused_map, total

    def _relocalise(self, features: FrameFeatures, stamp_s: float) -> TrackResult:
        votes = self.db.similarity_votes(features.descriptors[:: max(1, features.count // 500)])
        order = [int(k) for k in np.argsort(-votes, kind="stable")[: self.config.relocalisation_candidates]]
        if self._ref not in order:
            order.append(self._ref)
        best = 0
        for k in order:
            kf = self.db.keyframes[k]
            found, _ = self._solve_against(kf, features)
            if found is None:
                continue
            best = max(best, found.inlier_count)
            if found.inlier_count >= self.config.relocalisation_min_inliers:
                self._ref = k
                self._recent = [i for i in (k - 1, k, k + 1) if 0 <= i < len(self.db)]
                self._velocity = np.eye(4)
                self._T_last = found.T_map_camera
                self._lost = False
                tracked = self._track_local_map(features, stamp_s, predicted=found.T_map_camera)
                if tracked.state is TrackingState.LOST:
                    self._lost = True
                    break
                self.relocalisations += 1
                return TrackResult(TrackingState.RELOCALISED, tracked.T_map_camera, tracked.quality,
                                   f"relocalised against keyframe {k}", stamp_s,
                                   tracked.keyframe_added, tracked.loop_closed)
        return TrackResult(TrackingState.LOST, self._T_last.copy(),
                           TrackQuality(best, 0, features.count),
                           f"relocalisation failed: best {best} inliers < "
                           f"{self.config.relocalisation_min_inliers}", stamp_s)

    def _accept(self, T_map_camera: np.ndarray, features: FrameFeatures, quality: TrackQuality,
                stamp_s: float, state: TrackingState, reason: str, fused: "_Fused | None" = None) -> TrackResult:
        self._velocity = invert_transform(self._T_last) @ T_map_camera
        self._T_last = T_map_camera
        keyframe_added = loop_closed = False
        if self._needs_keyframe(T_map_camera, quality):
            new = self._add_keyframe(features, T_map_camera, stamp_s, fused)
            keyframe_added = True
            if self.config.loop_closure:
                loop_closed = self._try_loop_closure(new, features)
                if loop_closed:
                    reason = f"loop closed with keyframe {self.loop_closures[-1][0]}"
        return TrackResult(state, self._T_last.copy(), quality, reason, stamp_s, keyframe_added, loop_closed)

    # ---------------------------------------------------------------- keyframes and loops

    def _local_window(self) -> list[int]:
        return self._recent[-self.config.local_keyframes:]

    def _needs_keyframe(self, T_map_camera: np.ndarray, quality: TrackQuality) -> bool:
        T_ref_cam = invert_transform(self.db.keyframes[self._ref].T_map_kf) @ T_map_camera
        return bool(np.linalg.norm(T_ref_cam[:3, 3]) > self.config.keyframe_translation_m
                    or _rotation_angle_deg(T_ref_cam[:3, :3]) > self.config.keyframe_rotation_deg
                    or quality.inliers < self.config.keyframe_min_inliers)

    def _add_keyframe(self, features: FrameFeatures, T_map_kf: np.ndarray, stamp_s: float,
                      fused: "_Fused | None" = None) -> int:
        index = len(self.db)
        keyframe = Keyframe.from_features(index, stamp_s, T_map_kf, features)
        if fused is not None:  # points it shares with the map start from their fused positions
            keypoint, fused_map, total = fused
            rows = np.cumsum(features.has_depth)[keypoint] - 1
            keyframe.set_points(rows, fused_map, total)
        self.db.add(keyframe)
        if self._ref >= 0:
            T_ref_new = invert_transform(self.db.keyframes[self._ref].T_map_kf) @ T_map_kf
            self.edges.append(Edge(self._ref, index, T_ref_new))
        self._ref = index
        self._recent = [k for k in self._recent if k != index] + [index]
        return index

    def _try_loop_closure(self, new: int, features: FrameFeatures) -> bool:
        cfg = self.config
        if new - self._last_loop_kf < cfg.loop_min_keyframe_gap:
            return False
        oldest_allowed = new - cfg.loop_min_keyframe_gap
        if oldest_allowed < 0:
            return False
        votes = self.db.similarity_votes(features.descriptors[:: max(1, features.count // 500)])
        old_votes = votes[: oldest_allowed + 1]
        bar = max(cfg.loop_min_votes, cfg.loop_vote_ratio * float(np.median(old_votes)))
        recent = set(self._local_window())
        for k in np.argsort(-old_votes, kind="stable")[: cfg.loop_candidates]:
            k = int(k)
            if old_votes[k] < bar or k in recent:
                continue
            found, _ = self._solve_against(self.db.keyframes[k], features)
            if found is None or found.inlier_count < cfg.loop_min_inliers:
                continue
            T_est = self.db.keyframes[new].T_map_kf
            correction_m = float(np.linalg.norm(found.T_map_camera[:3, 3] - T_est[:3, 3]))
            if correction_m > cfg.loop_max_correction_m:
                continue
            T_old_new = invert_transform(self.db.keyframes[k].T_map_kf) @ found.T_map_camera
            self.edges.append(Edge(k, new, T_old_new, cfg.loop_weight))
            self._apply_pose_graph()
            self.loop_closures.append((k, new, correction_m))
            self._last_loop_kf = new
            self._recent = [i for i in self._recent if i not in (k, new)] + [k, new]
            return True
        return False

    def _apply_pose_graph(self) -> None:
        before = self.db.keyframes[self._ref].T_map_kf.copy()
        corrected = optimise_pose_graph([kf.T_map_kf for kf in self.db.keyframes], self.edges)
        for kf, T in zip(self.db.keyframes, corrected, strict=True):
            kf.T_map_kf = T
        # Carry the current camera with its reference keyframe.
        self._T_last = self.db.keyframes[self._ref].T_map_kf @ invert_transform(before) @ self._T_last

    # ---------------------------------------------------------------- matching

    def _match_and_solve(self, features: FrameFeatures, predicted: np.ndarray,
                         window: list[int]) -> tuple[PnpResult | None, int, "_MapInliers | None"]:
        """The best PnP against the window's points, its match count, and its inliers on the map."""
        kfs = [self.db.keyframes[k] for k in window]
        points = np.vstack([kf.points_map_m() for kf in kfs])
        descriptors = np.vstack([kf.descriptors for kf in kfs])
        information = np.concatenate([kf.information for kf in kfs])
        # Which keyframe holds each stacked point, and at which row: what the inliers are fused into.
        owner = np.concatenate([np.full(kf.points_kf_m.shape[0], k) for k, kf in zip(window, kfs, strict=True)])
        row = np.concatenate([np.arange(kf.points_kf_m.shape[0]) for kf in kfs])
        T_cam_map = invert_transform(predicted)
        p_cam = points @ T_cam_map[:3, :3].T + T_cam_map[:3, 3]
        in_front = p_cam[:, 2] > 0.1
        uv = project_px(p_cam, self._K, self._dist)  # the points behind are dropped below
        w, h = self.intrinsics.width, self.intrinsics.height
        seen = in_front & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
        uv, points, descriptors = uv[seen], points[seen], descriptors[seen]
        owner, row, information = owner[seen], row[seen], information[seen]
        best: tuple[PnpResult | None, int, _MapInliers | None] = (None, 0, None)
        for radius in (self._radius_px, 3.0 * self._radius_px):
            m = guided_match(uv, descriptors, features, radius)
            result = solve_pnp(points[m.query], features.uv_px[m.train], self._K, self._dist,
                               self._reproj_px, self.config.ransac_iterations, guess_T_map_camera=predicted)
            if result is not None and (best[0] is None or result.inlier_count > best[0].inlier_count):
                inliers = m.query[result.inliers]
                best = (result, m.count, _MapInliers(owner[inliers], row[inliers], m.train[result.inliers],
                                                     points[inliers], information[inliers]))
            if result is not None and result.inlier_count >= self.config.keyframe_min_inliers:
                break
        return best

    def _solve_against(self, kf: Keyframe, features: FrameFeatures) -> tuple[PnpResult | None, int]:
        m: Matches = brute_force_match(kf.descriptors, features.descriptors)
        points = kf.points_map_m()[m.query]
        result = solve_pnp(points, features.uv_px[m.train], self._K, self._dist,
                           self._reproj_px, self.config.ransac_iterations)
        return result, m.count
