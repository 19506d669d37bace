"""The compiled searches against the scipy ones they replace (plan_*_reference) and a deque BFS.

BFS must give the very same path; the octile search a path of the same least cost (ties may pick
other cells); both the same reachability and the same pass. Without numba the kernels still run
here, as plain Python on the small grids, so their logic is checked on every install.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from planning_reference_bfs import reference_moves

from skills.planning import clearance_cost, inflate, kernels, plan_astar, plan_bfs
from skills.planning.search import path_length_cells, plan_astar_reference, plan_bfs_reference


def path_cost(cells: np.ndarray, cell_cost: np.ndarray | None) -> float:
    """Move length x (1 + cost of the entered cell), summed: what plan_astar minimises."""
    if cell_cost is None:
        return path_length_cells(cells)
    steps = np.abs(np.diff(cells, axis=0))
    lengths = np.where((steps[:, 0] == 1) & (steps[:, 1] == 1), math.sqrt(2.0), 1.0)
    return float(np.sum(lengths * (1.0 + cell_cost[cells[1:, 0], cells[1:, 1]])))


def assert_valid(cells: np.ndarray, passable: np.ndarray, start, goal) -> None:
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    assert passable[cells[:, 0], cells[:, 1]].all()
    steps = np.diff(cells, axis=0)
    assert np.all(np.abs(steps).max(axis=1, initial=1) == 1)
    diagonal = (steps[:, 0] != 0) & (steps[:, 1] != 0)
    corners, moves = cells[:-1][diagonal], steps[diagonal]
    assert passable[corners[:, 0] + moves[:, 0], corners[:, 1]].all(), "no corner cutting"
    assert passable[corners[:, 0], corners[:, 1] + moves[:, 1]].all(), "no corner cutting"


def rooms(size: int, seed: int) -> np.ndarray:
    """Occupied mask: walls every 8-14 cells with door gaps, some walls missing, a few boxes."""
    rng = np.random.default_rng(seed)
    occupied = np.zeros((size, size), dtype=bool)
    for axis in (0, 1):
        line = int(rng.integers(4, 10))
        while line < size - 3:
            wall = np.ones(size, dtype=bool)
            start = 0
            while start < size:
                length = int(rng.integers(8, 15))
                if rng.random() < 0.7:  # a door in this stretch, else solid or missing
                    door = int(rng.integers(start, start + max(1, length - 3)))
                    wall[door:door + int(rng.integers(3, 7))] = False
                elif rng.random() < 0.3:
                    wall[start:start + length] = False
                start += length
            if axis == 0:
                occupied[line, :] |= wall
            else:
                occupied[:, line] |= wall
            line += int(rng.integers(8, 15))
    for _ in range(size * size // 400):
        r, c = rng.integers(0, size, size=2)
        occupied[r:r + int(rng.integers(1, 4)), c:c + int(rng.integers(1, 4))] = True
    occupied[:3, :3] = occupied[-3:, -3:] = False
    return occupied


@st.composite
def grids(draw):
    """Random scatter or rooms, with a known-free mask, a start and a goal (both not blocked)."""
    height = draw(st.integers(2, 30))
    width = draw(st.integers(2, 30))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    if draw(st.booleans()):
        occupied = rng.random((height, width)) < draw(st.floats(0.0, 0.45))
    else:
        occupied = rooms(max(height, width), seed)[:height, :width]
    blocked = inflate(occupied, draw(st.integers(0, 1)))
    known_free = rng.random((height, width)) < draw(st.floats(0.3, 1.0))
    start = (int(rng.integers(height)), int(rng.integers(width)))
    goal = (int(rng.integers(height)), int(rng.integers(width)))
    blocked[start] = blocked[goal] = False
    return blocked, known_free, start, goal, rng


def cost_fields(blocked: np.ndarray, rng) -> list[np.ndarray | None]:
    """No cost, all-zero cost, the planner's clearance cost, a few levels, a continuous one."""
    levels = rng.choice([0.0, 0.0, 0.5, 1.0, 3.0], size=blocked.shape)
    return [None, np.zeros(blocked.shape), clearance_cost(blocked, 0.1, reach_m=0.5, weight=2.0),
            levels, rng.random(blocked.shape) * 4.0]


