"""What the free-space rule keeps per costmap (footprint lookups, the robot's own obstacle distance) and
the polyline's float path for short windows give exactly the answers worked out afresh."""

from __future__ import annotations

import numpy as np
import pytest

from common.gridmap import FREE, LOGODDS_MIN, GridGeometry
from skills.control import path as path_module
from skills.control.free_space import _footprint_offsets, footprint_seen_free, free_ahead, free_along_segment
from skills.control.path import Polyline
from skills.planning.costmap import build_costmap
from tests.control.corridor import corridor

GEOMETRY = GridGeometry(0.1, 80, 40, -1.0, -2.0)  # x -1..7, y -2..2
STRAIGHT = Polyline(np.array([[0.0, 0.0], [5.0, 0.0]]))


def test_footprint_lookup_is_every_footprint_cell_seen_free():
    rng = np.random.default_rng(3)
    log_odds = np.where(rng.random(GEOMETRY.shape) < 0.9, LOGODDS_MIN, 0.0).astype(np.float32)
    costmap = build_costmap(log_odds, GEOMETRY)
    dr, dc = _footprint_offsets(costmap.config.robot_radius_m, GEOMETRY.cell_size_m)
    rows, cols = np.indices(GEOMETRY.shape)
    fr, fc = rows[..., None] + dr, cols[..., None] + dc
    in_grid = (fr >= 0) & (fr < GEOMETRY.height) & (fc >= 0) & (fc < GEOMETRY.width)
    free = np.zeros(fr.shape, dtype=bool)
    free[in_grid] = costmap.classes[fr[in_grid], fc[in_grid]] == FREE
    assert np.array_equal(footprint_seen_free(costmap), free.all(axis=-1))


def test_each_costmap_answers_from_its_own_cells_in_any_order():
    near = build_costmap(corridor(GEOMETRY, free_until_x_m=2.0), GEOMETRY)
    far = build_costmap(corridor(GEOMETRY, free_until_x_m=6.0), GEOMETRY)
    for costmap, limit_m in [(near, 2.0), (far, 6.0), (near, 2.0), (far, 6.0)]:
        free = free_ahead(costmap, STRAIGHT, 0.0, (0.0, 0.0))
        assert free.reason == ("not seen free" if limit_m < 5.0 else "")
        assert free.distance_m == free_ahead(build_costmap(corridor(GEOMETRY, limit_m), GEOMETRY), STRAIGHT, 0.0,
                                             (0.0, 0.0)).distance_m


def test_the_robots_own_obstacle_distance_follows_the_robot():
    # After a stall the robot may stand nearer a wall than the clearance; it may go no nearer than it is.
    costmap = build_costmap(corridor(GEOMETRY, free_until_x_m=6.0, wall_x_m=1.0), GEOMETRY)
    for x in [0.75, 0.6, 0.75, 0.3, 0.75]:
        robot = (x, 0.0)
        kept = free_along_segment(costmap, robot, (0.95, 0.0))
        fresh = free_along_segment(build_costmap(corridor(GEOMETRY, 6.0, 1.0), GEOMETRY), robot, (0.95, 0.0))
        assert (kept.distance_m, kept.blocked_xy, kept.reason) == (fresh.distance_m, fresh.blocked_xy, fresh.reason)


def _zigzag(n: int) -> np.ndarray:
    x = np.linspace(0.0, 6.0, n)
    return np.stack([x, 0.4 * np.sin(3.0 * x) + 0.1 * (np.arange(n) % 2)], axis=1)


@pytest.mark.parametrize("points", [3, 9, 40])
def test_short_windows_in_floats_answer_as_numpy_does(points, monkeypatch):
    line = Polyline(_zigzag(points))
    rng = np.random.default_rng(points)
    queries = [(rng.uniform(-0.5, 6.5, 2), rng.uniform(-1.0, line.length_m), rng.uniform(0.0, 2.0))
               for _ in range(200)]

    def answers():
        out = []
        for xy, s_m, window_m in queries:
            whole, windowed = line.project(xy), line.project(xy, s_m, s_m + window_m)
            exit_found = line.exit_point(xy, 0.5, s_m)
            out.append((whole.s_m, whole.segment, whole.cross_track_m, tuple(whole.point_xy),
                        windowed.s_m, windowed.segment, windowed.cross_track_m, tuple(windowed.point_xy),
                        None if exit_found is None else (exit_found[0], tuple(exit_found[1]))))
        return out

    in_floats = answers()
    monkeypatch.setattr(path_module, "_FEW_SEGMENTS", 0)  # every window with numpy
    assert in_floats == answers()
