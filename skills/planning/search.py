"""Cell-level grid search: the thesis' two-pass BFS and an octile cost search.

Both search known-free cells first and fall back to every cell that is not blocked, and say
which pass found the route. :func:`plan_bfs` and :func:`plan_astar` run the compiled kernels of
:mod:`skills.planning.kernels` (one loop over a byte grid, numba) when numba is installed, else
the scipy searches :func:`plan_bfs_reference` and :func:`plan_astar_reference`: scipy's compiled
graph routines over a graph built with array operations, so no Python code runs per grid cell
either way. The reference searches stay importable as the baseline the tests and
benchmarks/planning.py compare against.

Which path comes back when several are equally short:

* BFS: the same path from both, cell for cell: the kernel keeps scipy's FIFO order and move order
  (N, S, W, E, NW, NE, SW, SE), so each cell's parent is the first cell that discovered it.
* A* (octile cost, optional cell cost): both return a least-cost path, equal in cost to within
  float rounding, but not always the same cells. The kernel is a Dijkstra over FIFO queues:
  among cells of equal cost the one queued first is settled first (with no cell cost, those
  reached by a straight move before those reached diagonally), and a cell's parent is the first
  settled cell that reached its final cost; a cell cost of more than ``kernels.MAX_COST_LEVELS``
  values goes to A*, its ties in f to the larger g. The reference's ties fall where scipy's
  Fibonacci-heap Dijkstra puts them.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
from scipy.sparse import csr_array
from scipy.sparse.csgraph import breadth_first_order, dijkstra

from common.gridmap import OutsideGridError
from skills.planning import kernels
from skills.planning.graph import STEP_CELLS, GridGraph, build_grid_graph, walk_predecessors
from skills.planning.result import (
    PASS_AVOIDING_SHADOWS,
    PASS_KNOWN_FREE,
    PASS_NOT_OBSTACLE,
    PASS_THROUGH_INFERRED,
    PlanningError,
    PlanResult,
)


def _check_request(blocked: np.ndarray, known_free: np.ndarray | None,
                   start_rc: tuple[int, int], goal_rc: tuple[int, int]) -> None:
    if blocked.ndim != 2:
        raise PlanningError(f"blocked mask must be 2-D, got shape {blocked.shape}")
    if known_free is not None and known_free.shape != blocked.shape:
        raise PlanningError(f"known_free shape {known_free.shape} != blocked shape {blocked.shape}")
    height, width = blocked.shape
    for name, (row, col) in (("start", start_rc), ("goal", goal_rc)):
        if not (0 <= row < height and 0 <= col < width):
            raise OutsideGridError(f"{name} cell ({row}, {col}) is outside the {height} x {width} grid")


def _request(blocked: np.ndarray, known_free: np.ndarray | None, start_rc: tuple[int, int],
             goal_rc: tuple[int, int], planner: str,
             cell_cost: np.ndarray | None = None) -> tuple[tuple[int, int], tuple[int, int], PlanResult | None]:
    """Every planner's first steps, in one place: the cells as ints, the request checked (a
    PlanningError when it is malformed), and the result when start or goal is blocked (else None)."""
    start_rc = (int(start_rc[0]), int(start_rc[1]))
    goal_rc = (int(goal_rc[0]), int(goal_rc[1]))
    _check_request(blocked, known_free, start_rc, goal_rc)
    if planner == "astar":
        _check_cost(blocked, cell_cost)
    return start_rc, goal_rc, _blocked_endpoint(blocked, start_rc, goal_rc, planner)


def path_length_cells(cells: np.ndarray) -> float:
    """Length of an 8-connected cell path in cell units (straight 1, diagonal sqrt 2)."""
    if len(cells) < 2:
        return 0.0
    steps = np.abs(np.diff(cells, axis=0))
    diagonal = (steps[:, 0] == 1) & (steps[:, 1] == 1)
    return float(np.count_nonzero(~diagonal) + math.sqrt(2.0) * np.count_nonzero(diagonal))


def _passes(blocked: np.ndarray, known_free: np.ndarray | None,
            start_rc: tuple[int, int], goal_rc: tuple[int, int], allow_unknown: bool = True,
            avoid: np.ndarray | None = None, relaxed: np.ndarray | None = None) -> Iterator[tuple[str, np.ndarray]]:
    """(name, passable mask) for each pass, in order. Start and goal count as known free.

    ``avoid`` (the unseen shadows of obstacles) adds a pass between the known-free and the
    not-obstacle one that keeps out of those cells; ``relaxed`` (the blocked mask without inferred
    walls) adds a last pass that may cross walls that were inferred but never seen.
    """
    not_blocked = ~blocked.astype(bool)
    if known_free is not None:
        first = not_blocked & known_free.astype(bool)
        first[start_rc] = True
        first[goal_rc] = True
        yield PASS_KNOWN_FREE, first
        if not allow_unknown:
            return
    if avoid is not None and avoid.shape != blocked.shape:
        raise PlanningError(f"avoid mask shape {avoid.shape} != blocked shape {blocked.shape}")
    if avoid is not None and (avoid & not_blocked).any():
        clear = not_blocked & ~avoid.astype(bool)
        clear[start_rc] = True
        clear[goal_rc] = True
        yield PASS_AVOIDING_SHADOWS, clear
    yield PASS_NOT_OBSTACLE, not_blocked
    if relaxed is not None:
        if relaxed.shape != blocked.shape:
            raise PlanningError(f"relaxed mask shape {relaxed.shape} != blocked shape {blocked.shape}")
        opened = ~relaxed.astype(bool)
        if (opened & ~not_blocked).any():
            yield PASS_THROUGH_INFERRED, opened


def _blocked_endpoint(blocked: np.ndarray, start_rc: tuple[int, int], goal_rc: tuple[int, int],
                      planner: str) -> PlanResult | None:
    for name, rc in (("start", start_rc), ("goal", goal_rc)):
        if blocked[rc]:
            return PlanResult(False, planner, reason=f"{name} cell {tuple(rc)} is inside an obstacle",
                              start_rc=start_rc, goal_rc=goal_rc)
    return None


def _found(planner: str, pass_name: str, graph: GridGraph, nodes: np.ndarray,
           start_rc: tuple[int, int], goal_rc: tuple[int, int]) -> PlanResult:
    return _found_cells(planner, pass_name, graph.cells_of(nodes), start_rc, goal_rc)


def _found_cells(planner: str, pass_name: str, cells: np.ndarray,
                 start_rc: tuple[int, int], goal_rc: tuple[int, int]) -> PlanResult:
    return PlanResult(True, planner, pass_used=pass_name, cells=cells,
                      length_cells=path_length_cells(cells), start_rc=start_rc, goal_rc=goal_rc)


def _unreachable(planner: str, known_free: np.ndarray | None, start_rc: tuple[int, int], goal_rc: tuple[int, int],
                 allow_unknown: bool = True) -> PlanResult:
    if known_free is None:
        searched = ""
    elif allow_unknown:
        searched = "known-free cells nor through "
    else:
        return PlanResult(False, planner,
                          reason=f"goal {tuple(goal_rc)} unreachable from {tuple(start_rc)}: no route "
                                 f"through known-free cells (unknown cells not allowed)",
                          start_rc=start_rc, goal_rc=goal_rc)
    return PlanResult(False, planner,
                      reason=f"goal {tuple(goal_rc)} unreachable from {tuple(start_rc)}: no route "
                             f"through {searched}cells that are not obstacles",
                      start_rc=start_rc, goal_rc=goal_rc)


def plan_bfs(blocked: np.ndarray, known_free: np.ndarray | None,
             start_rc: tuple[int, int], goal_rc: tuple[int, int], *,
             allow_unknown: bool = True, avoid: np.ndarray | None = None,
             relaxed: np.ndarray | None = None) -> PlanResult:
    """Thesis BFS: fewest 8-connected moves, known-free cells first, then any unblocked cell.

    ``blocked`` is the inflated obstacle mask; ``known_free`` the cells the map has seen free
    (None skips the first pass); ``allow_unknown=False`` skips the others; ``avoid`` marks unknown
    cells to keep out of when a route exists without them. The result's ``pass_used`` says which
    pass found the route. Runs the compiled kernel when numba is installed, else
    :func:`plan_bfs_reference`; both return the same path.
    """
    if not kernels.available(exact_either_way=True):
        return plan_bfs_reference(blocked, known_free, start_rc, goal_rc, allow_unknown=allow_unknown,
                                  avoid=avoid, relaxed=relaxed)
    start_rc, goal_rc, failure = _request(blocked, known_free, start_rc, goal_rc, "bfs")
    if failure is not None:
        return failure
    for pass_name, passable in _passes(blocked, known_free, start_rc, goal_rc, allow_unknown, avoid, relaxed):
        cells = kernels.bfs_path(passable, start_rc, goal_rc)
        if cells is not None:
            return _found_cells("bfs", pass_name, cells, start_rc, goal_rc)
    return _unreachable("bfs", known_free, start_rc, goal_rc, allow_unknown)


_last_graph: tuple[tuple[int, ...], bytes, GridGraph] | None = None


def _grid_graph(passable: np.ndarray) -> GridGraph:
    """`build_grid_graph` of ``passable``; the last graph again when the mask is the same.

    While the map does not change, every replan searches the same cells (the start and goal are
    passable already), and building the graph costs several times the search. The graph is only read.
    """
    global _last_graph
    key = (passable.shape, np.ascontiguousarray(passable).tobytes())
    last = _last_graph
    if last is not None and last[0] == key[0] and last[1] == key[1]:
        return last[2]
    graph = build_grid_graph(passable)
    _last_graph = (key[0], key[1], graph)
    return graph


def forget_grid_graph() -> None:
    """Drop the kept graph, so the next reference search builds its own (a benchmark's fair baseline)."""
    global _last_graph
    _last_graph = None


def plan_bfs_reference(blocked: np.ndarray, known_free: np.ndarray | None,
                       start_rc: tuple[int, int], goal_rc: tuple[int, int], *,
                       allow_unknown: bool = True, avoid: np.ndarray | None = None,
                       relaxed: np.ndarray | None = None) -> PlanResult:
    """:func:`plan_bfs` over scipy's graph BFS (the implementation before the compiled kernels).

    ``blocked`` is the inflated obstacle mask; ``known_free`` the cells the map has seen free
    (None skips the first pass); ``allow_unknown=False`` skips the others; ``avoid`` marks unknown
    cells to keep out of when a route exists without them. The result's ``pass_used`` says which
    pass found the route.
    """
    start_rc, goal_rc, failure = _request(blocked, known_free, start_rc, goal_rc, "bfs")
    if failure is not None:
        return failure
    for pass_name, passable in _passes(blocked, known_free, start_rc, goal_rc, allow_unknown, avoid, relaxed):
        graph = _grid_graph(passable)
        start_node, goal_node = graph.node_of(*start_rc), graph.node_of(*goal_rc)
        _, predecessors = breadth_first_order(graph.graph, start_node, directed=True,
                                              return_predecessors=True)
        nodes = walk_predecessors(predecessors, start_node, goal_node)
        if nodes is not None:
            return _found("bfs", pass_name, graph, nodes, start_rc, goal_rc)
    return _unreachable("bfs", known_free, start_rc, goal_rc, allow_unknown)


def octile_cells(a_rc: tuple[int, int], b_rc: tuple[int, int]) -> float:
    """Octile distance in cells: the shortest 8-connected length on an empty grid."""
    d_row, d_col = abs(a_rc[0] - b_rc[0]), abs(a_rc[1] - b_rc[1])
    return max(d_row, d_col) + (math.sqrt(2.0) - 1.0) * min(d_row, d_col)


def _weighted(graph: GridGraph, cell_cost: np.ndarray | None) -> csr_array:
    """Edge weight = move length x (1 + cost of the entered cell)."""
    g = graph.graph
    weights = np.tile(STEP_CELLS, g.shape[0])
    if cell_cost is not None:
        height, width = graph.shape
        padded_cost = np.zeros((height + 2, width + 2))
        padded_cost[1:-1, 1:-1] = cell_cost
        weights *= 1.0 + padded_cost.ravel()[g.indices]
    return csr_array((weights, g.indices, g.indptr), shape=g.shape)


def _bounded_dijkstra(weighted: csr_array, start_node: int, goal_node: int,
                      lower_bound: float) -> np.ndarray:
    """Dijkstra that stops at a cost limit, widened until the goal is inside it.

    The octile distance is a lower bound of the path cost, so the first search covers a disc of
    about the path's cost around the start instead of the whole grid. A* proper would cover
    less, but scipy has none, and Dijkstra on A*'s reduced costs measured slower here (its many
    near-zero ties): benchmarks/planning.py keeps the honest figure.
    """
    limit = 1.5 * lower_bound + 2.0
    predecessors: np.ndarray  # scipy's dijkstra is untyped
    while True:
        _, predecessors = dijkstra(weighted, directed=True, indices=start_node,
                                   return_predecessors=True, limit=limit)
        if predecessors[goal_node] >= 0 or math.isinf(limit):
            return predecessors
        limit = limit * 2.0 if limit < 16.0 * (lower_bound + 8.0) else math.inf


def _check_cost(blocked: np.ndarray, cell_cost: np.ndarray | None) -> None:
    if cell_cost is not None:
        if cell_cost.shape != blocked.shape:
            raise PlanningError(f"cell_cost shape {cell_cost.shape} != grid shape {blocked.shape}")
        if not np.all(np.isfinite(cell_cost)) or np.any(cell_cost < 0):
            raise PlanningError("cell_cost must be finite and non-negative")


def plan_astar(blocked: np.ndarray, known_free: np.ndarray | None,
               start_rc: tuple[int, int], goal_rc: tuple[int, int], *,
               cell_cost: np.ndarray | None = None, allow_unknown: bool = True,
               avoid: np.ndarray | None = None, relaxed: np.ndarray | None = None) -> PlanResult:
    """Least-cost 8-connected path with octile move lengths and an optional per-cell cost.

    ``cell_cost`` (>= 0, e.g. from :func:`skills.planning.inflation.clearance_cost`) makes the
    path keep away from obstacles like Nav2's inflation layer: a move costs its length x (1 + the
    cost of the cell it enters). Returns a path of the least such cost (what A* with the octile
    heuristic returns). Two passes like :func:`plan_bfs`. Runs the compiled kernels when numba is
    installed (exact Dijkstra over FIFO queues, one pair per cost value; A* for a cost of many
    values), else :func:`plan_astar_reference`; the two agree on the cost, not always on the
    cells (ties).
    """
    if not kernels.available():
        return plan_astar_reference(blocked, known_free, start_rc, goal_rc, cell_cost=cell_cost,
                                    allow_unknown=allow_unknown, avoid=avoid, relaxed=relaxed)
    start_rc, goal_rc, failure = _request(blocked, known_free, start_rc, goal_rc, "astar", cell_cost)
    if failure is not None:
        return failure
    cost = kernels.padded_cost(cell_cost) if cell_cost is not None and np.any(cell_cost) else None
    for pass_name, passable in _passes(blocked, known_free, start_rc, goal_rc, allow_unknown, avoid, relaxed):
        cells = kernels.octile_path(passable, start_rc, goal_rc, cost)
        if cells is not None:
            return _found_cells("astar", pass_name, cells, start_rc, goal_rc)
    return _unreachable("astar", known_free, start_rc, goal_rc, allow_unknown)


def plan_astar_reference(blocked: np.ndarray, known_free: np.ndarray | None,
                         start_rc: tuple[int, int], goal_rc: tuple[int, int], *,
                         cell_cost: np.ndarray | None = None, allow_unknown: bool = True,
                         avoid: np.ndarray | None = None, relaxed: np.ndarray | None = None) -> PlanResult:
    """:func:`plan_astar` over scipy's Dijkstra (the implementation before the compiled kernels).

    ``cell_cost`` (>= 0, e.g. from :func:`skills.planning.inflation.clearance_cost`) makes the
    path keep away from obstacles like Nav2's inflation layer. Returns the same optimal path as
    A* with the octile heuristic; the search is scipy's Dijkstra bounded by the octile distance.
    Two passes like :func:`plan_bfs`.
    """
    start_rc, goal_rc, failure = _request(blocked, known_free, start_rc, goal_rc, "astar", cell_cost)
    if failure is not None:
        return failure
    lower_bound = octile_cells(start_rc, goal_rc)
    for pass_name, passable in _passes(blocked, known_free, start_rc, goal_rc, allow_unknown, avoid, relaxed):
        graph = _grid_graph(passable)
        start_node, goal_node = graph.node_of(*start_rc), graph.node_of(*goal_rc)
        predecessors = _bounded_dijkstra(_weighted(graph, cell_cost), start_node, goal_node,
                                         lower_bound)
        nodes = walk_predecessors(predecessors, start_node, goal_node)
        if nodes is not None:
            return _found("astar", pass_name, graph, nodes, start_rc, goal_rc)
    return _unreachable("astar", known_free, start_rc, goal_rc, allow_unknown)
