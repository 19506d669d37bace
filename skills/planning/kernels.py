"""Compiled cell searches for :mod:`skills.planning.search`: one loop over the grid, no graph.

The searches walk a padded byte grid directly, one byte per cell, which holds both whether the
cell is passable and how the search reached it::

    254         blocked (the padding ring is blocked, so no neighbour index leaves the array)
    255         passable, not reached yet
    0 .. 7      reached by move k of ``MOVES_RC`` (tentatively, for the weighted searches)
    8 .. 15     settled, reached by move k - 8 (the weighted searches)
    16          the start cell (START)

The move order is the graph's (:data:`skills.planning.graph.MOVES_RC`: N, S, W, E, NW, NE, SW,
SE), and a diagonal move needs both cells beside it passable, as in the graph. The kernels are
plain Python, compiled by numba when it is installed (``pip install 'sk8o[fast]'``): see
:func:`compiled`. Without numba, :func:`available` is False and the search module runs its scipy
searches instead; ``SK8O_PLANNING_KERNELS=0`` in the environment does the same with numba.

The searches:

* :func:`bfs_path`: breadth-first, fewest moves. Same FIFO order and move order as scipy's
  ``breadth_first_order`` over the graph, so each cell gets the same parent and the path is the
  same one the scipy BFS returns. Stops when the goal is discovered.
* :func:`octile_path` without a cost: Dijkstra for move lengths 1 and sqrt 2 with two FIFO
  queues, one per move length. A cell's tentative cost only ever improves from a diagonal to a
  straight move, so each queue gets each cell at most once and keeps its costs in order: exact
  Dijkstra at about the price of a BFS, no heap. Stops when the goal is settled.
* :func:`octile_path` with a per-cell cost (move length x (1 + cost of the entered cell)): the
  same with a pair of FIFO queues per distinct cost value and a small heap over the queues'
  heads (:func:`_levels_kernel`; the clearance cost has under 20 values); a cost with more than
  ``MAX_COST_LEVELS`` values among the cells reached goes to A* with the octile heuristic and a
  binary heap (:func:`_astar_kernel`). All are exact: a least-cost path, to float rounding.
"""

from __future__ import annotations

import importlib.util
import math
import os
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

BLOCKED = 254
UNSEEN = 255
START = 16
SETTLED = 8
# The level search keeps one pair of queues per distinct cost value; more than this many: A*.
MAX_COST_LEVELS = 64

def _bfs_kernel(code: np.ndarray, pw: int, start: int, goal: int) -> bool:
    n = code.size
    queue = np.empty(n, np.int32)  # every cell is queued at most once
    code[start] = START
    if start == goal:
        return True
    queue[0] = start
    head = 0
    tail = 1
    while head < tail:
        u = queue[head]
        head += 1
        a = u - pw
        b = u + pw
        north = code[a] != BLOCKED
        south = code[b] != BLOCKED
        west = code[u - 1] != BLOCKED
        east = code[u + 1] != BLOCKED
        if code[a] == UNSEEN:
            code[a] = 0
            queue[tail] = a
            tail += 1
            if a == goal:
                return True
        if code[b] == UNSEEN:
            code[b] = 1
            queue[tail] = b
            tail += 1
            if b == goal:
                return True
        v = u - 1
        if code[v] == UNSEEN:
            code[v] = 2
            queue[tail] = v
            tail += 1
            if v == goal:
                return True
        v = u + 1
        if code[v] == UNSEEN:
            code[v] = 3
            queue[tail] = v
            tail += 1
            if v == goal:
                return True
        if north:
            if west:
                v = a - 1
                if code[v] == UNSEEN:
                    code[v] = 4
                    queue[tail] = v
                    tail += 1
                    if v == goal:
                        return True
            if east:
                v = a + 1
                if code[v] == UNSEEN:
                    code[v] = 5
                    queue[tail] = v
                    tail += 1
                    if v == goal:
                        return True
        if south:
            if west:
                v = b - 1
                if code[v] == UNSEEN:
                    code[v] = 6
                    queue[tail] = v
                    tail += 1
                    if v == goal:
                        return True
            if east:
                v = b + 1
                if code[v] == UNSEEN:
                    code[v] = 7
                    queue[tail] = v
                    tail += 1
                    if v == goal:
                        return True
    return False