@settings(max_examples=150, deadline=None)
@given(grids())
def test_bfs_returns_the_reference_path_cell_for_cell(case):
    blocked, known_free, start, goal, _ = case
    for kf in (None, known_free):
        new = plan_bfs(blocked, kf, start, goal)
        old = plan_bfs_reference(blocked, kf, start, goal)
        assert (new.ok, new.pass_used, new.reason) == (old.ok, old.pass_used, old.reason)
        np.testing.assert_array_equal(new.cells, old.cells)
        if kf is None:
            moves = reference_moves(blocked, start, goal)
            assert new.ok == (moves is not None)
            if new.ok:
                assert len(new.cells) - 1 == moves


@settings(max_examples=150, deadline=None)
@given(grids())
def test_astar_matches_the_reference_cost_with_and_without_cell_cost(case):
    blocked, known_free, start, goal, rng = case
    for cost in cost_fields(blocked, rng):
        for kf in (None, known_free):
            new = plan_astar(blocked, kf, start, goal, cell_cost=cost)
            old = plan_astar_reference(blocked, kf, start, goal, cell_cost=cost)
            assert (new.ok, new.pass_used, new.reason) == (old.ok, old.pass_used, old.reason)
            if not new.ok:
                continue
            passable = ~blocked if kf is None or new.pass_used != "known_free" else (~blocked & kf)
            passable[start] = passable[goal] = True
            assert_valid(new.cells, passable, start, goal)
            assert path_cost(new.cells, cost) == pytest.approx(path_cost(old.cells, cost), rel=1e-12, abs=1e-9)
            assert new.length_cells == pytest.approx(path_length_cells(new.cells))


@settings(max_examples=80, deadline=None)
@given(grids())
def test_kernels_agree_with_the_reference_searches_even_uncompiled(case):
    """The kernels' own functions (compiled or plain Python) on one pass over not-blocked cells."""
    blocked, _, start, goal, rng = case
    passable = ~blocked
    reference = plan_bfs_reference(blocked, None, start, goal)
    for bfs in (kernels.bfs_path, uncompiled_bfs):
        cells = bfs(passable, start, goal)
        assert (cells is not None) == reference.ok
        if cells is not None:
            np.testing.assert_array_equal(cells, reference.cells)
    for cost in cost_fields(blocked, rng):
        reference = plan_astar_reference(blocked, None, start, goal, cell_cost=cost)
        padded = None if cost is None else kernels.padded_cost(cost)
        for search in (kernels.octile_path, uncompiled_octile):
            cells = search(passable, start, goal, padded)
            assert (cells is not None) == reference.ok
            if cells is not None:
                assert_valid(cells, passable, start, goal)
                expected = path_cost(reference.cells, cost)
                assert path_cost(cells, cost) == pytest.approx(expected, rel=1e-12, abs=1e-9)


def uncompiled_bfs(passable, start, goal):
    """kernels.bfs_path with the kernel's plain Python function, numba or not."""
    if not (passable[start] and passable[goal]):
        return None
    code = kernels.byte_grid(passable)
    pw, s, g = kernels._ids(code, start, goal)
    flat = code.ravel()
    return kernels._walk_kernel(flat, pw, s, g, 0) if kernels._bfs_kernel(flat, pw, s, g) else None


def uncompiled_octile(passable, start, goal, cost=None):
    """kernels.octile_path with the kernels' plain Python functions, numba or not."""
    if not (passable[start] and passable[goal]):
        return None
    code = kernels.byte_grid(passable)
    pw, s, g = kernels._ids(code, start, goal)
    flat = code.ravel()
    if cost is None:
        found = kernels._octile_kernel(flat, pw, s, g)
    else:
        status = kernels._levels_kernel(flat, cost, pw, s, g, kernels.MAX_COST_LEVELS)
        if status < 0:
            flat = kernels.byte_grid(passable).ravel()
            status = int(kernels._astar_kernel(flat, cost, pw, s, g))
        found = status > 0
    return kernels._walk_kernel(flat, pw, s, g, kernels.SETTLED) if found else None


