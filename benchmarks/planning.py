"""Planner timing: the compiled searches beside the scipy ones they replace and a Python deque BFS.

Grids of 200 x 200 (the thesis' 20 x 20 m at 10 cm) and 1000 x 1000 cells (100 x 100 m): rooms
of 3-6 m with 1-cell walls, door gaps of 0.8-1.2 m, a tenth of the walls missing (open plan),
and furniture boxes; inflated by 2 cells as the thesis does; start and goal in opposite corners.
"new" is skills.planning.search.plan_bfs / plan_astar (numba kernels when numba is installed),
"was" the scipy searches plan_bfs_reference / plan_astar_reference that were the planner before.
Every planner runs on the same grids in the same process, repeats interleaved so the noise of a
shared machine falls on both alike; figures are medians. The results are checked: BFS paths
equal to the reference's and as long as the deque BFS's, A* costs equal to the reference's.

Run: python3 benchmarks/planning.py
"""

from __future__ import annotations

import math
import os
import statistics
import time
from collections import deque
from collections.abc import Callable

import numpy as np

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from skills.planning import clearance_cost, inflate, kernels, plan_path
from skills.planning.search import forget_grid_graph, plan_astar, plan_astar_reference, plan_bfs, plan_bfs_reference

GOAL_MS = {"bfs1000": 20.0, "astar1000": 40.0, "bfs200": 1.0}