def _octile_kernel(code: np.ndarray, pw: int, start: int, goal: int) -> bool:
    """Dijkstra with move lengths 1 and sqrt 2: two FIFO queues instead of a heap.

    Cells are settled in order of cost, because each queue's costs only grow: a queue holds
    (cost of the settled cell) + (its fixed move length), and settled costs grow. A diagonal
    push never improves a reached cell (a later settled cell costs at least as much, and a
    straight move is shorter), and a straight push improves only a cell first reached
    diagonally; so each cell enters each queue at most once and a straight entry is never stale.
    """
    n = code.size
    diagonal = math.sqrt(2.0)
    dist = np.empty(n)
    straight_q = np.empty(n, np.int32)
    diagonal_q = np.empty(n, np.int32)
    h1 = 0
    t1 = 0
    h2 = 0
    t2 = 0
    dist[start] = 0.0
    code[start] = START
    u = start
    du = 0.0
    while True:
        if u == goal:
            return True
        a = u - pw
        b = u + pw
        north = code[a] != BLOCKED
        south = code[b] != BLOCKED
        west = code[u - 1] != BLOCKED
        east = code[u + 1] != BLOCKED
        d1 = du + 1.0
        d2 = du + diagonal
        c = code[a]
        if c == UNSEEN or (4 <= c < SETTLED and d1 < dist[a]):
            dist[a] = d1
            code[a] = 0
            straight_q[t1] = a
            t1 += 1
        c = code[b]
        if c == UNSEEN or (4 <= c < SETTLED and d1 < dist[b]):
            dist[b] = d1
            code[b] = 1
            straight_q[t1] = b
            t1 += 1
        v = u - 1
        c = code[v]
        if c == UNSEEN or (4 <= c < SETTLED and d1 < dist[v]):
            dist[v] = d1
            code[v] = 2
            straight_q[t1] = v
            t1 += 1
        v = u + 1
        c = code[v]
        if c == UNSEEN or (4 <= c < SETTLED and d1 < dist[v]):
            dist[v] = d1
            code[v] = 3
            straight_q[t1] = v
            t1 += 1
        if north:
            if west:
                v = a - 1
                if code[v] == UNSEEN:
                    dist[v] = d2
                    code[v] = 4
                    diagonal_q[t2] = v
                    t2 += 1
            if east:
                v = a + 1
                if code[v] == UNSEEN:
                    dist[v] = d2
                    code[v] = 5
                    diagonal_q[t2] = v
                    t2 += 1
        if south:
            if west:
                v = b - 1
                if code[v] == UNSEEN:
                    dist[v] = d2
                    code[v] = 6
                    diagonal_q[t2] = v
                    t2 += 1
            if east:
                v = b + 1
                if code[v] == UNSEEN:
                    dist[v] = d2
                    code[v] = 7
                    diagonal_q[t2] = v
                    t2 += 1
        # A diagonal entry is stale once a straight move improved its cell (code 0..3) or the
        # cell was settled; skip those. Equal costs: the straight queue first.
        while h2 < t2 and not (4 <= code[diagonal_q[h2]] < SETTLED):
            h2 += 1
        if h1 < t1:
            if h2 < t2 and dist[diagonal_q[h2]] < dist[straight_q[h1]]:
                u = diagonal_q[h2]
                h2 += 1
            else:
                u = straight_q[h1]
                h1 += 1
        elif h2 < t2:
            u = diagonal_q[h2]
            h2 += 1
        else:
            return False
        du = dist[u]
        code[u] += SETTLED


