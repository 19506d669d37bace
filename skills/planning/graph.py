"""Grid -> compressed sparse graph, built with array operations only.

The grid is padded by one blocked cell on every side, so the eight neighbour offsets of any
passable cell stay inside the padded array and never wrap to the next row. Node ids are flat
indices into the padded array. A diagonal move is allowed only when both cells it squeezes
between are passable too, so no path cuts the corner of a blocked cell.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy.sparse import csr_array

# (d_row, d_col) of the eight moves; the first four are straight.
MOVES_RC = np.array(
    [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)], dtype=np.int64
)
STEP_CELLS = np.array([1.0] * 4 + [math.sqrt(2.0)] * 4)


@dataclass(frozen=True)
class GridGraph:
    """An 8-connected graph over a padded grid, plus the maps between cells and node ids.

    Every node (cell of the padded grid) has exactly eight edges in move order (``MOVES_RC``); a
    move that is not allowed, and every move out of a blocked cell, points back at its own node.
    A self-loop never changes a BFS or Dijkstra result, and a fixed eight edges per node lets the
    graph be built from whole-array shifts with no compaction.
    """

    graph: csr_array
    padded_width: int
    shape: tuple[int, int]

    def node_of(self, row: int, col: int) -> int:
        return (row + 1) * self.padded_width + (col + 1)

    def cells_of(self, nodes: np.ndarray) -> np.ndarray:
        """(N, 2) (row, col) in the unpadded grid for padded node ids."""
        nodes = np.asarray(nodes, dtype=np.int64)
        return np.stack([nodes // self.padded_width - 1, nodes % self.padded_width - 1], axis=1)


def build_grid_graph(passable: np.ndarray) -> GridGraph:
    """Directed 8-connected graph over the passable cells (edge data = 1.0)."""
    if passable.ndim != 2:
        raise ValueError(f"passable mask must be 2-D, got shape {passable.shape}")
    height, width = passable.shape
    ph, pw = height + 2, width + 2
    n_nodes = ph * pw
    if 8 * n_nodes >= 2**31 - 1:
        raise ValueError(f"grid of {n_nodes} cells is too large for 32-bit graph indices")
    padded = np.zeros((ph, pw), dtype=bool)
    padded[1:-1, 1:-1] = passable
    # offsets[k, cell] = id step of move k from that cell, 0 where the move is not allowed.
    offsets = np.zeros((8, ph, pw), dtype=np.int32)
    for k, (d_row, d_col) in enumerate(MOVES_RC):
        allowed = passable & padded[1 + d_row:ph - 1 + d_row, 1 + d_col:pw - 1 + d_col]
        if d_row and d_col:  # diagonal: both side cells passable too (no corner cutting)
            allowed &= padded[1 + d_row:ph - 1 + d_row, 1:-1] & padded[1:-1, 1 + d_col:pw - 1 + d_col]
        np.multiply(allowed, np.int32(d_row * pw + d_col), out=offsets[k, 1:-1, 1:-1])
    offsets = offsets.reshape(8, n_nodes)
    offsets += np.arange(n_nodes, dtype=np.int32)
    indices = np.ascontiguousarray(offsets.T).ravel()
    indptr = np.arange(0, 8 * n_nodes + 1, 8, dtype=np.int32)
    graph = csr_array((np.ones(indices.size), indices, indptr), shape=(n_nodes, n_nodes))
    return GridGraph(graph, pw, (height, width))


def walk_predecessors(predecessors: np.ndarray, start_node: int, goal_node: int) -> np.ndarray | None:
    """Node ids from start to goal following a predecessor array, or None if goal was not reached.

    The loop runs once per path node (the path is at most a few thousand cells), not per grid cell.
    """
    if goal_node != start_node and predecessors[goal_node] < 0:
        return None
    nodes = [goal_node]
    node = goal_node
    while node != start_node:
        node = int(predecessors[node])
        nodes.append(node)
    return np.array(nodes[::-1], dtype=np.int64)