def rooms_world(size: int, seed: int) -> np.ndarray:
    """Occupied mask of a floor plan: rooms of 30-60 cells, walls with door gaps, furniture."""
    rng = np.random.default_rng(seed)
    occupied = np.zeros((size, size), dtype=bool)

    def wall_lines() -> list[int]:
        lines = [int(rng.integers(30, 61))]
        while lines[-1] + 30 < size - 20:
            lines.append(lines[-1] + int(rng.integers(30, 61)))
        return lines

    rows, cols = wall_lines(), wall_lines()
    row_edges, col_edges = [0, *rows, size], [0, *cols, size]
    for axis, lines, edges in ((0, rows, col_edges), (1, cols, row_edges)):
        for line in lines:
            for a, b in zip(edges[:-1], edges[1:], strict=True):
                u = rng.random()
                if u < 0.1:
                    continue  # open plan: no wall along this room side
                segment = np.ones(b - a, dtype=bool)
                if u < 0.75:  # a door, 8-12 cells, somewhere along the side
                    width = int(rng.integers(8, 13))
                    at = int(rng.integers(3, max(4, b - a - width - 3)))
                    segment[at:at + width] = False
                if axis == 0:
                    occupied[line, a:b] |= segment
                else:
                    occupied[a:b, line] |= segment
    for _ in range(int(size * size * 0.05 / 36)):  # furniture: about 5 % of the floor
        h, w = rng.integers(2, 10, size=2)
        r, c = rng.integers(0, size - 1, size=2)
        occupied[r:r + h, c:c + w] = True
    margin = max(4, size // 40)
    occupied[:margin, :margin] = False
    occupied[-margin:, -margin:] = False
    return occupied


def solvable_world(size: int) -> np.ndarray:
    """The first seeded floor plan whose opposite corners connect after inflation."""
    for seed in range(100):
        occupied = rooms_world(size, seed)
        if plan_bfs_reference(inflate(occupied, 2), None, (1, 1), (size - 2, size - 2)).ok:
            return occupied
    raise SystemExit(f"no solvable {size} x {size} floor plan in 100 seeds")


def python_bfs(blocked: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> int | None:
    """Plain 8-connected deque BFS over Python lists: the baseline (same no-corner-cut rule)."""
    height, width = blocked.shape
    grid = blocked.tolist()
    parent: list[list[tuple[int, int] | None]] = [[None] * width for _ in range(height)]
    parent[start[0]][start[1]] = start
    queue = deque([start])
    moves = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
    while queue:
        r, c = queue.popleft()
        if (r, c) == goal:
            break
        for dr, dc in moves:
            nr, nc = r + dr, c + dc
            if 0 <= nr < height and 0 <= nc < width and not grid[nr][nc] and parent[nr][nc] is None:
                if dr and dc and (grid[r + dr][c] or grid[r][c + dc]):
                    continue
                parent[nr][nc] = (r, c)
                queue.append((nr, nc))
    if parent[goal[0]][goal[1]] is None:
        return None
    n, node = 0, goal
    while node != start:
        step = parent[node[0]][node[1]]
        assert step is not None
        node = step
        n += 1
    return n + 1


def path_cost(cells: np.ndarray, cell_cost: np.ndarray | None) -> float:
    steps = np.abs(np.diff(cells, axis=0))
    lengths = np.where((steps[:, 0] == 1) & (steps[:, 1] == 1), math.sqrt(2.0), 1.0)
    return float(np.sum(lengths * (1.0 if cell_cost is None else 1.0 + cell_cost[cells[1:, 0], cells[1:, 1]])))


def timed_pair(new: Callable[[], object], old: Callable[[], object], repeats: int,
               old_repeats: int | None = None) -> tuple[float, float, object, object]:
    """Median ms of ``new`` and ``old``, calls interleaved; each warmed up once (the result kept)."""
    new_result, old_result = new(), old()
    new_times: list[float] = []
    old_times: list[float] = []
    for i in range(repeats):
        for fn, times, n in ((new, new_times, repeats), (old, old_times, old_repeats or repeats)):
            if i < n:
                t0 = time.perf_counter()
                fn()
                times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(new_times), statistics.median(old_times), new_result, old_result


def reference_kernels_off(fn: Callable[[], object]) -> Callable[[], object]:
    """``fn`` run with the compiled kernels turned off: plan_path over the reference searches."""
    def run() -> object:
        os.environ["SK8O_PLANNING_KERNELS"] = "0"
        try:
            return fn()
        finally:
            del os.environ["SK8O_PLANNING_KERNELS"]
    return run


def main() -> None:
    os.environ.pop("SK8O_PLANNING_KERNELS", None)
    backend = "numba kernels" if kernels.available() else "numba not installed: new = reference"
    rows: list[tuple[str, str, float, float, int, float, str]] = []
    headline: dict[str, tuple[float, float]] = {}
    for size, repeats, slow_repeats in ((200, 60, 20), (1000, 9, 5)):
        blocked = inflate(solvable_world(size), 2)
        start, goal = (1, 1), (size - 2, size - 2)
        grid_name = f"{size}x{size}"
        cost = clearance_cost(blocked, 0.1)
        cases: list[tuple[str, Callable[[], object], Callable[[], object], np.ndarray | None, int]] = [
            ("bfs", lambda b=blocked, s=start, g=goal: plan_bfs(b, None, s, g),
             lambda b=blocked, s=start, g=goal: plan_bfs_reference(b, None, s, g), None, repeats),
            ("bfs two-pass", lambda b=blocked, s=start, g=goal: plan_bfs(b, ~b, s, g),
             lambda b=blocked, s=start, g=goal: plan_bfs_reference(b, ~b, s, g), None, repeats),
            ("astar octile", lambda b=blocked, s=start, g=goal: plan_astar(b, None, s, g),
             lambda b=blocked, s=start, g=goal: plan_astar_reference(b, None, s, g), None, repeats),
            ("astar clearance", lambda b=blocked, s=start, g=goal, c=cost: plan_astar(b, None, s, g, cell_cost=c),
             lambda b=blocked, s=start, g=goal, c=cost: plan_astar_reference(b, None, s, g, cell_cost=c),
             cost, slow_repeats),
        ]
        for name, new_fn, old_fn, cell_cost, n in cases:
            # The reference searches keep the last graph for a replan on an unchanged map; every timed
            # baseline call builds its own, as the planner did before.
            def baseline(search=old_fn):
                forget_grid_graph()
                return search()
            new_ms, old_ms, new, old = timed_pair(new_fn, baseline, n, min(n, slow_repeats))
            assert hasattr(new, "cells") and hasattr(old, "cells")
            if not (new.ok and old.ok):
                raise SystemExit(f"{grid_name} {name}: no path ({new.reason} / {old.reason})")
            if name.startswith("bfs"):
                if not np.array_equal(new.cells, old.cells):
                    raise SystemExit(f"{grid_name} {name}: BFS path differs from the reference")
            elif not math.isclose(path_cost(new.cells, cell_cost), path_cost(old.cells, cell_cost), rel_tol=1e-12):
                raise SystemExit(f"{grid_name} {name}: cost {path_cost(new.cells, cell_cost)} != reference "
                                 f"{path_cost(old.cells, cell_cost)}")
            rows.append((grid_name, name, new_ms, old_ms, len(new.cells), path_cost(new.cells, cell_cost),
                         str(new.pass_used)))
            if name == "bfs":
                headline[f"bfs{size}"] = (new_ms, old_ms)
            elif name == "astar octile":
                headline[f"astar{size}"] = (new_ms, old_ms)
        bfs_cells = len(plan_bfs(blocked, None, start, goal).cells)
        t0 = time.perf_counter()
        py_cells = python_bfs(blocked, start, goal)
        py_ms = (time.perf_counter() - t0) * 1e3
        if py_cells != bfs_cells:
            raise SystemExit(f"{grid_name}: BFS disagrees with the deque BFS ({bfs_cells} vs {py_cells})")
        rows.append((grid_name, "python deque bfs", py_ms, float("nan"), py_cells, float("nan"), "-"))

    # End to end on the thesis grid: classify, inflate, search, prune, map coordinates.
    geometry = GridGeometry.centred(20.0, 20.0, 0.1)
    grid = np.where(solvable_world(200), LOGODDS_MAX, LOGODDS_MIN).astype(np.float32)
    start_xy = geometry.centre_of(1, 1)
    goal_xy = geometry.centre_of(198, 198)
    for planner in ("bfs", "astar"):
        def run(p: str = planner) -> object:
            return plan_path(grid, geometry, start_xy, goal_xy, planner=p)
        new_ms, old_ms, res, _ = timed_pair(run, reference_kernels_off(run), 20)
        assert hasattr(res, "path_xy")
        rows.append(("200x200", f"plan_path {planner}", new_ms, old_ms, len(res.path_xy), res.length_m / 0.1,
                     str(res.pass_used)))

    print(f"backend: {backend}; medians of interleaved repeats; cost = length x (1 + clearance cost)")
    print(f"{'grid':>10} {'planner':>18} {'new ms':>9} {'was ms':>9} {'speed-up':>8} {'cells':>6} "
          f"{'cost':>9} {'pass':>12}")
    for grid_name, name, new_ms, old_ms, n, cost_cells, pass_used in rows:
        was, ratio = ("-", "-") if math.isnan(old_ms) else (f"{old_ms:.2f}", f"{old_ms / new_ms:.1f}x")
        cost_text = "-" if math.isnan(cost_cells) else f"{cost_cells:.1f}"
        print(f"{grid_name:>10} {name:>18} {new_ms:9.2f} {was:>9} {ratio:>8} {n:6d} {cost_text:>9} {pass_used:>12}")
    parts = []
    for key in ("bfs1000", "astar1000", "bfs200"):
        new_ms, old_ms = headline[key]
        digits = 2 if GOAL_MS[key] < 10 else 1
        parts.append(f"{key} {new_ms:.{digits}f} ms (goal <= {GOAL_MS[key]:g}, was {old_ms:.{digits}f})")
    print("planning " + " | ".join(parts))


if __name__ == "__main__":
    main()