def _levels_kernel(code: np.ndarray, cost: np.ndarray, pw: int, start: int, goal: int, max_levels: int) -> int:
    """Dijkstra over move length x (1 + cost of the entered cell) for a cost with few distinct values.

    The two-queue argument holds per target cell: every move into a cell costs the same per unit
    of length, so with one FIFO queue per (cost level, straight or diagonal) each queue's costs
    grow, each cell enters each of its two queues at most once and a straight entry is never
    stale. A small heap over the queues' heads picks the next cell (ties: the lower queue
    number). Returns 1 (goal settled), 0 (unreachable) or -1 (more than ``max_levels`` distinct
    costs among the cells reached: the caller runs :func:`_astar_kernel` instead).
    """
    n = code.size
    diagonal = math.sqrt(2.0)
    steps = np.array([-pw, pw, -1, 1, -pw - 1, -pw + 1, pw - 1, pw + 1], np.int64)
    dist = np.empty(n)
    level = np.empty(n, np.uint8)
    values = np.empty(max_levels)
    w_straight = np.empty(max_levels)
    w_diagonal = np.empty(max_levels)
    n_levels = 0
    last = 0
    n_queues = 2 * max_levels
    q_head = np.full(n_queues, -1, np.int64)
    q_tail = np.full(n_queues, -1, np.int64)
    nxt = np.empty(2 * n, np.int32)  # queue entry e = 2 * cell + (1 for a diagonal move)
    heap_q = np.empty(n_queues, np.int64)
    heap_k = np.empty(n_queues)
    size = 0
    dist[start] = 0.0
    code[start] = START
    u = start
    du = 0.0
    while True:
        if u == goal:
            return 1
        n_ok = np.int64(code[u - pw] != BLOCKED)
        s_ok = np.int64(code[u + pw] != BLOCKED)
        w_ok = np.int64(code[u - 1] != BLOCKED)
        e_ok = np.int64(code[u + 1] != BLOCKED)
        allowed = (n_ok | s_ok << 1 | w_ok << 2 | e_ok << 3 | (n_ok & w_ok) << 4 | (n_ok & e_ok) << 5
                   | (s_ok & w_ok) << 6 | (s_ok & e_ok) << 7)  # bit k: move k allowed
        for k in range(8):
            if not (allowed >> k) & 1:
                continue
            v = u + steps[k]
            c = code[v]
            if c != UNSEEN and (k >= 4 or not (4 <= c < SETTLED)):
                continue  # blocked, settled, or reached already in a way this move cannot improve
            if c == UNSEEN:
                x = cost[v]
                if n_levels > 0 and values[last] == x:
                    lv = last
                else:
                    lv = -1
                    for i in range(n_levels):
                        if values[i] == x:
                            lv = i
                            break
                    if lv < 0:
                        if n_levels == max_levels:
                            return -1
                        lv = n_levels
                        values[lv] = x
                        w_straight[lv] = 1.0 + x
                        w_diagonal[lv] = diagonal * (1.0 + x)
                        n_levels += 1
                    last = lv
                level[v] = lv
            else:
                lv = level[v]
            if k < 4:
                d = du + w_straight[lv]
                if c != UNSEEN and not d < dist[v]:
                    continue
                q = 2 * lv
                e = 2 * v
            else:
                d = du + w_diagonal[lv]
                q = 2 * lv + 1
                e = 2 * v + 1
            dist[v] = d
            code[v] = k
            nxt[e] = -1
            if q_tail[q] >= 0:
                nxt[q_tail[q]] = e
                q_tail[q] = e
            else:  # the queue was empty: it joins the heap
                q_head[q] = e
                q_tail[q] = e
                i = size
                size += 1
                while i > 0:
                    p = (i - 1) >> 1
                    if heap_k[p] < d or (heap_k[p] == d and heap_q[p] < q):
                        break
                    heap_k[i] = heap_k[p]
                    heap_q[i] = heap_q[p]
                    i = p
                heap_k[i] = d
                heap_q[i] = q
        # Settle the next cell: the head of the queue at the heap's root, if still live. A
        # queue's key is its head's cost, or less for a stale head (a cost only falls): a lower
        # bound, so the root's live head is the cheapest cell left.
        while True:
            if size == 0:
                return 0
            q = heap_q[0]
            e = q_head[q]
            ne = nxt[e]
            q_head[q] = ne
            if ne < 0:  # the queue is empty: the heap's last entry goes to the root
                q_tail[q] = -1
                size -= 1
                rq = heap_q[size]
                rk = heap_k[size]
            else:
                rq = q
                rk = dist[ne >> 1]
            i = 0
            while True:
                ch = 2 * i + 1
                if ch >= size:
                    break
                if ch + 1 < size and (heap_k[ch + 1] < heap_k[ch]
                                      or (heap_k[ch + 1] == heap_k[ch] and heap_q[ch + 1] < heap_q[ch])):
                    ch += 1
                if rk < heap_k[ch] or (rk == heap_k[ch] and rq < heap_q[ch]):
                    break
                heap_k[i] = heap_k[ch]
                heap_q[i] = heap_q[ch]
                i = ch
            if size > 0:
                heap_k[i] = rk
                heap_q[i] = rq
            v = e >> 1
            if (e & 1) == 0 or 4 <= code[v] < SETTLED:
                u = v
                du = dist[v]
                code[u] += SETTLED
                break


