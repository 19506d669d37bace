"""Trajectory accuracy of a tracker: ATE after SE(3) alignment, RPE, losses and timing.

The numbers follow the TUM RGB-D benchmark definitions (Sturm et al. 2012), so the TUM files
written here give the same ATE when fed to ``evo_ape tum truth.txt estimate.txt --align``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

import numpy as np

from common.geometry import invert_transform, quaternion_from_rotation, rotation_from_quaternion
from perception.slam.types import Tracker, TrackingState, TrackResult


class TrajectoryError(ValueError):
    """Trajectories that cannot be compared (too short, different lengths, bad file)."""


def umeyama_alignment(source: np.ndarray, target: np.ndarray,
                      with_scale: bool = False) -> tuple[np.ndarray, np.ndarray, float]:
    """R, t, s minimising ||target - (s R source + t)||^2 over corresponding (N, 3) points."""
    source = np.asarray(source, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    if source.shape != target.shape or source.ndim != 2 or source.shape[1] != 3:
        raise TrajectoryError(f"need two (N, 3) point sets of equal size, got {source.shape} and {target.shape}")
    if source.shape[0] < 3:
        raise TrajectoryError(f"alignment needs at least 3 poses, got {source.shape[0]}")
    mu_s = source.mean(axis=0)
    mu_t = target.mean(axis=0)
    xs = source - mu_s
    xt = target - mu_t
    cov = xt.T @ xs / source.shape[0]
    U, D, Vt = np.linalg.svd(cov)
    S = np.eye(3)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0:
        S[2, 2] = -1.0
    R = U @ S @ Vt
    var_s = float(np.mean(np.sum(xs * xs, axis=1)))
    scale = float(np.trace(np.diag(D) @ S) / var_s) if with_scale and var_s > 0 else 1.0
    t = mu_t - scale * R @ mu_s
    return R, t, scale


def ate_rmse_m(estimate: np.ndarray, truth: np.ndarray) -> float:
    """Absolute trajectory error (RMSE of positions) after the best rigid alignment."""
    est = np.asarray(estimate)[:, :3, 3]
    gt = np.asarray(truth)[:, :3, 3]
    R, t, _ = umeyama_alignment(est, gt)
    aligned = est @ R.T + t
    return float(np.sqrt(np.mean(np.sum((aligned - gt) ** 2, axis=1))))


def rpe(estimate: np.ndarray, truth: np.ndarray, delta: int = 1) -> tuple[float, float]:
    """Relative pose error over ``delta`` frames: (translation RMSE m, rotation RMSE deg)."""
    est = np.asarray(estimate)
    gt = np.asarray(truth)
    if est.shape != gt.shape or est.shape[0] <= delta:
        raise TrajectoryError(f"RPE needs more than {delta} matching poses, got {est.shape[0]} and {gt.shape[0]}")
    trans = []
    rot = []
    for k in range(est.shape[0] - delta):
        d_est = invert_transform(est[k]) @ est[k + delta]
        d_gt = invert_transform(gt[k]) @ gt[k + delta]
        err = invert_transform(d_gt) @ d_est
        trans.append(float(np.linalg.norm(err[:3, 3])))
        rot.append(math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(err[:3, :3]) - 1.0) / 2.0)))))
    return float(np.sqrt(np.mean(np.square(trans)))), float(np.sqrt(np.mean(np.square(rot))))


def write_tum(path: str | Path, stamps_s: Iterable[float], poses: Iterable[np.ndarray]) -> None:
    """TUM trajectory: ``timestamp tx ty tz qx qy qz qw`` per line."""
    lines = []
    for stamp, T in zip(stamps_s, poses, strict=True):
        qx, qy, qz, qw = quaternion_from_rotation(T[:3, :3])
        x, y, z = T[:3, 3]
        lines.append(f"{stamp:.6f} {x:.6f} {y:.6f} {z:.6f} {qx:.6f} {qy:.6f} {qz:.6f} {qw:.6f}")
    Path(path).write_text("\n".join(lines) + "\n")


def read_tum(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Stamps (N,) and poses (N, 4, 4) of a TUM trajectory file; '#' lines are comments."""
    stamps = []
    poses = []
    for number, line in enumerate(Path(path).read_text().splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 8:
            raise TrajectoryError(f"{path}:{number}: expected 8 numbers (t x y z qx qy qz qw), got {len(fields)}")
        values = [float(v) for v in fields]
        T = np.eye(4)
        T[:3, :3] = rotation_from_quaternion(*values[4:8])
        T[:3, 3] = values[1:4]
        stamps.append(values[0])
        poses.append(T)
    return np.array(stamps), np.array(poses).reshape(-1, 4, 4)


@dataclass
class SequenceReport:
    """What ``sk8o slam-eval`` prints for one backend on one sequence."""

    backend: str
    frames: int
    frames_tracked: int
    frames_lost: int
    relocalisations: int
    loop_closures: int
    ate_rmse_m: float
    rpe_trans_m: float
    rpe_rot_deg: float
    ms_p50: float
    ms_p95: float
    stamps_s: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    estimate: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 4, 4)))
    truth: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 4, 4)))
    results: list[TrackResult] = field(repr=False, default_factory=list)

    def summary(self) -> str:
        return (f"{self.backend}: ATE {self.ate_rmse_m * 100:.2f} cm, RPE {self.rpe_trans_m * 1000:.1f} mm "
                f"/ {self.rpe_rot_deg:.2f} deg, tracked {self.frames_tracked}/{self.frames}, "
                f"lost {self.frames_lost}, relocalised {self.relocalisations}, loops {self.loop_closures}, "
                f"{self.ms_p50:.1f} ms p50 / {self.ms_p95:.1f} ms p95")

    def write_tum(self, estimate_path: str | Path, truth_path: str | Path) -> None:
        write_tum(estimate_path, self.stamps_s, self.estimate)
        write_tum(truth_path, self.stamps_s, self.truth)