@pytest.mark.parametrize("seed", [0, 2, 3, 5])
def test_rooms_grid_of_160_cells_agrees_with_the_reference_corner_to_corner(seed):
    blocked = rooms(160, seed)
    start, goal = (0, 0), (159, 159)
    new, old = plan_bfs(blocked, None, start, goal), plan_bfs_reference(blocked, None, start, goal)
    assert new.ok and old.ok
    np.testing.assert_array_equal(new.cells, old.cells)
    cost = clearance_cost(blocked, 0.1)
    for cell_cost in (None, cost):
        new = plan_astar(blocked, ~blocked, start, goal, cell_cost=cell_cost)
        old = plan_astar_reference(blocked, ~blocked, start, goal, cell_cost=cell_cost)
        assert new.ok and (new.pass_used, new.ok) == (old.pass_used, old.ok)
        assert path_cost(new.cells, cell_cost) == pytest.approx(path_cost(old.cells, cell_cost), rel=1e-12)


def test_start_equal_to_goal_is_a_one_cell_path():
    blocked = np.zeros((4, 5), dtype=bool)
    for planner in (plan_bfs, plan_astar):
        result = planner(blocked, None, (2, 3), (2, 3))
        assert result.ok and result.cells.tolist() == [[2, 3]] and result.length_cells == 0.0


def test_ties_on_an_open_grid_bfs_as_the_reference_octile_straight_moves_first():
    """BFS ties: the reference's path. Octile ties: of the equally short paths, the kernel's
    Dijkstra settles straight moves before diagonal ones at equal cost."""
    blocked = np.zeros((6, 6), dtype=bool)
    bfs = plan_bfs(blocked, None, (0, 0), (0, 5))
    np.testing.assert_array_equal(bfs.cells, plan_bfs_reference(blocked, None, (0, 0), (0, 5)).cells)
    astar = plan_astar(blocked, None, (0, 0), (2, 5))
    assert astar.length_cells == pytest.approx(3.0 + 2.0 * math.sqrt(2.0))


def test_without_kernels_the_planners_are_the_reference(monkeypatch):
    monkeypatch.setenv("SK8O_PLANNING_KERNELS", "0")
    assert not kernels.available()
    blocked = inflate(rooms(40, 1), 1)
    blocked[0, 0] = blocked[39, 39] = False
    cost = clearance_cost(blocked, 0.1)
    for planner, reference, kwargs in ((plan_bfs, plan_bfs_reference, {}),
                                       (plan_astar, plan_astar_reference, {"cell_cost": cost})):
        new = planner(blocked, None, (0, 0), (39, 39), **kwargs)
        old = reference(blocked, None, (0, 0), (39, 39), **kwargs)
        assert new.ok == old.ok
        np.testing.assert_array_equal(new.cells, old.cells)


def test_byte_grid_marks_the_padding_ring_blocked():
    code = kernels.byte_grid(np.array([[True, False]]))
    assert code.tolist() == [[254, 254, 254, 254], [254, 255, 254, 254], [254, 254, 254, 254]]


def test_a_cost_of_many_levels_falls_back_to_astar_with_the_same_cost():
    rng = np.random.default_rng(5)
    blocked = inflate(rooms(48, 0), 1)
    blocked[0, 0] = blocked[47, 47] = False
    code = kernels.byte_grid(~blocked)
    pw, s, g = kernels._ids(code, (0, 0), (47, 47))
    for cost, levels in ((np.round(rng.random(blocked.shape) * 3.0, 1), 31), (rng.random(blocked.shape), None)):
        status = kernels.PLAIN.levels(kernels.byte_grid(~blocked).ravel(), kernels.padded_cost(cost), pw, s, g,
                                 kernels.MAX_COST_LEVELS)
        assert status == (1 if levels else -1)
        new = plan_astar(blocked, None, (0, 0), (47, 47), cell_cost=cost)
        old = plan_astar_reference(blocked, None, (0, 0), (47, 47), cell_cost=cost)
        assert new.ok and old.ok
        assert path_cost(new.cells, cost) == pytest.approx(path_cost(old.cells, cost), rel=1e-12)


def test_a_rerun_can_ask_for_the_searches_its_recording_was_made_with():
    from skills.planning import kernels

    outside = kernels.implementation()
    with kernels.searches("scipy"):
        assert kernels.implementation() == "scipy" and not kernels.available()
        with kernels.searches("numba"):
            assert kernels.implementation() == outside  # numba where it is installed, else scipy
    assert kernels.implementation() == outside
