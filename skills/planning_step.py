"""The planning step that the `plan` and `replan` skills share: plan, compare, adopt, publish.

Glue between the executive's context (blackboard, cache, publishers) and the planning library:
the algorithms, the planning window and the route geometry live in skills/planning.
"""

from __future__ import annotations

import functools
from dataclasses import replace
from typing import Any

import numpy as np

from common.gridmap import OutsideGridError
from skills import keys
from skills.context import ExecutiveContext
from skills.inputs import GridView
from skills.planning import PlanningError, plan_path, plan_to_msg
from skills.planning.costmap import CLEARANCE_M, ROBOT_RADIUS_M, Costmap, CostmapConfig, build_costmap
from skills.planning.route import remaining_length_m, sample_path
from skills.planning.window import cover_points, crop, planning_window

# Cells of the path this close to the robot are not checked for blockage: the robot stands there, and
# its own inflated neighbourhood may touch a wall it is driving along. (The follower's free-distance
# limit checks that stretch against the footprint itself.)
_IGNORE_NEAR_ROBOT_M = 0.3


def costmap_config(params: dict[str, Any]) -> CostmapConfig:
    """The costmap rules a skill's parameters ask for (skills.params.COSTMAP_PARAMS)."""
    return _costmap_config(params.get("robot_radius_m", ROBOT_RADIUS_M), params.get("clearance_m", CLEARANCE_M),
                           params.get("inflation_cells"), params.get("infer_gap_m", 1.0),
                           params.get("shadow_reach_m", 0.5))


@functools.lru_cache(maxsize=32)
def _costmap_config(robot_radius_m: Any, clearance_m: Any, inflation_cells: Any, infer_gap_m: Any,
                    shadow_reach_m: Any) -> CostmapConfig:
    """One CostmapConfig per set of parameter values (asked for every tick; a frozen value, so shared)."""
    return CostmapConfig(robot_radius_m=float(robot_radius_m), clearance_m=float(clearance_m),
                         inflation_cells=None if inflation_cells is None else int(inflation_cells),
                         infer_gap_m=float(infer_gap_m), shadow_reach_m=float(shadow_reach_m))


_NO_MARKS = np.zeros((0, 2))
_NO_MARKS.flags.writeable = False


def marked_obstacles(ctx: ExecutiveContext) -> np.ndarray:
    """Map points the executive itself marked occupied (where the robot stalled).

    None yet (nearly always): one shared empty array, not a new one for each costmap question a tick asks.
    """
    marks = ctx.blackboard.get(keys.MARKED_OBSTACLES)
    if marks is None or (isinstance(marks, list) and not marks):
        return _NO_MARKS
    return np.asarray(marks, dtype=float).reshape(-1, 2)


def costmap_for(ctx: ExecutiveContext, grid: GridView, params: dict[str, Any]) -> Costmap:
    """The costmap of ``grid``, built once per grid, rule set and set of marks.

    A grid message whose cells are the ones of the previous grid (same geometry, same log-odds) keeps
    that grid's costmaps: a costmap is a function of the cells, the rules and the marks alone.
    Kept in the context, not the module: two executives (a live one and a rerun) never share it.
    """
    config = costmap_config(params)
    marks = marked_obstacles(ctx)
    grid_key = (id(grid.log_odds), grid.seq)
    cache = ctx.cache
    if cache.get("costmap_grid") != grid_key:
        cells = cache.get("costmap_cells")  # the previous grid's (geometry, log-odds), kept alive here
        same_cells = (cells is not None and cells[0] == grid.geometry
                      and np.array_equal(cells[1], grid.log_odds))
        cache["costmap_grid"] = grid_key
        cache["costmap_cells"] = (grid.geometry, grid.log_odds)
        if not same_cells:
            cache["costmaps"] = {}  # only the newest grid matters
    costmaps: dict = cache["costmaps"]
    key = (config, marks.tobytes())
    if key not in costmaps:
        costmaps[key] = build_costmap(grid.log_odds, grid.geometry, config, marks)
    return costmaps[key]


def path_blocked(ctx: ExecutiveContext, grid: GridView, path_xy: np.ndarray, params: dict[str, Any],
                 pose: tuple[float, float, float] | None = None) -> bool:
    """True when the path crosses an inflated (or inferred) obstacle of ``grid`` ahead of the robot."""
    pts = sample_path(path_xy, grid.geometry.cell_size_m / 2)
    if pose is not None:
        pts = pts[np.hypot(pts[:, 0] - pose[0], pts[:, 1] - pose[1]) > _IGNORE_NEAR_ROBOT_M]
    if len(pts) == 0:
        return False
    rows, cols = grid.geometry.cell_of(pts[:, 0], pts[:, 1])
    inside = grid.geometry.contains(rows, cols)
    mask = costmap_for(ctx, grid, params).seen_blocked  # inferred walls are hypotheses: they block no path
    return bool(mask[rows[inside], cols[inside]].any())