def run_sequence(tracker: Tracker, frames: Iterable[tuple[np.ndarray, np.ndarray, float, np.ndarray]],
                 backend: str = "orb") -> SequenceReport:
    """Track every (colour RGB, depth m, stamp s, T_map_camera truth) and score the tracked poses."""
    results: list[TrackResult] = []
    truths: list[np.ndarray] = []
    times_ms: list[float] = []
    for colour, depth_m, stamp_s, T_truth in frames:
        start = time.perf_counter()
        result = tracker.track(colour, depth_m, stamp_s)
        times_ms.append((time.perf_counter() - start) * 1000.0)
        results.append(result)
        truths.append(np.asarray(T_truth, dtype=np.float64))
    tracked = [k for k, r in enumerate(results) if r.state.has_pose]
    estimate = np.array([results[k].T_map_camera for k in tracked]).reshape(-1, 4, 4)
    truth = np.array([truths[k] for k in tracked]).reshape(-1, 4, 4)
    stamps = np.array([results[k].stamp_s for k in tracked])
    ate = ate_rmse_m(estimate, truth) if len(tracked) >= 3 else float("nan")
    rpe_t, rpe_r = rpe(estimate, truth) if len(tracked) >= 2 else (float("nan"), float("nan"))
    return SequenceReport(
        backend=backend,
        frames=len(results),
        frames_tracked=len(tracked),
        frames_lost=sum(r.state is TrackingState.LOST for r in results),
        relocalisations=sum(r.state is TrackingState.RELOCALISED for r in results),
        loop_closures=sum(r.loop_closed for r in results),
        ate_rmse_m=ate,
        rpe_trans_m=rpe_t,
        rpe_rot_deg=rpe_r,
        ms_p50=float(np.percentile(times_ms, 50)) if times_ms else float("nan"),
        ms_p95=float(np.percentile(times_ms, 95)) if times_ms else float("nan"),
        stamps_s=stamps, estimate=estimate, truth=truth, results=results)
