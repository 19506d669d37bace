"""Camera pose from 3-D map points and their 2-D observations: RANSAC, then least-squares refinement."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from common.geometry import invert_transform

# A second refinement runs only when the refined pose changed more than this fraction of the inliers.
# With 95 % of the same points it moved the pose by 0.15 mm (median; 0.8 mm p99) on the lab circle,
# well inside the tracker's 3-5 mm ATE, and skipping it saves 0.7 ms on nine frames in ten.
SETTLED_FRACTION = 0.05


@dataclass(frozen=True)
class PnpResult:
    T_map_camera: np.ndarray
    inliers: np.ndarray  # indices into the correspondences

    @property
    def inlier_count(self) -> int:
        return int(self.inliers.shape[0])


def _to_rvec_tvec(T_map_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    T_camera_map = invert_transform(T_map_camera)
    rvec, _ = cv2.Rodrigues(T_camera_map[:3, :3])
    return rvec.astype(np.float64), T_camera_map[:3, 3].reshape(3, 1).astype(np.float64)


def _to_T_map_camera(rvec: np.ndarray, tvec: np.ndarray) -> np.ndarray:
    R, _ = cv2.Rodrigues(rvec)
    T_camera_map = np.eye(4)
    T_camera_map[:3, :3] = R
    T_camera_map[:3, 3] = tvec.ravel()
    return invert_transform(T_camera_map)


def project_px(p_cam: np.ndarray, K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Pixels of camera-frame points: a pinhole in numpy (a fraction of cv2.projectPoints' cost, and
    this runs several times a frame), OpenCV's model where the lens has distortion."""
    if np.any(dist):
        uv, _ = cv2.projectPoints(p_cam.astype(np.float64), np.zeros(3), np.zeros(3), K, dist)
        return uv.reshape(-1, 2)
    with np.errstate(divide="ignore", invalid="ignore"):  # points behind the camera are the caller's
        return np.column_stack((K[0, 0] * p_cam[:, 0] / p_cam[:, 2] + K[0, 2],
                                K[1, 1] * p_cam[:, 1] / p_cam[:, 2] + K[1, 2]))


def reprojection_errors_px(points_map: np.ndarray, uv_px: np.ndarray, T_map_camera: np.ndarray,
                           K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """Pixel distance of each observation from its point's projection."""
    T_camera_map = invert_transform(T_map_camera)
    p_cam = points_map @ T_camera_map[:3, :3].T + T_camera_map[:3, 3]
    return np.linalg.norm(project_px(p_cam, K, dist) - uv_px, axis=1)


def solve_pnp(points_map: np.ndarray, uv_px: np.ndarray, K: np.ndarray, dist: np.ndarray,
              reprojection_px: float, iterations: int = 100,
              guess_T_map_camera: np.ndarray | None = None, min_points: int = 6) -> PnpResult | None:
    """RANSAC PnP (EPnP minimal sets) refined with Levenberg-Marquardt on the inliers.

    With a guess (the motion model) the inliers are first taken from the guess itself when it
    already explains most matches, which skips RANSAC on the common smooth-motion frame.
    """
    n = points_map.shape[0]
    if n < min_points:
        return None
    obj = np.ascontiguousarray(points_map, dtype=np.float64)
    img = np.ascontiguousarray(uv_px, dtype=np.float64)
    inliers: np.ndarray | None = None
    if guess_T_map_camera is not None:
        err = reprojection_errors_px(obj, img, guess_T_map_camera, K, dist)
        close = np.flatnonzero(err < reprojection_px)
        if close.shape[0] >= max(min_points, int(0.6 * n)):
            rvec, tvec = _to_rvec_tvec(guess_T_map_camera)
            inliers = close
    if inliers is None:
        ok, rvec, tvec, found = cv2.solvePnPRansac(
            obj, img, K, dist, iterationsCount=iterations, reprojectionError=reprojection_px,
            confidence=0.999, flags=cv2.SOLVEPNP_EPNP)
        if not ok or found is None or len(found) < min_points:
            return None
        inliers = found.ravel()
    for _ in range(2):  # refine, take the inliers of the refined pose, refine again if they changed
        rvec, tvec = cv2.solvePnPRefineLM(obj[inliers], img[inliers], K, dist, rvec, tvec)
        T = _to_T_map_camera(rvec, tvec)
        err = reprojection_errors_px(obj, img, T, K, dist)
        refreshed = np.flatnonzero(err < reprojection_px)
        if refreshed.shape[0] < min_points:
            return None
        kept = np.intersect1d(refreshed, inliers, assume_unique=True).shape[0]
        settled = refreshed.shape[0] + inliers.shape[0] - 2 * kept <= SETTLED_FRACTION * inliers.shape[0]
        inliers = refreshed
        if settled:
            break
    return PnpResult(_to_T_map_camera(rvec, tvec), inliers)

