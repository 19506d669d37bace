"""Plan in map coordinates on a log-odds grid: the entry point the `plan` skill calls."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace

import numpy as np
from scipy import ndimage

from common.gridmap import FREE, OCCUPIED, GridGeometry, classify
from skills.planning.inflation import clearance_cost, inflate
from skills.planning.result import (
    PASS_AVOIDING_SHADOWS,
    PASS_KNOWN_FREE,
    PASS_THROUGH_INFERRED,
    PlanningError,
    PlanResult,
)
from skills.planning.search import plan_astar, plan_bfs
from skills.planning.smoothing import prune_path

PLANNERS = ("bfs", "astar")


def snap_to_free(blocked: np.ndarray, rc: tuple[int, int], tolerance_cells: float) -> tuple[int, int] | None:
    """Nearest cell that is not blocked within ``tolerance_cells`` (Euclidean), or None.

    Looks only at a window around the cell, so the cost does not grow with the grid.
    """
    row, col = rc
    if not blocked[row, col]:
        return (row, col)
    reach = int(math.ceil(tolerance_cells))
    r0, r1 = max(0, row - reach), min(blocked.shape[0], row + reach + 1)
    c0, c1 = max(0, col - reach), min(blocked.shape[1], col + reach + 1)
    window = blocked[r0:r1, c0:c1]
    if window.all():
        return None
    distance, (near_r, near_c) = ndimage.distance_transform_edt(window, return_indices=True)
    lr, lc = row - r0, col - c0
    if distance[lr, lc] > tolerance_cells + 1e-9:
        return None
    return (int(near_r[lr, lc]) + r0, int(near_c[lr, lc]) + c0)


def _cells_in_metres(text: str, geometry: GridGeometry, cells: Iterable[tuple[int, int] | None]) -> str:
    """The planner's cell indices, as a person reads them: map coordinates of the cell centres."""
    for rc in cells:
        if rc is None:
            continue
        x, y = geometry.centre_of(rc[0], rc[1])
        text = text.replace(str(tuple(int(v) for v in rc)), f"({float(x):.2f}, {float(y):.2f}) m")
    return text


def _prune_mask(result: PlanResult, blocked: np.ndarray, known_free: np.ndarray | None,
                avoid: np.ndarray | None, relaxed: np.ndarray | None = None) -> np.ndarray:
    """Cells a shortcut may not touch: those the pass that found the route kept out of.

    A route found over known-free cells stays on them when pruned, and one that kept out of the
    unseen shadows stays out of them; a shortcut may not cut a corner the search went round.
    """
    mask = (relaxed if result.pass_used == PASS_THROUGH_INFERRED and relaxed is not None else blocked).copy()
    if result.pass_used == PASS_KNOWN_FREE and known_free is not None:
        mask |= ~known_free
    elif result.pass_used == PASS_AVOIDING_SHADOWS and avoid is not None:
        mask |= avoid
    for rc in (result.cells[0], result.cells[-1]):
        mask[int(rc[0]), int(rc[1])] = False
    return mask