def _padded(cells: np.ndarray, widths: tuple[tuple[int, int], tuple[int, int]], value: float | bool) -> np.ndarray:
    """``np.pad`` of ``cells`` with ``value``; the array itself when nothing is added (the search only reads
    what it is given, and a plan whose pose and goal lie well inside the grid need not copy four grids)."""
    if widths == ((0, 0), (0, 0)):
        return cells
    return np.pad(cells, widths, constant_values=value)


def plan_once(ctx: ExecutiveContext, goal: tuple[float, float] | None, params: dict[str, Any], *,
              trigger: str, keep_unless_shorter_by_m: float | None = None) -> tuple[bool, str]:
    """Plan from the current pose; adopt and publish the path. Returns (ok, what happened)."""
    pose = ctx.inputs.robot_xy_yaw()
    grid = ctx.inputs.grid
    if goal is None:
        return False, "no goal (set_goal or a goal parameter is needed)"
    if pose is None:
        return False, "no pose to plan from"
    if grid is None:
        return False, "no map yet"
    try:
        costmap = costmap_for(ctx, grid, params)
        widths, geometry = cover_points(grid.geometry, [pose[:2], goal])
        log_odds = _padded(grid.log_odds, widths, 0.0)  # unknown beyond the map
        closed, seen_closed = costmap.blocked, costmap.seen_blocked
        if costmap.goal_inside_outline(*grid.geometry.cell_of(*goal)):
            outside = costmap.outside_outline
            closed = closed | outside  # the goal is in the seen room: stay in it
            seen_closed = seen_closed | outside
        blocked = _padded(closed, widths, False)
        relaxed = _padded(seen_closed, widths, False)
        shadow = _padded(costmap.shadow, widths, False)
        rows, cols = planning_window(log_odds, geometry, [pose[:2], goal])
        log_odds, geometry = log_odds[rows, cols], crop(geometry, rows, cols)
        result = plan_path(log_odds, geometry, pose[:2], goal, blocked=blocked[rows, cols],
                           avoid=shadow[rows, cols], relaxed=relaxed[rows, cols],
                           planner=params.get("planner", "bfs"),
                           allow_unknown=bool(params.get("allow_unknown", True)))
    except (OutsideGridError, PlanningError) as exc:
        return False, f"cannot plan: {exc}"
    plan_id = int(ctx.blackboard.get(keys.PATH_ID, 0)) + 1
    if not result.ok:
        msg = plan_to_msg(result, pose[:2], goal, ctx.now_ns, plan_id=plan_id, trigger=trigger)
        ctx.publish_path(msg)
        return False, f"no path to ({goal[0]:.2f}, {goal[1]:.2f}): {result.reason}"
    # Only a replan that may keep its path looks at the old one (plan does not read `path`).
    old = ctx.blackboard.get(keys.PATH) if keep_unless_shorter_by_m is not None else None
    if keep_unless_shorter_by_m is not None and old is not None and not path_blocked(ctx, grid, old, params, pose):
        old_left = remaining_length_m(pose, old)
        if result.length_m > old_left - keep_unless_shorter_by_m:
            return True, f"kept path ({old_left:.2f} m left; new {result.length_m:.2f} m not shorter by " \
                         f"{keep_unless_shorter_by_m:.2f} m)"
    path_xy = np.array(result.path_xy, dtype=float)
    if not result.goal_snapped:  # end exactly on the goal, not on its cell's centre
        path_xy[-1] = goal
    ctx.blackboard.set(keys.PATH, path_xy)
    ctx.blackboard.set(keys.PATH_ID, plan_id)
    if plan_id > 1:
        ctx.counters["replans"] += 1
    adopted = replace(result, path_xy=path_xy)
    ctx.publish_path(plan_to_msg(adopted, pose[:2], goal, ctx.now_ns, plan_id=plan_id, trigger=trigger))
    return True, f"path {plan_id}: {result.length_m:.2f} m via {result.pass_used} ({result.planner})"


__all__ = ["costmap_config", "costmap_for", "marked_obstacles", "path_blocked", "plan_once"]
