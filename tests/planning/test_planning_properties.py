"""Property tests on random grids: every path is connected, 8-neighbour and clear of obstacles."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from planning_reference_bfs import reference_moves

from skills.planning import inflate, plan_astar, plan_bfs, prune_path, segments_clear


@st.composite
def random_grids(draw):
    height = draw(st.integers(3, 24))
    width = draw(st.integers(3, 24))
    seed = draw(st.integers(0, 2**31 - 1))
    density = draw(st.floats(0.0, 0.25))
    rng = np.random.default_rng(seed)
    occupied = rng.random((height, width)) < density
    blocked = inflate(occupied, draw(st.integers(0, 1)))
    known_free = rng.random((height, width)) < 0.7
    start = (int(rng.integers(height)), int(rng.integers(width)))
    goal = (int(rng.integers(height)), int(rng.integers(width)))
    blocked[start] = blocked[goal] = False
    return blocked, known_free, start, goal


@settings(max_examples=60, deadline=None)
@given(random_grids())
def test_every_found_path_is_connected_and_never_touches_a_blocked_cell(case):
    blocked, known_free, start, goal = case
    expected_moves = reference_moves(blocked, start, goal)
    for planner in (plan_bfs, plan_astar):
        result = planner(blocked, known_free, start, goal)
        assert result.ok == (expected_moves is not None), result.reason
        if not result.ok:
            continue
        cells = result.cells
        assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
        steps = np.abs(np.diff(cells, axis=0))
        assert np.all(steps.max(axis=1) == 1)
        assert not blocked[cells[:, 0], cells[:, 1]].any()
        diagonal = (steps[:, 0] == 1) & (steps[:, 1] == 1)
        corners = cells[:-1][diagonal]
        moves = (cells[1:] - cells[:-1])[diagonal]
        assert not blocked[corners[:, 0] + moves[:, 0], corners[:, 1]].any()
        assert not blocked[corners[:, 0], corners[:, 1] + moves[:, 1]].any()
        if planner is plan_bfs and result.pass_used == "not_obstacle":
            assert len(cells) - 1 == expected_moves


@settings(max_examples=60, deadline=None)
@given(random_grids())
def test_pruned_legs_never_cross_a_blocked_cell(case):
    blocked, known_free, start, goal = case
    result = plan_bfs(blocked, None, start, goal)
    if not result.ok:
        return
    waypoints = prune_path(blocked, result.cells)
    assert tuple(waypoints[0]) == start and tuple(waypoints[-1]) == goal
    dense = densify_cells(waypoints)
    assert not blocked[dense[:, 0], dense[:, 1]].any()
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        assert segments_clear(blocked, a, b[None, :])[0]


def densify_cells(waypoints: np.ndarray) -> np.ndarray:
    """Cells under finely sampled points of every leg, including both sides of exact corners."""
    out = [waypoints]
    for a, b in zip(waypoints[:-1], waypoints[1:], strict=True):
        t = np.linspace(0.0, 1.0, 400)[:, None]
        p = a + t * (b - a)
        for off in ((1e-4, 1e-4), (-1e-4, 1e-4), (1e-4, -1e-4), (-1e-4, -1e-4)):
            out.append(np.floor(p + 0.5 + np.array(off)).astype(int))
    return np.concatenate(out)
