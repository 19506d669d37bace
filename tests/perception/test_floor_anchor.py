"""The floor anchor removes SLAM's tilt and height drift and leaves x, y and yaw alone."""

from __future__ import annotations

import math

import numpy as np

from common.camera import D455_640x480
from common.geometry import R_BODY_OPTICAL, invert_transform, pose2d_from_camera, rot_y, ypr_from_rotation
from perception.floor_anchor import FloorAnchor
from sim.dynamics import Sk8oDynamics
from sim.render import Renderer
from sim.robot import RobotParams
from sim.world import load_world


def _tilt_and_height(T: np.ndarray) -> tuple[float, float, float]:
    _, pitch, roll = ypr_from_rotation(T[:3, :3] @ R_BODY_OPTICAL.T)
    return pitch, roll, float(T[2, 3])


def _lab_view(width: int = 320, height: int = 240):
    """A rendered frame at the lab's start pose and that pose in the map frame (the truth)."""
    world = load_world("lab")
    dyn = Sk8oDynamics(RobotParams(), world.start_pose, seed=0)
    T_world_camera = dyn.T_world_camera()
    frame = Renderer(world, D455_640x480.scaled(width, height), seed=0).render(T_world_camera)
    return frame, invert_transform(world.T_world_map()) @ T_world_camera


def test_drifted_slam_pose_gets_the_floor_tilt_and_height_back():
    frame, T_true = _lab_view()
    drift = np.eye(4)
    drift[:3, :3] = rot_y(math.radians(0.6))  # 0.6 deg of pitch drift about the map's y axis
    T_slam = drift @ T_true
    T_slam[2, 3] += 0.04  # and 4 cm of height drift
    fixed = FloorAnchor(every_n_frames=1).correct(frame, T_slam)
    p_true, r_true, z_true = _tilt_and_height(T_true)
    p_fix, r_fix, z_fix = _tilt_and_height(fixed)
    assert abs(math.degrees(p_fix - p_true)) < 0.2
    assert abs(math.degrees(r_fix - r_true)) < 0.2
    assert abs(z_fix - z_true) < 0.01
    x0, y0, yaw0 = pose2d_from_camera(T_slam)
    x1, y1, yaw1 = pose2d_from_camera(fixed)
    assert (x1, y1) == (x0, y0)
    assert abs(yaw1 - yaw0) < 1e-3


def test_without_a_floor_in_view_the_last_correction_is_kept():
    world = load_world("lab")
    intr = D455_640x480.scaled(160, 120)
    dyn = Sk8oDynamics(RobotParams(), world.start_pose, seed=0)
    frame = Renderer(world, intr, seed=0).render(dyn.T_world_camera())
    frame.depth_mm[:] = 0  # covered lens
    anchor = FloorAnchor(every_n_frames=1)
    T = np.eye(4)
    T[:3, :3] = R_BODY_OPTICAL
    out = anchor.correct(frame, T)
    assert np.allclose(out, T) and anchor.misses == 1


def test_slam_height_drift_that_grows_past_the_jump_limit_is_still_followed():
    """A long drive: SLAM's height drifts 5 cm at a time up to 40 cm; the floor keeps the pose on it."""
    frame, T_true = _lab_view()
    anchor = FloorAnchor(every_n_frames=1)
    for k in range(1, 9):
        T_slam = T_true.copy()
        T_slam[2, 3] += 0.05 * k
        fixed = anchor.correct(frame, T_slam)
        assert abs(fixed[2, 3] - T_true[2, 3]) < 0.01, f"drift {0.05 * k:.2f} m"


def test_a_fit_that_jumps_away_from_the_correction_in_force_is_not_trusted():
    frame, T_true = _lab_view()
    anchor = FloorAnchor(every_n_frames=1)
    anchor.correct(frame, T_true)
    jumped = T_true.copy()
    jumped[2, 3] -= 0.3  # SLAM itself jumps 30 cm in one frame: the floor cannot explain that
    anchor.correct(frame, jumped)
    assert anchor.misses == 1