def _astar_kernel(code: np.ndarray, cost: np.ndarray, pw: int, start: int, goal: int) -> bool:
    """A* over move length x (1 + cost of the entered cell), octile heuristic, binary heap.

    The heap holds (f, -g, cell) with lazy deletion; ties in f go to the larger g.
    """
    n = code.size
    r2 = math.sqrt(2.0) - 1.0
    diagonal = math.sqrt(2.0)
    g = np.full(n, np.inf)
    steps = np.array([-pw, pw, -1, 1, -pw - 1, -pw + 1, pw - 1, pw + 1], np.int64)
    goal_r = goal // pw
    goal_c = goal % pw
    cap = 1 << 14
    keys = np.empty(2 * cap)  # f, -g interleaved
    cells = np.empty(cap, np.int64)
    g[start] = 0.0  # the start stays UNSEEN until popped: no move into it costs less than 0
    keys[0] = 0.0
    keys[1] = 0.0
    cells[0] = start
    size = 1
    while size > 0:
        u = cells[0]
        gu = -keys[1]
        size -= 1
        if size > 0:  # sift the last entry down from the root
            lf = keys[2 * size]
            lg = keys[2 * size + 1]
            ln = cells[size]
            i = 0
            while True:
                ch = 2 * i + 1
                if ch >= size:
                    break
                cf = keys[2 * ch]
                cg = keys[2 * ch + 1]
                if ch + 1 < size:
                    df = keys[2 * ch + 2]
                    dg = keys[2 * ch + 3]
                    if df < cf or (df == cf and dg < cg):
                        ch += 1
                        cf = df
                        cg = dg
                if lf < cf or (lf == cf and lg <= cg):
                    break
                keys[2 * i] = cf
                keys[2 * i + 1] = cg
                cells[i] = cells[ch]
                i = ch
            keys[2 * i] = lf
            keys[2 * i + 1] = lg
            cells[i] = ln
        cu = code[u]
        if SETTLED <= cu <= START or gu > g[u]:
            continue  # settled already, or a stale entry
        code[u] = START if u == start else cu + SETTLED
        if u == goal:
            return True
        n_ok = np.int64(code[u - pw] != BLOCKED)
        s_ok = np.int64(code[u + pw] != BLOCKED)
        w_ok = np.int64(code[u - 1] != BLOCKED)
        e_ok = np.int64(code[u + 1] != BLOCKED)
        allowed = (n_ok | s_ok << 1 | w_ok << 2 | e_ok << 3 | (n_ok & w_ok) << 4 | (n_ok & e_ok) << 5
                   | (s_ok & w_ok) << 6 | (s_ok & e_ok) << 7)  # bit k: move k allowed
        for k in range(8):
            if not (allowed >> k) & 1:
                continue
            v = u + steps[k]
            cv = code[v]
            if cv == BLOCKED or SETTLED <= cv <= START:
                continue
            gv = gu + (1.0 if k < 4 else diagonal) * (1.0 + cost[v])
            if gv < g[v]:
                g[v] = gv
                code[v] = k
                dr = abs(v // pw - goal_r)
                dc = abs(v % pw - goal_c)
                f = gv + (max(dr, dc) + r2 * min(dr, dc))
                if size == cap:
                    cap *= 2
                    grown_keys = np.empty(2 * cap)
                    grown_keys[:2 * size] = keys[:2 * size]
                    keys = grown_keys
                    grown_cells = np.empty(cap, np.int64)
                    grown_cells[:size] = cells[:size]
                    cells = grown_cells
                i = size
                ng = -gv
                while i > 0:  # sift up
                    p = (i - 1) >> 1
                    pf = keys[2 * p]
                    if pf < f or (pf == f and keys[2 * p + 1] <= ng):
                        break
                    keys[2 * i] = pf
                    keys[2 * i + 1] = keys[2 * p + 1]
                    cells[i] = cells[p]
                    i = p
                keys[2 * i] = f
                keys[2 * i + 1] = ng
                cells[i] = v
                size += 1
    return False


def _walk_kernel(code: np.ndarray, pw: int, start: int, goal: int, base: int) -> np.ndarray:
    """(N, 2) unpadded (row, col) from start to goal, following the move codes back from goal."""
    steps = np.array([-pw, pw, -1, 1, -pw - 1, -pw + 1, pw - 1, pw + 1], np.int64)
    n_cells = 1
    v = goal
    while v != start:
        v -= steps[code[v] - base]
        n_cells += 1
    out = np.empty((n_cells, 2), np.int64)
    v = goal
    for i in range(n_cells - 1, -1, -1):
        out[i, 0] = v // pw - 1
        out[i, 1] = v % pw - 1
        if i > 0:
            v -= steps[code[v] - base]
    return out


@dataclass(frozen=True)
class Kernels:
    """The five kernels, compiled or plain."""

    bfs: Callable[[np.ndarray, int, int, int], bool]
    octile: Callable[[np.ndarray, int, int, int], bool]
    levels: Callable[[np.ndarray, np.ndarray, int, int, int, int], int]
    astar: Callable[[np.ndarray, np.ndarray, int, int, int], bool]
    walk: Callable[[np.ndarray, int, int, int, int], np.ndarray]


# The kernels as plain Python: the same results, only slowly (the tests run them on small grids).
PLAIN = Kernels(_bfs_kernel, _octile_kernel, _levels_kernel, _astar_kernel, _walk_kernel)


_COMPILE_LOCK = threading.Lock()
_BUILT: list[Kernels | None] = []  # the one build of this process (empty until then)


def _compiled() -> Kernels | None:
    with _COMPILE_LOCK:  # one build per process: a warm-up thread and a first plan never both compile
        if not _BUILT:
            _BUILT.append(_build())
        return _BUILT[0]


def compiled() -> Kernels | None:
    """The kernels compiled by numba (cached on disk next to this file), or None without numba.

    numba is imported here, on the first search, not when the planner is imported. Each kernel
    compiles on its first call: a few seconds once per install, then a fraction of a second per
    process to load from the cache.
    """
    return _compiled()


def _build() -> Kernels | None:
    try:
        from numba import njit
    except Exception:  # not installed, or an install that does not import against this numpy
        return None
    jit = njit(cache=True, nogil=True, boundscheck=False)
    return Kernels(jit(_bfs_kernel), jit(_octile_kernel), jit(_levels_kernel), jit(_astar_kernel),
                   jit(_walk_kernel))


_CHOSEN: list[bool] = []  # set by `searches` for a rerun: the recorded run's implementation


def available(exact_either_way: bool = False) -> bool:
    """True when the search module uses the compiled kernels: numba installed and not turned off.

    ``exact_either_way``: the caller's result is the same with both implementations (BFS): inside
    :func:`searches` (a rerun) it runs scipy's then, which needs no numba loaded.
    """
    if _CHOSEN and (exact_either_way or not _CHOSEN[-1]):
        return False
    return not _turned_off() and compiled() is not None


def _turned_off() -> bool:
    """``SK8O_PLANNING_KERNELS=0``: the scipy searches even where numba is installed."""
    return os.environ.get("SK8O_PLANNING_KERNELS", "1") == "0"


def implementation() -> str:
    """Which grid searches this process runs: "numba" (compiled kernels) or "scipy" (the fallback).

    Recordings note it: A* gives the same cost either way but may break equal-cost ties differently,
    so a rerun uses the recorded run's.
    """
    return "numba" if available() else "scipy"


def implementation_of_a_new_process() -> str:
    """What `implementation()` says in a new process of this environment, found without loading numba
    (a launcher names its executive process's searches for the recording without paying the load)."""
    if _turned_off() or importlib.util.find_spec("numba") is None:
        return "scipy"
    return "numba"


@contextmanager
def searches(name: str) -> Iterator[None]:
    """Within the block, run the grid searches a recording names ("numba" or "scipy").

    Only A* needs it (BFS gives the same path either way and runs scipy's here, with no numba to
    load). "numba" where numba is missing runs scipy's (a rerun may then see an A* tie differ).
    """
    _CHOSEN.append(name == "numba")
    try:
        yield
    finally:
        _CHOSEN.pop()


def _kernels() -> Kernels:
    return compiled() or PLAIN


def byte_grid(passable: np.ndarray) -> np.ndarray:
    """Padded byte grid of a 2-D passable mask: 255 passable, 254 blocked (and the ring)."""
    height, width = passable.shape
    if (height + 2) * (width + 2) >= 2**30:  # queue entries (2 x cell + 1) are 32-bit
        raise ValueError(f"grid of {height} x {width} cells is too large for 32-bit cell indices")
    code = np.zeros((height + 2, width + 2), dtype=np.uint8)
    code[1:-1, 1:-1] = passable
    code += np.uint8(BLOCKED)
    return code


def padded_cost(cell_cost: np.ndarray) -> np.ndarray:
    """Per-cell cost on the padded grid (flat, float64; 0 on the ring, which is never entered)."""
    height, width = cell_cost.shape
    cost = np.zeros((height + 2, width + 2))
    cost[1:-1, 1:-1] = cell_cost
    return cost.ravel()


def _ids(code: np.ndarray, start_rc: tuple[int, int], goal_rc: tuple[int, int]) -> tuple[int, int, int]:
    pw = code.shape[1]
    return pw, (start_rc[0] + 1) * pw + start_rc[1] + 1, (goal_rc[0] + 1) * pw + goal_rc[1] + 1


def bfs_path(passable: np.ndarray, start_rc: tuple[int, int], goal_rc: tuple[int, int]) -> np.ndarray | None:
    """Fewest-moves 8-connected cell path (N, 2) from start to goal over ``passable``, or None.

    Start and goal must be passable. The path is the one scipy's BFS over the cell graph gives.
    """
    if not (passable[start_rc] and passable[goal_rc]):
        return None
    code = byte_grid(passable)
    pw, start, goal = _ids(code, start_rc, goal_rc)
    flat = code.ravel()
    k = _kernels()
    if not k.bfs(flat, pw, start, goal):
        return None
    return k.walk(flat, pw, start, goal, 0)


def octile_path(passable: np.ndarray, start_rc: tuple[int, int], goal_rc: tuple[int, int],
                cost: np.ndarray | None = None) -> np.ndarray | None:
    """Least-cost 8-connected cell path (N, 2) or None; move length x (1 + cost of the entered cell).

    ``cost`` is :func:`padded_cost` of the per-cell cost, or None for plain octile lengths.
    """
    if not (passable[start_rc] and passable[goal_rc]):
        return None
    code = byte_grid(passable)
    pw, start, goal = _ids(code, start_rc, goal_rc)
    flat = code.ravel()
    k = _kernels()
    if cost is None:
        found = k.octile(flat, pw, start, goal)
    else:
        status = k.levels(flat, cost, pw, start, goal, MAX_COST_LEVELS)
        if status < 0:  # a cost of many distinct values: A* on a fresh grid
            flat = byte_grid(passable).ravel()
            status = int(k.astar(flat, cost, pw, start, goal))
        found = status > 0
    if not found:
        return None
    return k.walk(flat, pw, start, goal, SETTLED)


def warm_up() -> None:
    """Compile (or load from numba's cache) every kernel now, on a tiny grid.

    A live executive calls this before its first tick: the first plan of a fresh install would
    otherwise spend seconds compiling inside a control period.
    """
    if not available():
        return
    passable = np.ones((9, 9), dtype=bool)
    bfs_path(passable, (0, 0), (8, 8))
    octile_path(passable, (0, 0), (8, 8))
    octile_path(passable, (0, 0), (8, 8), padded_cost(np.zeros((9, 9))))
    distinct = np.arange(81, dtype=float).reshape(9, 9) / 80.0  # more values than MAX_COST_LEVELS: the A* kernel
    octile_path(passable, (0, 0), (8, 8), padded_cost(distinct))
