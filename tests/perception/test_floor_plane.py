"""Floor initialisation: height and pitch from depth, and clear failures when there is no floor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_depth import T_world_camera_at, render_depth

from common.camera import D455_640x480
from common.geometry import invert_transform
from perception.floor import FloorAverager, FloorNotFoundError, average_floor, estimate_floor

INTR = D455_640x480.scaled(320, 240)


@pytest.mark.parametrize("method", ["ransac", "three_points"])
def test_floor_gives_camera_height_pitch_and_roll(method: str) -> None:
    T = T_world_camera_at(0.0, 0.0, 0.45, yaw_rad=0.7, pitch_rad=math.radians(6.0), roll_rad=math.radians(-2.0))
    floor = estimate_floor(render_depth(INTR, T), INTR, method)
    assert floor.camera_height_m == pytest.approx(0.45, abs=0.005)
    assert math.degrees(floor.pitch_rad) == pytest.approx(6.0, abs=0.3)
    assert math.degrees(floor.roll_rad) == pytest.approx(-2.0, abs=0.3)


def test_floor_rotation_levels_the_camera_with_zero_yaw() -> None:
    T_world_camera = T_world_camera_at(1.0, 2.0, 0.4, yaw_rad=1.1, pitch_rad=math.radians(9.0))
    floor = estimate_floor(render_depth(INTR, T_world_camera), INTR)
    T_map_camera = floor.T_map_camera
    # A floor point seen by the camera lands at map height 0 ...
    p_world = np.array([2.5, 2.6, 0.0, 1.0])
    p_camera = invert_transform(T_world_camera) @ p_world
    assert (T_map_camera @ p_camera)[2] == pytest.approx(0.0, abs=0.005)
    # ... and the optical axis points along map +x (yaw 0).
    forward = T_map_camera[:3, :3] @ np.array([0.0, 0.0, 1.0])
    assert abs(math.atan2(forward[1], forward[0])) < 1e-9
    assert forward[0] > 0


def test_boxes_on_the_floor_do_not_bias_ransac() -> None:
    T = T_world_camera_at(0.0, 0.0, 0.45, pitch_rad=math.radians(5.0))
    boxes = [(1.2, -0.2, 0.0, 1.6, 0.3, 0.3), (1.0, 0.5, 0.0, 1.1, 0.6, 0.8)]
    floor = estimate_floor(render_depth(INTR, T, boxes), INTR, "ransac")
    assert floor.camera_height_m == pytest.approx(0.45, abs=0.005)
    assert math.degrees(floor.pitch_rad) == pytest.approx(5.0, abs=0.3)


def test_ten_noisy_frames_average_within_a_centimetre_and_half_a_degree() -> None:
    rng = np.random.default_rng(7)
    T = T_world_camera_at(0.0, 0.0, 0.45, pitch_rad=math.radians(4.0))
    averager = FloorAverager(INTR, frames=10)
    result = None
    for _ in range(10):
        result = averager.add(render_depth(INTR, T, noise_rng=rng, noise_at_4m_m=0.08))
    assert result is not None and result.frames == 10
    assert result.camera_height_m == pytest.approx(0.45, abs=0.01)
    assert math.degrees(result.pitch_rad) == pytest.approx(4.0, abs=0.5)


def test_average_drops_an_outlier_frame() -> None:
    good = [estimate_floor(render_depth(INTR, T_world_camera_at(0, 0, 0.45, pitch_rad=0.05)), INTR)] * 4
    bad = estimate_floor(render_depth(INTR, T_world_camera_at(0, 0, 0.60, pitch_rad=0.20)), INTR)
    averaged = average_floor(good + [bad])
    assert averaged.frames == 4
    assert averaged.camera_height_m == pytest.approx(0.45, abs=0.005)


@pytest.mark.parametrize("method", ["ransac", "three_points"])
def test_facing_a_wall_fails_with_a_reason(method: str) -> None:
    T = T_world_camera_at(0.0, 0.0, 0.45)
    depth = render_depth(INTR, T, boxes=[(0.6, -3.0, 0.0, 0.8, 3.0, 2.0)])
    with pytest.raises(FloorNotFoundError) as error:
        estimate_floor(depth, INTR, method)
    assert "wall" in error.value.reason


def test_empty_depth_fails_with_too_few_points() -> None:
    with pytest.raises(FloorNotFoundError, match="too few valid depth points"):
        estimate_floor(np.zeros((INTR.height, INTR.width), np.uint16), INTR)


def test_averager_gives_up_facing_a_wall_and_says_why() -> None:
    depth = render_depth(INTR, T_world_camera_at(0, 0, 0.45), boxes=[(0.6, -3.0, 0.0, 0.8, 3.0, 2.0)])
    averager = FloorAverager(INTR, frames=10, max_failures=3)
    assert averager.add(depth) is None
    assert averager.add(depth) is None
    with pytest.raises(FloorNotFoundError, match="3 of 3 failed frames"):
        averager.add(depth)


def test_unknown_method_is_rejected() -> None:
    with pytest.raises(ValueError, match="three_points"):
        estimate_floor(np.zeros((INTR.height, INTR.width), np.uint16), INTR, "lsq")