def plan_path(grid_log_odds: np.ndarray, geometry: GridGeometry,
              start_xy: tuple[float, float], goal_xy: tuple[float, float], *,
              planner: str = "bfs", inflation_m: float = 0.2, inflation_cells: int | None = None,
              inflation_shape: str = "square", snap_tolerance_m: float = 0.3,
              use_known_free: bool = True, allow_unknown: bool = True, prune: bool = True,
              clearance_reach_m: float = 0.5, clearance_weight: float = 2.0,
              blocked: np.ndarray | None = None, avoid: np.ndarray | None = None,
              avoid_cost: float = 3.0, relaxed: np.ndarray | None = None) -> PlanResult:
    """Path from ``start_xy`` to ``goal_xy`` (map metres) through the inflated grid.

    Obstacles (``classify`` OCCUPIED) grow by ``inflation_cells`` if given, else by
    ``inflation_m`` (thesis: 2 cells = 0.2 m, square), unless a ready ``blocked`` mask is given.
    The search tries known-free cells first (``use_known_free``), then every cell that is not an
    obstacle (``allow_unknown``). A start or goal inside that region moves to the nearest
    free cell within ``snap_tolerance_m`` or the request fails with that reason. A point outside
    the grid raises :class:`common.gridmap.OutsideGridError`. ``planner`` is "bfs" (thesis, fewest
    moves) or "astar" (octile length plus clearance cost). ``path_xy`` holds the pruned
    waypoints (cell centres); ``cells`` the full cell path. ``avoid`` (the unseen shadows of a
    :class:`skills.planning.costmap.Costmap`) is kept out of when a route exists without it; A*
    also charges ``avoid_cost`` per move into such a cell when it cannot. ``relaxed`` (the blocked
    mask without inferred walls) allows a last pass across walls that were inferred, never seen.
    """
    if planner not in PLANNERS:
        raise PlanningError(f"planner must be one of {PLANNERS}, got {planner!r}")
    if grid_log_odds.shape != geometry.shape:
        raise PlanningError(f"grid shape {grid_log_odds.shape} != geometry shape {geometry.shape}")
    if inflation_m < 0 or snap_tolerance_m < 0:
        raise PlanningError("inflation_m and snap_tolerance_m must be non-negative")
    start_rc = geometry.checked_cell(*start_xy)
    goal_rc = geometry.checked_cell(*goal_xy)
    classes = classify(grid_log_odds)
    if blocked is None:
        radius_cells = (int(inflation_cells) if inflation_cells is not None
                        else int(round(inflation_m / geometry.cell_size_m)))
        blocked = inflate(classes == OCCUPIED, radius_cells, inflation_shape)
    elif blocked.shape != geometry.shape:
        raise PlanningError(f"blocked shape {blocked.shape} != geometry shape {geometry.shape}")
    if avoid is not None and avoid.shape != geometry.shape:
        raise PlanningError(f"avoid shape {avoid.shape} != geometry shape {geometry.shape}")
    known_free = (classes == FREE) if use_known_free or not allow_unknown else None

    tolerance_cells = snap_tolerance_m / geometry.cell_size_m
    snapped: dict[str, tuple[int, int]] = {}
    for name, rc in (("start", start_rc), ("goal", goal_rc)):
        free_rc = snap_to_free(blocked, rc, tolerance_cells)
        if free_rc is None:
            return PlanResult(False, planner, start_rc=start_rc, goal_rc=goal_rc,
                              reason=_cells_in_metres(f"{name} {tuple(rc)} is inside an inflated obstacle "
                                                      f"with no free cell within {snap_tolerance_m:.2f} m",
                                                      geometry, [rc]))
        snapped[name] = free_rc

    if planner == "bfs":
        result = plan_bfs(blocked, known_free, snapped["start"], snapped["goal"],
                          allow_unknown=allow_unknown, avoid=avoid, relaxed=relaxed)
    else:
        cost = clearance_cost(blocked, geometry.cell_size_m, reach_m=clearance_reach_m,
                              weight=clearance_weight)
        if avoid is not None:
            cost = cost + avoid_cost * avoid
        result = plan_astar(blocked, known_free, snapped["start"], snapped["goal"], cell_cost=cost,
                            allow_unknown=allow_unknown, avoid=avoid, relaxed=relaxed)

    notes = [f"{name} moved from {tuple(rc)} to {snapped[name]} out of an inflated obstacle"
             for name, rc in (("start", start_rc), ("goal", goal_rc)) if snapped[name] != rc]
    reason = _cells_in_metres("; ".join(([result.reason] if result.reason else []) + notes), geometry,
                              [start_rc, goal_rc, snapped["start"], snapped["goal"]])
    if not result.ok:
        return replace(result, reason=reason)
    waypoints = prune_path(_prune_mask(result, blocked, known_free, avoid, relaxed), result.cells) if prune \
        else result.cells
    x, y = geometry.centre_of(waypoints[:, 0], waypoints[:, 1])
    path_xy = np.stack([x, y], axis=1)
    return replace(result, reason=reason, path_xy=path_xy,
                    length_m=float(np.linalg.norm(np.diff(path_xy, axis=0), axis=1).sum()),
                    start_snapped=snapped["start"] != start_rc,
                    goal_snapped=snapped["goal"] != goal_rc)
