"""Scripted drive profiles with ground truth: the thesis' test drives, for SLAM and mapping tests.

Each profile is both a reference path in the map frame (what a planner would hand the carrot
follower) and an open-loop schedule of (speed, yaw rate) references at the thesis' limits
(0.25 m/s, 30 deg/s). Driving the schedule through :class:`sim.dynamics.Sk8oDynamics` and the
renderer gives an RGB-D sequence with the true camera pose of every frame.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Iterator

import numpy as np

from common.camera import D455_640x480, Intrinsics, RgbdFrame
from common.geometry import invert_transform
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_RPS
from sim.dynamics import Sk8oDynamics
from sim.render import Renderer
from sim.robot import RobotParams
from sim.world import World

SPEED_MPS = MAX_SPEED_MPS
YAW_RATE_RPS = MAX_YAW_RATE_RPS
SETTLE_S = 1.5  # standing still before turning in place and at the end, so the lag dies out


@dataclass(frozen=True)
class DriveProfile:
    """A named drive: reference path (map frame, (N, 2) m) and a piecewise-constant schedule."""

    name: str
    path_xy: np.ndarray
    segments: tuple[tuple[float, float, float], ...]  # (duration_s, speed_mps, yaw_rate_rps)

    @property
    def duration_s(self) -> float:
        return float(sum(s[0] for s in self.segments))

    def reference_at(self, t_s: float) -> tuple[float, float]:
        """(speed_mps, yaw_rate_rps) references at time ``t_s``; zero after the end."""
        start = 0.0
        for duration, speed, yaw_rate in self.segments:
            if t_s < start + duration:
                return speed, yaw_rate
            start += duration
        return 0.0, 0.0


def _circle_path(radius_m: float, n: int = 180) -> np.ndarray:
    ang = np.linspace(0.0, 2.0 * math.pi, n + 1)
    return np.stack([radius_m * np.sin(ang), radius_m * (1.0 - np.cos(ang))], axis=1)


straight_5m = DriveProfile(
    "straight_5m", np.array([[0.0, 0.0], [5.0, 0.0]]),
    ((5.0 / SPEED_MPS, SPEED_MPS, 0.0), (SETTLE_S, 0.0, 0.0)))

l_4m_3m = DriveProfile(
    "l_4m_3m", np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]]),
    ((4.0 / SPEED_MPS, SPEED_MPS, 0.0), (SETTLE_S, 0.0, 0.0),
     (math.radians(90.0) / YAW_RATE_RPS, 0.0, YAW_RATE_RPS), (SETTLE_S, 0.0, 0.0),
     (3.0 / SPEED_MPS, SPEED_MPS, 0.0), (SETTLE_S, 0.0, 0.0)))

circle_2m = DriveProfile(
    "circle_2m", _circle_path(2.0),
    ((2.0 * math.pi * 2.0 / SPEED_MPS, SPEED_MPS, SPEED_MPS / 2.0), (SETTLE_S, 0.0, 0.0)))

spin_30dps = DriveProfile(
    "spin_30dps", np.array([[0.0, 0.0]]),
    ((2.0 * math.pi / YAW_RATE_RPS, 0.0, YAW_RATE_RPS), (SETTLE_S, 0.0, 0.0)))

PROFILES: dict[str, DriveProfile] = {p.name: p for p in (straight_5m, l_4m_3m, circle_2m, spin_30dps)}

# Faster than the thesis' 30 deg/s (the motors allow it, RobotParams.max_yaw_rate_rps): a stress
# drive for SLAM benchmarks, kept out of PROFILES, which hold the drives within the thesis' limits.
SPIN_45_RPS = math.radians(45.0)
spin_45dps = DriveProfile(
    "spin_45dps", np.array([[0.0, 0.0]]),
    ((2.0 * math.pi / SPIN_45_RPS, 0.0, SPIN_45_RPS), (SETTLE_S, 0.0, 0.0)))

STRESS_PROFILES: dict[str, DriveProfile] = {p.name: p for p in (spin_45dps,)}
DRIVES: dict[str, DriveProfile] = {**PROFILES, **STRESS_PROFILES}
"""Every drive a SLAM sequence can be rendered from: the thesis' profiles and the stress drives."""


