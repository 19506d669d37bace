"""Floor plane from a depth image, and the rotation that levels the camera onto it.

The map frame (docs/architecture.md, Frames and units) is floor-aligned: z up, x forward along the camera's
initial heading. Its roll and pitch come from the floor normal seen in the first frames.
Two estimators:

- ``"ransac"`` (default): a plane fit over the lower image, robust to boxes and legs standing
  on the floor, refined by least squares on its inliers;
- ``"three_points"``: the thesis' method, three averaged pixel patches in a small triangle ahead
  of the robot, away from the image edges.

Both reject a plane that is not floor-like with :class:`FloorNotFoundError`, whose ``reason``
says what was wrong (facing a wall, too few valid depth points, plane too tilted).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from common.camera import Intrinsics
from common.geometry import R_BODY_OPTICAL, make_transform, rodrigues_align, rot_z, ypr_from_rotation

# "Up" in optical coordinates when the camera is level: optical y points down.
UP_OPTICAL = np.array([0.0, -1.0, 0.0])

# Pixels of the thesis-style triangle as fractions of (width, height): centred, in the lower
# image but clear of its bottom edge where lens distortion is worst.
DEFAULT_TRIANGLE_UV = ((0.50, 0.76), (0.42, 0.88), (0.58, 0.88))


class FloorNotFoundError(RuntimeError):
    """No floor-like plane in the depth image; ``reason`` is meant for the operator."""

    def __init__(self, reason: str) -> None:
        super().__init__(f"floor not found: {reason}")
        self.reason = reason


@dataclass(frozen=True)
class FloorEstimate:
    """The floor seen from the camera.

    ``normal_camera`` is the unit floor normal in optical coordinates pointing up (towards the
    camera side); floor points p satisfy ``normal_camera . p + camera_height_m = 0``.
    ``R_floor_camera`` takes optical coordinates into a floor-aligned frame (x forward, y left,
    z up) with zero yaw. ``pitch_rad`` is positive when the camera looks down, ``roll_rad``
    positive when it is rolled to the right (REP-103 body angles of the camera).
    """

    normal_camera: np.ndarray
    camera_height_m: float
    pitch_rad: float
    roll_rad: float
    R_floor_camera: np.ndarray
    method: str
    inliers: int = 0
    frames: int = 1

    @property
    def T_map_camera(self) -> np.ndarray:
        """Camera pose in the map frame at the moment of this estimate (origin on the floor below it)."""
        return make_transform(self.R_floor_camera, (0.0, 0.0, self.camera_height_m))

    @classmethod
    def from_plane(cls, normal_camera: np.ndarray, camera_height_m: float, method: str,
                   inliers: int = 0, frames: int = 1) -> "FloorEstimate":
        n = np.asarray(normal_camera, dtype=float)
        n = n / np.linalg.norm(n)
        R = R_BODY_OPTICAL @ rodrigues_align(n, UP_OPTICAL)
        forward = R @ np.array([0.0, 0.0, 1.0])
        R = rot_z(-math.atan2(forward[1], forward[0])) @ R
        _, pitch, roll = ypr_from_rotation(R @ R_BODY_OPTICAL.T)
        return cls(n, float(camera_height_m), pitch, roll, R, method, inliers, frames)


@dataclass(frozen=True)
class FloorConfig:
    """Where to look for the floor and what counts as floor-like."""

    method: str = "ransac"
    lower_fraction: float = 0.5  # use image rows below this fraction of the height
    edge_margin_fraction: float = 0.05  # ignore columns this close to the left/right edge
    pixel_stride: int = 2  # every 2nd pixel leaves tens of thousands of points: plenty for a plane
    max_depth_m: float = 3.0  # depth noise grows with distance squared
    max_tilt_rad: float = math.radians(30.0)  # floor normal vs the level camera's up
    min_height_m: float = 0.05
    max_height_m: float = 2.0
    min_valid_points: int = 500
    min_floor_fraction: float = 0.3  # of the valid lower-image points
    inlier_distance_m: float = 0.02
    ransac_iterations: int = 200
    ransac_sample_points: int = 3000
    seed: int = 0
    triangle_uv: tuple[tuple[float, float], ...] = DEFAULT_TRIANGLE_UV
    patch_radius_px: int = 4


def estimate_floor(depth_mm: np.ndarray, intrinsics: Intrinsics, method: str | None = None,
                   config: FloorConfig | None = None) -> FloorEstimate:
    """Floor plane of one depth image (uint16 mm, 0 = invalid) by ``"ransac"`` or ``"three_points"``."""
    config = config or FloorConfig()
    method = method or config.method
    if depth_mm.shape != (intrinsics.height, intrinsics.width):
        raise ValueError(f"depth image {depth_mm.shape} does not match intrinsics "
                         f"{intrinsics.width}x{intrinsics.height}")
    if method == "ransac":
        normal, height, inliers = _ransac_plane(depth_mm, intrinsics, config)
    elif method == "three_points":
        normal, height = _three_point_plane(depth_mm, intrinsics, config)
        inliers = 3
    else:
        raise ValueError(f"unknown floor method {method!r}; use 'ransac' or 'three_points'")
    _check_floor_like(normal, height, config)
    return FloorEstimate.from_plane(normal, height, method, inliers)


def _lower_image_points(depth_mm: np.ndarray, intrinsics: Intrinsics, config: FloorConfig) -> np.ndarray:
    """Valid camera-frame points of the lower image within the trusted depth range."""
    row0 = int(intrinsics.height * config.lower_fraction)
    margin = int(intrinsics.width * config.edge_margin_fraction)
    step = config.pixel_stride
    sub = depth_mm[row0::step, margin:intrinsics.width - margin:step]
    v, u = np.nonzero((sub > 0) & (sub <= config.max_depth_m * 1000.0))
    z = sub[v, u].astype(np.float64) * 0.001
    x = (u * step + margin - intrinsics.cx) / intrinsics.fx * z
    y = (v * step + row0 - intrinsics.cy) / intrinsics.fy * z
    return np.stack([x, y, z], axis=1)


def _ransac_plane(depth_mm: np.ndarray, intrinsics: Intrinsics,
                  config: FloorConfig) -> tuple[np.ndarray, float, int]:
    points = _lower_image_points(depth_mm, intrinsics, config)
    if len(points) < config.min_valid_points:
        raise FloorNotFoundError(
            f"too few valid depth points in the lower image within {config.max_depth_m:.1f} m "
            f"({len(points)}, need {config.min_valid_points})"
        )
    rng = np.random.default_rng(config.seed)
    sample = points[rng.choice(len(points), min(len(points), config.ransac_sample_points), replace=False)]
    triples = sample[rng.integers(0, len(sample), size=(config.ransac_iterations, 3))]
    normals = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-9
    normals = normals[ok] / norms[ok, None]
    anchors = triples[ok, 0]
    offsets = np.einsum("ij,ij->i", normals, anchors)
    flip = offsets > 0  # orient every normal towards the camera (up)
    normals[flip] *= -1.0
    offsets[flip] *= -1.0
    floor_like = normals @ UP_OPTICAL >= math.cos(config.max_tilt_rad)
    if not floor_like.any():
        raise FloorNotFoundError(
            f"no plane within {math.degrees(config.max_tilt_rad):.0f} deg of horizontal in the lower "
            "image: the camera is probably facing a wall or tilted"
        )
    normals, offsets = normals[floor_like], offsets[floor_like]
    distances = np.abs(sample @ normals.T - offsets)
    best = int(np.argmax((distances < config.inlier_distance_m).sum(axis=0)))
    normal, offset = normals[best], offsets[best]
    for _ in range(2):  # least-squares refinement on all inliers
        inliers = points[np.abs(points @ normal - offset) < config.inlier_distance_m]
        if len(inliers) < 3:
            break
        centroid = inliers.mean(axis=0)
        normal = np.linalg.svd(inliers - centroid, full_matrices=False)[2][2]
        if normal @ centroid > 0:
            normal = -normal
        offset = float(normal @ centroid)
    count = int((np.abs(points @ normal - offset) < config.inlier_distance_m).sum())
    fraction = count / len(points)
    if fraction < config.min_floor_fraction:
        raise FloorNotFoundError(
            f"only {fraction:.0%} of the lower image lies on a floor-like plane "
            f"(need {config.min_floor_fraction:.0%}): the camera is probably facing a wall or an obstacle"
        )
    return normal, -offset, count


def _three_point_plane(depth_mm: np.ndarray, intrinsics: Intrinsics,
                       config: FloorConfig) -> tuple[np.ndarray, float]:
    r = config.patch_radius_px
    corners = []
    for fu, fv in config.triangle_uv:
        u0 = int(round(fu * (intrinsics.width - 1)))
        v0 = int(round(fv * (intrinsics.height - 1)))
        patch = depth_mm[max(v0 - r, 0):v0 + r + 1, max(u0 - r, 0):u0 + r + 1]
        vv, uu = np.nonzero(patch > 0)
        if len(vv) < max(3, patch.size // 4):
            raise FloorNotFoundError(
                f"too few valid depth points around pixel ({u0}, {v0}) ({len(vv)} of {patch.size})"
            )
        z = patch[vv, uu].astype(np.float64) * 0.001
        x = (uu + max(u0 - r, 0) - intrinsics.cx) / intrinsics.fx * z
        y = (vv + max(v0 - r, 0) - intrinsics.cy) / intrinsics.fy * z
        corners.append(np.array([x.mean(), y.mean(), z.mean()]))
    a, b, c = corners
    normal = np.cross(b - a, c - a)
    norm = np.linalg.norm(normal)
    if norm < 1e-9:
        raise FloorNotFoundError("the three floor points are collinear")
    normal /= norm
    if normal @ a > 0:
        normal = -normal
    return normal, float(-(normal @ a))


def _check_floor_like(normal: np.ndarray, height_m: float, config: FloorConfig) -> None:
    tilt = math.acos(float(np.clip(normal @ UP_OPTICAL, -1.0, 1.0)))
    if tilt > config.max_tilt_rad:
        raise FloorNotFoundError(
            f"plane too tilted: {math.degrees(tilt):.1f} deg from horizontal (limit "
            f"{math.degrees(config.max_tilt_rad):.0f} deg); is the camera facing a wall?"
        )
    if not config.min_height_m <= height_m <= config.max_height_m:
        raise FloorNotFoundError(
            f"plane {height_m:.2f} m below the camera is outside the plausible camera height "
            f"{config.min_height_m:.2f} .. {config.max_height_m:.2f} m"
        )


def average_floor(estimates: list[FloorEstimate], outlier_height_m: float = 0.03,
                  outlier_angle_rad: float = math.radians(2.0)) -> FloorEstimate:
    """Mean of several single-frame estimates after dropping those far from the median."""
    if not estimates:
        raise FloorNotFoundError("no floor estimate to average")
    normals = np.array([e.normal_camera for e in estimates])
    heights = np.array([e.camera_height_m for e in estimates])
    median_normal = np.median(normals, axis=0)
    median_normal /= np.linalg.norm(median_normal)
    angles = np.arccos(np.clip(normals @ median_normal, -1.0, 1.0))
    keep = (np.abs(heights - np.median(heights)) <= outlier_height_m) & (angles <= outlier_angle_rad)
    normal = normals[keep].mean(axis=0)
    return FloorEstimate.from_plane(normal, float(heights[keep].mean()), estimates[0].method,
                                    inliers=sum(e.inliers for e in np.array(estimates)[keep]),
                                    frames=int(keep.sum()))


@dataclass
class FloorAverager:
    """Collects single-frame estimates until ``frames`` succeeded, then returns their average.

    Failed frames are counted with their reasons; after ``max_failures`` the most common reason
    is raised, so a robot parked in front of a wall reports why instead of waiting forever.
    """

    intrinsics: Intrinsics
    frames: int = 10
    max_failures: int = 10
    config: FloorConfig = field(default_factory=FloorConfig)
    estimates: list[FloorEstimate] = field(default_factory=list)
    failures: Counter = field(default_factory=Counter)

    def add(self, depth_mm: np.ndarray) -> FloorEstimate | None:
        """Feed one depth image; the averaged estimate once enough frames succeeded, else None."""
        try:
            self.estimates.append(estimate_floor(depth_mm, self.intrinsics, config=self.config))
        except FloorNotFoundError as error:
            self.failures[error.reason] += 1
            if sum(self.failures.values()) >= self.max_failures:
                reason, count = self.failures.most_common(1)[0]
                raise FloorNotFoundError(f"{reason} ({count} of {sum(self.failures.values())} "
                                         "failed frames)") from error
            return None
        if len(self.estimates) >= self.frames:
            return average_floor(self.estimates)
        return None

    def reset(self) -> None:
        self.estimates.clear()
        self.failures.clear()
