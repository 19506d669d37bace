"""Grid -> compressed sparse graph, built with array operations only.

The grid is padded by one blocked cell on every side, so the eight neighbour offsets of any
passable cell stay inside the padded array and never wrap to the next row. Node ids are flat
indices into the padded array. A diagonal move is allowed only when both cells it squeezes
between are passable too, so no path cuts the corner of a blocked cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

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


@lru_cache(maxsize=4)
def _constant_arrays(n_nodes: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """indptr, edge data and node ids for a graph of ``n_nodes``: the same for every grid of a size.

    Read-only so a caller cannot change the cached copies by accident.
    """
    indptr = np.arange(0, 8 * n_nodes + 1, 8, dtype=np.int32)
    ones = np.ones(8 * n_nodes)
    ids = np.arange(n_nodes, dtype=np.int32).reshape(-1, 1)
    for a in (indptr, ones, ids):
        a.flags.writeable = False
    return indptr, ones, ids


@lru_cache(maxsize=4)
def _step_table(padded_width: int) -> np.ndarray:
    """(256, 8) id steps: entry [m, k] is move k's step if bit k of m is set, else 0."""
    steps = (MOVES_RC[:, 0] * padded_width + MOVES_RC[:, 1]).astype(np.int32)
    bits = (np.arange(256)[:, None] >> np.arange(8)[None, :]) & 1
    table = (bits * steps[None, :]).astype(np.int32)
    table.flags.writeable = False
    return table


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
    indptr, ones, ids = _constant_arrays(n_nodes)
    # One byte per cell: bit k set when move k is allowed from it.
    moves = np.zeros((ph, pw), dtype=np.uint8)
    inner = moves[1:-1, 1:-1]
    for k, (d_row, d_col) in enumerate(MOVES_RC):
        allowed = passable & padded[1 + d_row:ph - 1 + d_row, 1 + d_col:pw - 1 + d_col]
        if d_row and d_col:  # diagonal: both side cells passable too (no corner cutting)
            allowed &= padded[1 + d_row:ph - 1 + d_row, 1:-1] & padded[1:-1, 1 + d_col:pw - 1 + d_col]
        inner |= allowed.view(np.uint8) << np.uint8(k)
    # Row m of the table holds the id steps of the moves in bit set m (0 = stay): one gather
    # writes every node's eight edges contiguously, then the node's own id is added.
    indices = np.take(_step_table(pw), moves.ravel(), axis=0)
    indices += ids
    graph = csr_array((ones, indices.ravel(), indptr), shape=(n_nodes, n_nodes))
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
