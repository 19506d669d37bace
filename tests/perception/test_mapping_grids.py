"""Count and log-odds grids: hits, misses, clamping, thresholds and growth."""

from __future__ import annotations

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from perception.mapping.binning import FrameBins
from perception.mapping.grids import CountConfig, CountGrid, LogOddsConfig, LogOddsGrid, MapFullError

GEOMETRY = GridGeometry(0.1, 20, 10, 0.0, 0.0)


def bins_with(points_at: dict[tuple[int, int], float], seen: list[tuple[int, int]] = ()) -> FrameBins:
    """A frame seen from cell (5, 0.5) with in-band points in some cells."""
    band = np.zeros(GEOMETRY.shape, np.float32)
    visible = np.zeros(GEOMETRY.shape, bool)
    for (r, c), n in points_at.items():
        band[r, c] = n
        visible[r, c] = True
    for r, c in seen:
        visible[r, c] = True
    return FrameBins(GEOMETRY, 0, 0, band, visible, (5.5, 0.5))


def test_hit_grows_with_point_count_up_to_the_cap() -> None:
    grid = LogOddsGrid(GEOMETRY)
    grid.integrate(bins_with({(5, 10): 10.0, (5, 12): 1000.0, (2, 10): 2.0}))
    log_odds = grid.log_odds()
    assert log_odds[5, 10] == pytest.approx(0.85 * 10 / 20)
    assert log_odds[5, 12] == pytest.approx(1.7)
    assert log_odds[2, 10] < 0  # below min_points: not a hit, the ray through it clears it


def test_ray_cells_get_one_miss_per_frame_and_clamp_at_the_minimum() -> None:
    grid = LogOddsGrid(GEOMETRY)
    grid.integrate(bins_with({}, seen=[(5, 15)]))
    assert grid.log_odds()[5, 5] == pytest.approx(-0.41)
    for _ in range(20):
        grid.integrate(bins_with({}, seen=[(5, 15)]))
    assert grid.log_odds()[5, 5] == pytest.approx(LOGODDS_MIN)
    assert grid.log_odds()[5, 16] == 0.0  # beyond the ray's end: unknown


def test_repeated_hits_clamp_at_the_maximum() -> None:
    grid = LogOddsGrid(GEOMETRY)
    for _ in range(10):
        grid.integrate(bins_with({(5, 10): 500.0}))
    assert grid.log_odds()[5, 10] == pytest.approx(LOGODDS_MAX)


def test_cells_behind_this_frames_hit_are_not_cleared() -> None:
    grid = LogOddsGrid(GEOMETRY)
    grid.integrate(bins_with({(5, 10): 500.0}, seen=[(5, 15)]))
    log_odds = grid.log_odds()
    assert (log_odds[5, 1:10] < 0).all()
    assert (log_odds[5, 11:] == 0).all()


def test_count_grid_needs_the_noise_threshold_and_keeps_free_space() -> None:
    grid = CountGrid(GEOMETRY, CountConfig(noise_threshold_points=40))
    grid.integrate(bins_with({(5, 10): 30.0}, seen=[(5, 15)]))
    assert not grid.occupied[5, 10] and grid.known_free[5, 10]
    grid.integrate(bins_with({(5, 10): 30.0}))
    assert grid.occupied[5, 10] and not grid.known_free[5, 10]
    log_odds = grid.log_odds()
    assert log_odds[5, 10] == LOGODDS_MAX and log_odds[5, 5] == LOGODDS_MIN and log_odds[0, 19] == 0.0


def test_growing_keeps_every_cell_at_its_map_position() -> None:
    grid = LogOddsGrid(GEOMETRY, grow_step_m=1.0)
    grid.integrate(bins_with({(5, 10): 500.0}))
    x, y = GEOMETRY.centre_of(5, 10)
    assert grid.ensure_covers(-0.5, -0.5, 2.5, 0.5)
    g = grid.geometry
    assert g.origin_x_m == pytest.approx(-1.0) and g.origin_y_m == pytest.approx(-1.0)
    assert g.width == 40 and g.height == 20
    row, col = g.checked_cell(float(x), float(y))
    assert grid.log_odds()[row, col] == pytest.approx(1.7)
    assert not grid.ensure_covers(0.0, 0.0, 1.0, 0.5)


def test_growing_past_the_limit_is_refused() -> None:
    grid = LogOddsGrid(GEOMETRY, grow_step_m=1.0, max_size_m=5.0)
    with pytest.raises(MapFullError, match="5 m limit"):
        grid.ensure_covers(0.0, 0.0, 10.0, 0.5)


def test_stop_above_keeps_confident_obstacles_from_being_cleared() -> None:
    grid = LogOddsGrid(GEOMETRY, LogOddsConfig(stop_above=1.0))
    grid.integrate(bins_with({(5, 10): 500.0}))
    grid.integrate(bins_with({}, seen=[(5, 15)]))
    assert grid.log_odds()[5, 10] == pytest.approx(1.7)
    assert grid.log_odds()[5, 12] == 0.0


def test_depth_noise_spill_next_to_a_wall_is_not_a_hit() -> None:
    from perception.mapping.binning import suppress_range_smear

    points = np.zeros(GEOMETRY.shape, np.float32)
    points[5, 10] = 800.0  # the wall, straight ahead of the camera at (5.5, 0.5)
    points[5, 9] = 120.0  # noise spilled towards the camera
    points[5, 11] = 100.0  # ... and behind the wall
    points[2, 12] = 300.0  # a leg in a cell of its own
    points[6, 10] = 700.0  # the wall continues sideways
    kept = suppress_range_smear(points, (5.5, 0.5), 0.5)
    assert kept[5, 10] == 800.0 and kept[2, 12] == 300.0 and kept[6, 10] == 700.0
    assert kept[5, 9] == 0.0 and kept[5, 11] == 0.0


def test_an_obstacle_inside_the_cameras_minimum_range_is_remembered_not_cleared() -> None:
    grid = LogOddsGrid(GEOMETRY)
    grid.integrate(bins_with({(5, 4): 500.0}))  # a box seen 0.35 m ahead of the camera (cell col 0.5)
    assert grid.log_odds()[5, 4] > 0
    for _ in range(10):  # now too close: its depth is invalid and rays to the wall beyond pass over it
        grid.integrate(bins_with({}, seen=[(5, 15)]))
    assert grid.log_odds()[5, 4] == pytest.approx(1.7)
    assert grid.log_odds()[5, 10] == pytest.approx(LOGODDS_MIN)  # beyond the blind range: cleared


def test_free_cells_inside_the_blind_range_are_still_cleared() -> None:
    grid = LogOddsGrid(GEOMETRY)
    grid.integrate(bins_with({}, seen=[(5, 15)]))
    assert grid.log_odds()[5, 2] == pytest.approx(-0.41)
