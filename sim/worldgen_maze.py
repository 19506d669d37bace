"""Generated mazes: a grid of cells from a randomised depth-first search."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from sim.worldgen_layout import Layout, pick, span


def maze_passages(rng: np.random.Generator, rows: int, cols: int, loops: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Randomised depth-first search over a rows x cols grid of cells.

    Returns ``east`` (rows, cols - 1) and ``north`` (rows - 1, cols): True where the passage between a
    cell and its east / north neighbour is open. A perfect maze (a tree: one route between any two
    cells, dead ends by construction) unless ``loops`` extra walls are knocked through.
    """
    east = np.zeros((rows, max(cols - 1, 0)), dtype=bool)
    north = np.zeros((max(rows - 1, 0), cols), dtype=bool)
    seen = np.zeros((rows, cols), dtype=bool)
    start = (int(rng.integers(rows)), int(rng.integers(cols)))
    seen[start] = True
    stack = [start]
    while stack:
        r, c = stack[-1]
        options = [(dr, dc) for dr, dc in ((0, 1), (1, 0), (0, -1), (-1, 0))
                   if 0 <= r + dr < rows and 0 <= c + dc < cols and not seen[r + dr, c + dc]]
        if not options:
            stack.pop()
            continue
        dr, dc = options[int(rng.integers(len(options)))]
        if dc:
            east[r, min(c, c + dc)] = True
        else:
            north[min(r, r + dr), c] = True
        seen[r + dr, c + dc] = True
        stack.append((r + dr, c + dc))
    closed = [("e", int(i), int(j)) for i, j in zip(*np.nonzero(~east), strict=True)]
    closed += [("n", int(i), int(j)) for i, j in zip(*np.nonzero(~north), strict=True)]
    for k in rng.permutation(len(closed))[:loops]:
        which, i, j = closed[int(k)]
        (east if which == "e" else north)[i, j] = True
    return east, north


def _runs(line: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index ranges of the True runs in a 1-D bool array."""
    padded = np.concatenate([[False], line, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def maze(rng: np.random.Generator, options: Mapping[str, float]) -> Layout:
    """A grid maze from a randomised depth-first search; walls merged into straight runs."""
    rows = int(options.get("rows", int(rng.integers(4, 7))))
    cols = int(options.get("cols", int(rng.integers(5, 8))))
    cell = float(options.get("cell_m", span(rng, 1.4, 2.0, 0.05)))
    loops = int(options.get("loops", 0))
    east, north = maze_passages(rng, rows, cols, loops)
    w, h = cols * cell, rows * cell
    height = span(rng, 1.2, 2.0, 0.1)
    layout = Layout("maze", (w, h), 2.6)
    layout.wall("outer", [(0, 0), (w, 0), (w, h), (0, h), (0, 0)], height, "concrete")
    textures = ("paint", "poster", "wood", "fabric", "concrete")
    # Walls on vertical grid lines x = (j + 1) * cell between cells (i, j) and (i, j + 1).
    for j in range(cols - 1):
        for k, (a, b) in enumerate(_runs(~east[:, j])):
            layout.wall(f"v{j + 1}_{k + 1}", [((j + 1) * cell, a * cell), ((j + 1) * cell, b * cell)], height,
                        pick(rng, textures))
    for i in range(rows - 1):
        for k, (a, b) in enumerate(_runs(~north[i, :])):
            layout.wall(f"h{i + 1}_{k + 1}", [(a * cell, (i + 1) * cell), (b * cell, (i + 1) * cell)], height,
                        pick(rng, textures))
    degree = np.zeros((rows, cols), dtype=int)
    degree[:, :-1] += east
    degree[:, 1:] += east
    degree[:-1, :] += north
    degree[1:, :] += north
    sr, sc = int(rng.integers(rows)), int(rng.integers(cols))
    ways = {0.0: sc < cols - 1 and east[sr, sc], 90.0: sr < rows - 1 and north[sr, sc],
            180.0: sc > 0 and east[sr, sc - 1], 270.0: sr > 0 and north[sr - 1, sc]}
    open_ways = [yaw for yaw, ok in ways.items() if ok]
    yaw = open_ways[int(rng.integers(len(open_ways)))] if open_ways else 0.0
    layout.start = ((sc + 0.5) * cell, (sr + 0.5) * cell, yaw)
    ii, jj = np.indices((rows, cols))
    layout.goal_candidates = np.column_stack([(jj.ravel() + 0.5) * cell, (ii.ravel() + 0.5) * cell])
    dead_ends = int((degree == 1).sum())
    routes = f"with {loops} walls knocked through" if loops else "(one route between any two cells)"
    layout.notes = [f"{rows} x {cols} cells of {cell:.2f} m, walls {height:.1f} m tall; randomised depth-first "
                    f"search {routes}; {dead_ends} dead ends."]
    layout.summary = f"{w:.1f} x {h:.1f} m maze, {rows} x {cols} cells of {cell:.2f} m, {dead_ends} dead ends"
    return layout
