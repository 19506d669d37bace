"""Back-projection through the ray table, transforms into the map and the height band."""

from __future__ import annotations

import math

import numpy as np
import pytest
from synthetic_depth import T_world_camera_at, render_depth

from common.camera import D455_640x480
from common.geometry import invert_transform
from perception.mapping.binning import project_depth
from perception.pointcloud import RayTable, backproject, height_band_mask, map_points

INTR = D455_640x480.scaled(160, 120)


def test_backprojected_point_reprojects_to_its_pixel() -> None:
    depth = np.zeros((INTR.height, INTR.width), np.uint16)
    depth[30, 100] = 2500
    points = backproject(depth, RayTable.build(INTR))
    assert points.shape == (1, 3)
    x, y, z = points[0]
    assert z == pytest.approx(2.5)
    assert x / z * INTR.fx + INTR.cx == pytest.approx(100, abs=1e-3)
    assert y / z * INTR.fy + INTR.cy == pytest.approx(30, abs=1e-3)


def test_floor_pixels_land_on_map_floor_and_walls_in_the_band() -> None:
    T = T_world_camera_at(0.0, 0.0, 0.45, yaw_rad=0.4, pitch_rad=math.radians(7.0))
    depth = render_depth(INTR, T, boxes=[(2.0, -5.0, 0.0, 2.2, 5.0, 2.0)])
    points = map_points(depth, RayTable.build(INTR), T)
    band = height_band_mask(points)
    in_front_of_wall = points[:, 0] < 1.99
    assert in_front_of_wall.sum() > 1000
    assert np.all(np.abs(points[in_front_of_wall, 2]) < 0.01)
    wall = points[band]
    assert len(wall) > 100
    assert np.all(np.abs(wall[:, 0] - 2.0) < 0.01)
    assert wall[:, 2].min() >= 0.05 and wall[:, 2].max() <= 1.0


def test_stride_keeps_every_other_pixel() -> None:
    rays = RayTable.build(INTR, stride=2)
    assert rays.shape == (60, 80)
    depth = np.full((INTR.height, INTR.width), 1000, np.uint16)
    assert len(backproject(depth, rays)) == 60 * 80


def test_fused_projection_matches_point_transform() -> None:
    T = T_world_camera_at(0.3, -0.2, 0.45, yaw_rad=-0.6, pitch_rad=0.1, roll_rad=0.02)
    depth = render_depth(INTR, T, boxes=[(1.5, -1.0, 0.0, 1.7, 1.0, 0.6)])
    rays = RayTable.build(INTR)
    projected = project_depth(depth, rays, T)
    valid = depth > 0
    fused = np.stack([projected.x_m[valid], projected.y_m[valid], projected.z_m[valid]], axis=1)
    np.testing.assert_allclose(fused, map_points(depth, rays, T), atol=1e-4)
    # and the camera-frame points are where the renderer put them
    p_world = np.c_[fused, np.ones(len(fused))]
    assert np.allclose((invert_transform(T) @ p_world.T)[2], depth[valid] * 1e-3, atol=1e-4)


def test_wrong_image_size_is_reported() -> None:
    with pytest.raises(ValueError, match="160x120"):
        backproject(np.zeros((10, 10), np.uint16), RayTable.build(INTR))


def test_inverted_band_is_rejected() -> None:
    with pytest.raises(ValueError, match="min < max"):
        height_band_mask(np.zeros((1, 3), np.float32), 1.0, 0.5)


def test_fast_window_index_agrees_with_grid_geometry() -> None:
    from common.gridmap import GridGeometry
    from perception.mapping.binning import _window_flat_index

    window = GridGeometry(0.1, 37, 23, -1.85, 0.35)
    rng = np.random.default_rng(2)
    x = rng.uniform(-1.85, -1.85 + 3.7 - 1e-4, 5000).astype(np.float32)
    y = rng.uniform(0.35, 0.35 + 2.3 - 1e-4, 5000).astype(np.float32)
    row, col = window.cell_of(x, y)
    # float32 rounding may move a point lying within 1e-5 m of a cell edge to the neighbour
    agree = _window_flat_index(x, y, window) == row * 37 + col
    assert agree.mean() > 0.999