# Where each drive fits: a world and a start pose (world frame, yaw in rad) whose whole reference
# path keeps clear of obstacles (checked by the tests with path_clearance_m).
RECOMMENDED_STARTS: dict[str, tuple[str, tuple[float, float, float]]] = {
    "straight_5m": ("hall", (2.0, 10.0, 0.0)),
    "l_4m_3m": ("hall", (2.0, 10.0, 0.0)),
    "circle_2m": ("empty", (3.0, 1.0, 0.0)),
    "spin_30dps": ("lab", (1.0, 3.0, 0.0)),
}


def path_in_world(profile: "str | DriveProfile", start_pose: tuple[float, float, float],
                  step_m: float = 0.05) -> np.ndarray:
    """The profile's reference path placed at ``start_pose`` (world frame), resampled every step_m."""
    drive = get_profile(profile)
    pts = drive.path_xy
    if len(pts) > 1:
        seg = np.diff(pts, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        s = np.concatenate([[0.0], np.cumsum(lengths)])
        samples = np.arange(0.0, s[-1] + 1e-9, step_m)
        pts = np.stack([np.interp(samples, s, pts[:, 0]), np.interp(samples, s, pts[:, 1])], axis=1)
    x0, y0, yaw = start_pose
    c, s_ = math.cos(yaw), math.sin(yaw)
    return np.stack([x0 + c * pts[:, 0] - s_ * pts[:, 1], y0 + s_ * pts[:, 0] + c * pts[:, 1]], axis=1)


def path_clearance_m(world: World, profile: "str | DriveProfile",
                     start_pose: tuple[float, float, float]) -> float:
    """Smallest distance from the placed reference path to any obstacle (robot centre line)."""
    from sim.collision import min_clearance_m

    return min(min_clearance_m(world, float(x), float(y)) for x, y in path_in_world(profile, start_pose))


def get_profile(profile: str | DriveProfile) -> DriveProfile:
    if isinstance(profile, DriveProfile):
        return profile
    try:
        return DRIVES[profile]
    except KeyError:
        raise KeyError(f"unknown drive profile '{profile}', expected one of "
                       f"{', '.join(DRIVES)}") from None


def generate_sequence(world: World, profile: str | DriveProfile,
                      intrinsics: Intrinsics = D455_640x480, seed: int = 0, rate_hz: float = 15.0,
                      start_pose: tuple[float, float, float] | None = None,
                      params: RobotParams | None = None, max_frames: int | None = None,
                      motion_blur: bool = True) -> Iterator[tuple[RgbdFrame, np.ndarray]]:
    """Drive ``profile`` open loop in ``world`` and yield (frame, T_map_camera_truth) at ``rate_hz``.

    The map frame is the start pose on the floor (``start_pose`` in the world frame, default the
    world's own). The first frame is taken at rest before the first step. The frame's ``meta``
    holds the robot state and the world-frame camera pose.
    """
    drive = get_profile(profile)
    if start_pose is not None:
        x, y, yaw = start_pose
        world = dataclasses.replace(world, start_pose=(float(x), float(y), float(yaw)))
    params = params or RobotParams()
    renderer = Renderer(world, intrinsics, seed=seed)
    dynamics = Sk8oDynamics(params, world.start_pose, seed=seed)
    T_map_world = invert_transform(world.T_world_map())
    dt_s = 1.0 / rate_hz
    n_frames = int(math.floor(drive.duration_s * rate_hz)) + 1
    if max_frames is not None:
        n_frames = min(n_frames, int(max_frames))
    state = dynamics.state
    for k in range(n_frames):
        if k > 0:
            speed, yaw_rate = drive.reference_at((k - 1) * dt_s)
            state = dynamics.step(speed, yaw_rate, dt_s)
        T_world_camera = dynamics.T_world_camera()
        omega = dynamics.angular_velocity_camera_rps()
        rate = float(np.linalg.norm(omega)) if motion_blur else 0.0
        frame = renderer.render(T_world_camera, angular_rate_rps=rate,
                                stamp_ns=int(round(k * dt_s * 1e9)),
                                angular_velocity_camera_rps=omega)
        frame.frame_index = k
        frame.meta["state"] = state
        frame.meta["T_world_camera"] = T_world_camera
        yield frame, T_map_world @ T_world_camera
