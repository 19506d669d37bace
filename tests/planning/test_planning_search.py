"""Cell-level planners on hand-made grids, checked against a plain reference BFS."""

import numpy as np
import pytest
from planning_reference_bfs import reference_moves

from common.gridmap import OutsideGridError
from skills.planning import PASS_KNOWN_FREE, PASS_NOT_OBSTACLE, octile_cells, path_length_cells, plan_astar, plan_bfs


def maze(rows: list[str]) -> np.ndarray:
    return np.array([[ch == "#" for ch in row] for row in rows])


SERPENTINE = maze([
    "..........",
    "########..",
    "..........",
    "..########",
    "..........",
    "########..",
    "..........",
])


def assert_valid_path(cells: np.ndarray, blocked: np.ndarray, start, goal) -> None:
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    steps = np.abs(np.diff(cells, axis=0))
    assert np.all(steps.max(axis=1) == 1), "every step moves to an 8-neighbour"
    assert not blocked[cells[:, 0], cells[:, 1]].any(), "path never enters a blocked cell"


def test_bfs_on_serpentine_maze_takes_the_fewest_moves():
    start, goal = (0, 0), (6, 0)
    result = plan_bfs(SERPENTINE, None, start, goal)
    assert result.ok and result.pass_used == PASS_NOT_OBSTACLE
    assert_valid_path(result.cells, SERPENTINE, start, goal)
    assert len(result.cells) - 1 == reference_moves(SERPENTINE, start, goal)


def test_bfs_on_open_grid_needs_chebyshev_distance_moves():
    blocked = np.zeros((30, 40), dtype=bool)
    result = plan_bfs(blocked, None, (3, 2), (20, 37))
    assert len(result.cells) - 1 == max(20 - 3, 37 - 2)


def test_bfs_does_not_cut_diagonally_between_two_blocked_cells():
    blocked = maze([
        ".#.",
        "#..",
        "...",
    ])
    result = plan_bfs(blocked, None, (0, 0), (0, 2))
    assert not result.ok
    assert "unreachable" in result.reason


def test_bfs_prefers_known_free_route_and_says_so():
    blocked = np.zeros((5, 9), dtype=bool)
    known_free = np.zeros_like(blocked)
    known_free[4, :] = True  # a long known-free detour along the bottom row
    known_free[:, 0] = True
    known_free[:, 8] = True
    result = plan_bfs(blocked, known_free, (0, 0), (0, 8))
    assert result.ok and result.pass_used == PASS_KNOWN_FREE
    assert known_free[result.cells[:, 0], result.cells[:, 1]].all()


def test_goal_reachable_only_through_unknown_cells_is_found_in_second_pass():
    blocked = np.zeros((5, 9), dtype=bool)
    blocked[:, 4] = True
    blocked[2, 4] = False  # one gap, never seen free
    known_free = np.ones_like(blocked)
    known_free[:, 3:6] = False
    result = plan_bfs(blocked, known_free, (2, 0), (2, 8))
    assert result.ok
    assert result.pass_used == PASS_NOT_OBSTACLE
    assert_valid_path(result.cells, blocked, (2, 0), (2, 8))


def test_unreachable_goal_fails_with_reason():
    blocked = np.zeros((10, 10), dtype=bool)
    blocked[:, 5] = True
    for planner in (plan_bfs, plan_astar):
        result = planner(blocked, np.ones_like(blocked), (1, 1), (8, 8))
        assert not result.ok
        assert "unreachable" in result.reason and "(8, 8)" in result.reason
        assert len(result.cells) == 0


def test_goal_inside_obstacle_fails_with_reason():
    blocked = np.zeros((6, 6), dtype=bool)
    blocked[4, 4] = True
    result = plan_bfs(blocked, None, (0, 0), (4, 4))
    assert not result.ok and "goal" in result.reason and "obstacle" in result.reason


def test_goal_outside_the_grid_raises():
    with pytest.raises(OutsideGridError, match="goal"):
        plan_bfs(np.zeros((5, 5), dtype=bool), None, (0, 0), (5, 2))


def test_astar_on_open_grid_has_octile_length():
    blocked = np.zeros((30, 40), dtype=bool)
    result = plan_astar(blocked, None, (3, 2), (20, 37))
    assert result.ok
    assert result.length_cells == pytest.approx(octile_cells((3, 2), (20, 37)))
    assert path_length_cells(result.cells) == pytest.approx(result.length_cells)


def test_astar_is_never_longer_than_bfs_in_a_maze():
    start, goal = (0, 0), (6, 0)
    bfs = plan_bfs(SERPENTINE, None, start, goal)
    astar = plan_astar(SERPENTINE, None, start, goal)
    assert astar.ok
    assert_valid_path(astar.cells, SERPENTINE, start, goal)
    assert astar.length_cells <= bfs.length_cells + 1e-9


def test_astar_clearance_cost_pulls_the_path_off_a_wall():
    blocked = np.zeros((21, 40), dtype=bool)
    blocked[:, :] = False
    blocked[0, :] = True  # a wall along the top edge
    start, goal = (1, 0), (1, 39)
    cost = np.zeros(blocked.shape)
    cost[1, :] = 5.0  # hugging the wall is expensive
    cost[2, :] = 2.0
    plain = plan_astar(blocked, None, start, goal)
    careful = plan_astar(blocked, None, start, goal, cell_cost=cost)
    assert plain.cells[:, 0].max() == 1
    assert careful.cells[:, 0].max() >= 3


def test_without_unknown_fallback_a_route_through_unknown_fails_and_says_why():
    blocked = np.zeros((5, 9), dtype=bool)
    known_free = np.ones_like(blocked)
    known_free[:, 4] = False
    for planner in (plan_bfs, plan_astar):
        result = planner(blocked, known_free, (2, 0), (2, 8), allow_unknown=False)
        assert not result.ok
        assert "unknown cells not allowed" in result.reason
