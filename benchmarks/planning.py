"""Planner timing: the thesis BFS and the octile A* against a plain Python deque BFS.

Grids of 200 x 200 (the thesis' 20 x 20 m at 10 cm) and 1000 x 1000 cells with random box
obstacles, inflated by 2 cells as the thesis does; start and goal in opposite corners. Every
planner runs on the same grids in the same process, so the ratios are like for like.

Run: python3 benchmarks/planning.py
"""

from __future__ import annotations

import statistics
import time
from collections import deque

import numpy as np

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from skills.planning import inflate, plan_astar, plan_bfs, plan_path

GOAL_BFS_MS = {200: 3.0, 1000: 100.0}


def box_world(size: int, seed: int) -> np.ndarray:
    """Occupied mask of random boxes (about a tenth of the area), corners kept clear."""
    rng = np.random.default_rng(seed)
    occupied = np.zeros((size, size), dtype=bool)
    n_boxes = int(size * size * 0.1 / (0.05 * size) ** 2)
    for _ in range(n_boxes):
        h, w = rng.integers(1, int(0.1 * size) + 2, size=2)
        r, c = rng.integers(0, size - 1, size=2)
        occupied[r:r + h, c:c + w] = True
    margin = max(4, size // 20)
    occupied[:margin, :margin] = False
    occupied[-margin:, -margin:] = False
    return occupied


def solvable_world(size: int) -> np.ndarray:
    """The first seeded box world whose opposite corners connect after inflation."""
    for seed in range(100):
        occupied = box_world(size, seed)
        if plan_bfs(inflate(occupied, 2), None, (1, 1), (size - 2, size - 2)).ok:
            return occupied
    raise SystemExit(f"no solvable {size} x {size} box world in 100 seeds")


def python_bfs(blocked: np.ndarray, start, goal) -> int | None:
    """Plain 8-connected deque BFS over Python lists: the baseline (same no-corner-cut rule)."""
    height, width = blocked.shape
    grid = blocked.tolist()
    parent = [[None] * width for _ in range(height)]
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
        node = parent[node[0]][node[1]]
        n += 1
    return n + 1


def timed_ms(fn, repeats: int) -> tuple[float, object]:
    result = fn()  # warm-up, also the result we report
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), result


def main() -> None:
    rows = []
    headline = {}
    for size, repeats, py_repeats in ((200, 30, 5), (1000, 5, 1)):
        blocked = inflate(solvable_world(size), 2)
        start, goal = (1, 1), (size - 2, size - 2)
        bfs_ms, bfs = timed_ms(lambda b=blocked, s=start, g=goal: plan_bfs(b, None, s, g), repeats)
        two_ms, two = timed_ms(lambda b=blocked, s=start, g=goal: plan_bfs(b, ~b, s, g), repeats)
        astar_ms, astar = timed_ms(lambda b=blocked, s=start, g=goal: plan_astar(b, None, s, g), repeats)
        py_ms, py_cells = timed_ms(lambda b=blocked, s=start, g=goal: python_bfs(b, s, g), py_repeats)
        if not bfs.ok or py_cells != len(bfs.cells):
            raise SystemExit(f"{size}: BFS disagrees with the baseline ({len(bfs.cells)} vs {py_cells})")
        rows += [
            (f"{size}x{size}", "bfs (csgraph)", bfs_ms, len(bfs.cells), bfs.length_cells, bfs.pass_used),
            (f"{size}x{size}", "bfs two-pass", two_ms, len(two.cells), two.length_cells, two.pass_used),
            (f"{size}x{size}", "astar octile", astar_ms, len(astar.cells), astar.length_cells,
             astar.pass_used),
            (f"{size}x{size}", "python deque bfs", py_ms, py_cells, float("nan"), "-"),
        ]
        headline[size] = (bfs_ms, py_ms / bfs_ms, astar_ms)

    # End to end on the thesis grid: classify, inflate, search, prune, map coordinates.
    geometry = GridGeometry.centred(20.0, 20.0, 0.1)
    grid = np.where(solvable_world(200), LOGODDS_MAX, LOGODDS_MIN).astype(np.float32)
    start_xy = geometry.centre_of(1, 1)
    goal_xy = geometry.centre_of(198, 198)
    for planner in ("bfs", "astar"):
        ms, res = timed_ms(lambda p=planner: plan_path(grid, geometry, start_xy, goal_xy, planner=p), 20)
        rows.append(("200x200", f"plan_path {planner}", ms, len(res.path_xy), res.length_m / 0.1,
                     res.pass_used))

    print(f"{'grid':>10} {'planner':>18} {'ms':>9} {'points':>7} {'length cells':>13} {'pass':>12}")
    for grid_name, name, ms, n, length, pass_used in rows:
        print(f"{grid_name:>10} {name:>18} {ms:9.2f} {n:7d} {length:13.1f} {str(pass_used):>12}")
    (b200, r200, a200), (b1000, r1000, a1000) = headline[200], headline[1000]
    print(f"planning bfs 200x200 {b200:.2f} ms (goal <= {GOAL_BFS_MS[200]:.0f}) | "
          f"bfs 1000x1000 {b1000:.1f} ms (goal <= {GOAL_BFS_MS[1000]:.0f}) | "
          f"{r200:.0f}x / {r1000:.0f}x python deque bfs | astar {a200:.2f} / {a1000:.1f} ms")


if __name__ == "__main__":
    main()
