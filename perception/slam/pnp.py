"""Camera pose from 3-D map points and their 2-D observations: RANSAC, then least-squares refinement."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from bus.geometry import invert_transform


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


def reprojection_errors_px(points_map: np.ndarray, uv_px: np.ndarray, T_map_camera: np.ndarray,
                           K: np.ndarray, dist: np.ndarray) -> np.ndarray:
    rvec, tvec = _to_rvec_tvec(T_map_camera)
    projected, _ = cv2.projectPoints(points_map.astype(np.float64), rvec, tvec, K, dist)
    return np.linalg.norm(projected.reshape(-1, 2) - uv_px, axis=1)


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
    inliers = None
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
    for _ in range(2):
        rvec, tvec = cv2.solvePnPRefineLM(obj[inliers], img[inliers], K, dist, rvec, tvec)
        T = _to_T_map_camera(rvec, tvec)
        err = reprojection_errors_px(obj, img, T, K, dist)
        refreshed = np.flatnonzero(err < reprojection_px)
        if refreshed.shape[0] < min_points:
            return None
        inliers = refreshed
    return PnpResult(_to_T_map_camera(rvec, tvec), inliers)


def refine_pose(points_map: np.ndarray, uv_px: np.ndarray, octave: np.ndarray, depth_m: np.ndarray,
                T_map_camera: np.ndarray, K: np.ndarray, scale_factor: float,
                baseline_fx_px_m: float, max_iterations: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Weighted pose refinement over reprojection and depth (ORB-SLAM2's RGB-D pose optimisation).

    ``uv_px`` are undistorted pixel observations, ``octave`` their pyramid level (error grows as
    ``scale_factor ** octave``), ``depth_m`` the frame's own depth at each observation (NaN when
    missing). Depth enters as a virtual-stereo disparity ``bf / z``, so near points, whose depth
    the camera measures best, weigh most. Returns the pose and a chi-square inlier mask.
    """
    T_camera_map = invert_transform(T_map_camera)
    R0 = T_camera_map[:3, :3]
    t0 = T_camera_map[:3, 3]
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    inv_sigma = 1.0 / np.power(scale_factor, octave.astype(np.float64))
    has_z = np.isfinite(depth_m)
    disparity_meas = np.where(has_z, baseline_fx_px_m / np.where(has_z, depth_m, 1.0), 0.0)
    X = np.asarray(points_map, dtype=np.float64)

    def apply(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        dR, _ = cv2.Rodrigues(x[:3])
        return dR @ R0, dR @ t0 + x[3:]

    def residuals(x: np.ndarray) -> np.ndarray:
        R, t = apply(x)
        p = X @ R.T + t
        z = np.maximum(p[:, 2], 1e-3)
        ru = (fx * p[:, 0] / z + cx - uv_px[:, 0]) * inv_sigma
        rv = (fy * p[:, 1] / z + cy - uv_px[:, 1]) * inv_sigma
        rd = np.where(has_z, (baseline_fx_px_m / z - disparity_meas) * inv_sigma, 0.0)
        return np.concatenate((ru, rv, rd))

    from scipy.optimize import least_squares

    sol = least_squares(residuals, np.zeros(6), loss="huber", f_scale=2.45, method="trf",
                        max_nfev=max_iterations, x_scale=np.array([0.01, 0.01, 0.01, 0.01, 0.01, 0.01]))
    R, t = apply(sol.x)
    r = residuals(sol.x).reshape(3, -1)
    chi2 = r[0] ** 2 + r[1] ** 2 + r[2] ** 2
    inlier = np.where(has_z, chi2 < 7.815, chi2 < 5.991)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return invert_transform(T), inlier
