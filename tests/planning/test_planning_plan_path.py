"""plan_path on log-odds grids in map coordinates: inflation, snapping, pruning, errors."""

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry, OutsideGridError
from skills.planning import PASS_NOT_OBSTACLE, PlanningError, inflate, plan_path, segments_clear

GEOMETRY = GridGeometry.centred(6.0, 6.0, 0.1)


def free_room() -> np.ndarray:
    return np.full(GEOMETRY.shape, LOGODDS_MIN, dtype=np.float32)


def put_wall(grid: np.ndarray, x_m: float, y0_m: float, y1_m: float) -> None:
    rows, cols = GEOMETRY.cell_of(np.full(50, x_m), np.linspace(y0_m, y1_m, 50))
    grid[rows, cols] = LOGODDS_MAX


@pytest.mark.parametrize("planner", ["bfs", "astar"])
def test_path_goes_around_a_wall_and_keeps_inflation_clearance(planner):
    grid = free_room()
    put_wall(grid, 1.0, -2.0, 1.5)
    result = plan_path(grid, GEOMETRY, (0.0, 0.0), (2.0, 0.0), planner=planner)
    assert result.ok, result.reason
    occupied = grid > 1.0
    blocked = inflate(occupied, 2)
    assert not blocked[result.cells[:, 0], result.cells[:, 1]].any()
    # Every pruned leg stays clear of the inflated wall.
    rows, cols = GEOMETRY.cell_of(result.path_xy[:, 0], result.path_xy[:, 1])
    waypoints = np.stack([rows, cols], axis=1)
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        assert segments_clear(blocked, a, b[None, :])[0]
    assert result.path_xy[:, 1].max() > 1.5  # it went round the top end of the wall
    assert result.length_m > 2.0 * np.hypot(1.0, 1.7)


def test_pruned_path_on_open_floor_is_one_straight_leg():
    result = plan_path(free_room(), GEOMETRY, (-2.0, -1.0), (2.0, 1.5))
    assert result.ok
    assert len(result.path_xy) == 2
    assert result.length_m == pytest.approx(np.hypot(4.0, 2.5), abs=0.15)


def test_start_inside_inflation_snaps_to_nearest_free_cell_and_reports_it():
    grid = free_room()
    put_wall(grid, 0.0, -1.0, 1.0)
    result = plan_path(grid, GEOMETRY, (0.15, 0.0), (2.0, 0.0))
    assert result.ok
    assert result.start_snapped and not result.goal_snapped
    assert "start moved" in result.reason
    x0, _ = GEOMETRY.centre_of(result.cells[0, 0], result.cells[0, 1])
    assert x0 > 0.2


def test_goal_deep_inside_obstacle_fails_with_snap_reason():
    grid = free_room()
    rows, cols = GEOMETRY.cell_of(np.array([1.0]), np.array([1.0]))
    grid[rows[0] - 5:rows[0] + 6, cols[0] - 5:cols[0] + 6] = LOGODDS_MAX
    result = plan_path(grid, GEOMETRY, (0.0, 0.0), (1.0, 1.0), snap_tolerance_m=0.3)
    assert not result.ok
    assert "goal" in result.reason and "inflated obstacle" in result.reason


def test_goal_outside_grid_raises_outside_grid_error():
    with pytest.raises(OutsideGridError, match="outside the grid"):
        plan_path(free_room(), GEOMETRY, (0.0, 0.0), (5.0, 0.0))


def test_unknown_map_is_planned_through_in_second_pass():
    grid = np.zeros(GEOMETRY.shape, dtype=np.float32)  # all unknown
    result = plan_path(grid, GEOMETRY, (0.0, 0.0), (1.0, 1.0))
    assert result.ok and result.pass_used == PASS_NOT_OBSTACLE


def test_unknown_planner_name_is_rejected():
    with pytest.raises(PlanningError, match="planner must be one of"):
        plan_path(free_room(), GEOMETRY, (0.0, 0.0), (1.0, 1.0), planner="rrt")


def test_plan_round_trips_through_the_plan_path_message():
    from skills.planning import msg_to_path, plan_to_msg

    result = plan_path(free_room(), GEOMETRY, (-2.0, -1.0), (2.0, 1.5))
    msg = plan_to_msg(result, (-2.0, -1.0), (2.0, 1.5), stamp_ns=123, plan_id=4, trigger="initial")
    again = type(msg).FromString(msg.SerializeToString())
    assert np.array_equal(msg_to_path(again), result.path_xy)
    assert (again.ok, again.planner, again.search_pass, again.plan_id) == (True, "bfs", "known_free", 4)


def test_inflation_in_cells_overrides_metres():
    grid = free_room()
    put_wall(grid, 0.5, -1.0, 1.0)
    # Start 0.3 m from the wall: free with 2 cells of inflation, inside it with 4 (no snap room).
    thin = plan_path(grid, GEOMETRY, (0.2, 0.0), (2.0, 0.0), inflation_cells=2, snap_tolerance_m=0.0)
    thick = plan_path(grid, GEOMETRY, (0.2, 0.0), (2.0, 0.0), inflation_cells=4, snap_tolerance_m=0.0)
    assert thin.ok
    assert not thick.ok and "start" in thick.reason
