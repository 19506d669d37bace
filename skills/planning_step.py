"""The planning step that the `plan` and `replan` skills share: plan, compare, adopt, publish.

Pure glue between the executive's context and the planning library; the algorithms stay in
skills/planning.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from common.gridmap import GridGeometry, OutsideGridError
from skills import keys
from skills.context import ExecutiveContext
from skills.inputs import GridView
from skills.planning import PlanningError, plan_path, plan_to_msg
from skills.planning.costmap import CLEARANCE_M, ROBOT_RADIUS_M, Costmap, CostmapConfig, build_costmap

# Cells of the path this close to the robot are not checked for blockage: the robot stands there, and
# its own inflated neighbourhood may touch a wall it is driving along. (The follower's free-distance
# limit checks that stretch against the footprint itself.)
_IGNORE_NEAR_ROBOT_M = 0.3


def sample_path(path_xy: np.ndarray, step_m: float) -> np.ndarray:
    """Points every ``step_m`` along a polyline (vertices included)."""
    path_xy = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    if len(path_xy) < 2:
        return path_xy
    seg = np.diff(path_xy, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    s = np.concatenate([[0.0], np.cumsum(lengths)])
    samples = np.arange(0.0, s[-1], step_m)
    xs = np.interp(samples, s, path_xy[:, 0])
    ys = np.interp(samples, s, path_xy[:, 1])
    return np.vstack([np.stack([xs, ys], axis=1), path_xy[-1:]])


def distance_to_path(pose: tuple[float, float, float], path_xy: np.ndarray) -> float:
    """Shortest distance from the robot to the polyline (exact, per segment)."""
    path_xy = np.asarray(path_xy, dtype=float).reshape(-1, 2)
    p = np.array(pose[:2], dtype=float)
    if len(path_xy) == 1:
        return float(np.hypot(*(path_xy[0] - p)))
    a, b = path_xy[:-1], path_xy[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12), 0.0, 1.0)
    closest = a + ab * t[:, None]
    return float(np.min(np.hypot(closest[:, 0] - p[0], closest[:, 1] - p[1])))


def remaining_length_m(pose: tuple[float, float, float], path_xy: np.ndarray) -> float:
    pts = sample_path(path_xy, 0.05)
    i = int(np.argmin(np.hypot(pts[:, 0] - pose[0], pts[:, 1] - pose[1])))
    return float(np.linalg.norm(np.diff(pts[i:], axis=0), axis=1).sum())


def costmap_config(params: dict[str, Any]) -> CostmapConfig:
    """The costmap rules a skill's parameters ask for (skills.params.COSTMAP_PARAMS)."""
    cells = params.get("inflation_cells")
    return CostmapConfig(robot_radius_m=float(params.get("robot_radius_m", ROBOT_RADIUS_M)),
                         clearance_m=float(params.get("clearance_m", CLEARANCE_M)),
                         inflation_cells=None if cells is None else int(cells),
                         infer_gap_m=float(params.get("infer_gap_m", 1.0)),
                         shadow_reach_m=float(params.get("shadow_reach_m", 0.5)))


def marked_obstacles(ctx: ExecutiveContext) -> np.ndarray:
    """Map points the executive itself marked occupied (where the robot stalled)."""
    return np.asarray(ctx.blackboard.get(keys.MARKED_OBSTACLES, []), dtype=float).reshape(-1, 2)


def costmap_for(ctx: ExecutiveContext, grid: GridView, params: dict[str, Any]) -> Costmap:
    """The costmap of ``grid``, built once per grid message, rule set and set of marks.

    Kept in the context, not the module: two executives (a live one and a rerun) never share it.
    """
    config = costmap_config(params)
    marks = marked_obstacles(ctx)
    grid_key = (id(grid.log_odds), grid.seq)
    if ctx.cache.get("costmap_grid") != grid_key:
        ctx.cache["costmap_grid"] = grid_key
        ctx.cache["costmaps"] = {}  # only the newest grid matters
    costmaps: dict = ctx.cache["costmaps"]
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


MAX_PLANNING_EXTENT_M = 200.0


def cover_points(geometry: GridGeometry, points: list[tuple[float, float]], margin_m: float = 2.0
                 ) -> tuple[tuple[tuple[int, int], tuple[int, int]], GridGeometry]:
    """Padding (np.pad widths: rows, cols) that puts every point inside the grid, and the new geometry.

    Pad the log-odds with 0 (unknown) and the obstacle mask with False (goals beyond the map).

    Beyond the mapped area nothing is known, which is exactly what unknown cells say; the planner's
    second pass may route through them and the replan policy corrects the route as the map grows.
    """
    g = geometry
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    c = g.cell_size_m
    x0, y0 = g.origin_x_m, g.origin_y_m
    x1, y1 = x0 + g.width * c, y0 + g.height * c
    pad_left = max(0, int(np.ceil((x0 - (min(xs) - margin_m)) / c)))
    pad_right = max(0, int(np.ceil((max(xs) + margin_m - x1) / c)))
    pad_down = max(0, int(np.ceil((y0 - (min(ys) - margin_m)) / c)))
    pad_up = max(0, int(np.ceil((max(ys) + margin_m - y1) / c)))
    widths = ((pad_down, pad_up), (pad_left, pad_right))
    if not (pad_left or pad_right or pad_down or pad_up):
        return widths, geometry
    new = GridGeometry(c, g.width + pad_left + pad_right, g.height + pad_down + pad_up,
                       x0 - pad_left * c, y0 - pad_down * c)
    if max(new.width, new.height) * c > MAX_PLANNING_EXTENT_M:
        raise OutsideGridError(f"goal is more than {MAX_PLANNING_EXTENT_M:.0f} m from the mapped area")
    return widths, new


def planning_window(log_odds: np.ndarray, geometry: GridGeometry, points: list[tuple[float, float]],
                    margin_m: float = 2.0) -> tuple[slice, slice]:
    """Rows and columns that hold every known cell and the given points, plus a margin.

    Searching the whole 20 x 20 m grid costs several times more than the part the robot has seen;
    a route that leaves the seen area by more than the margin would run through unknown space
    beyond it, which replanning could only correct after a long detour.
    """
    known = log_odds != 0.0
    rows = np.flatnonzero(known.any(axis=1))
    cols = np.flatnonzero(known.any(axis=0))
    pr, pc = geometry.cell_of(np.array([p[0] for p in points]), np.array([p[1] for p in points]))
    m = int(np.ceil(margin_m / geometry.cell_size_m))
    r_lo = min([int(pr.min())] + ([int(rows[0])] if len(rows) else [])) - m
    r_hi = max([int(pr.max())] + ([int(rows[-1])] if len(rows) else [])) + m + 1
    c_lo = min([int(pc.min())] + ([int(cols[0])] if len(cols) else [])) - m
    c_hi = max([int(pc.max())] + ([int(cols[-1])] if len(cols) else [])) + m + 1
    return (slice(max(0, r_lo), min(geometry.height, r_hi)), slice(max(0, c_lo), min(geometry.width, c_hi)))


def crop(geometry: GridGeometry, rows: slice, cols: slice) -> GridGeometry:
    c = geometry.cell_size_m
    return GridGeometry(c, cols.stop - cols.start, rows.stop - rows.start,
                        geometry.origin_x_m + cols.start * c, geometry.origin_y_m + rows.start * c)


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
        log_odds = np.pad(grid.log_odds, widths, constant_values=0.0)  # unknown beyond the map
        closed, seen_closed = costmap.blocked, costmap.seen_blocked
        if costmap.goal_inside_outline(*grid.geometry.cell_of(*goal)):
            closed = closed | costmap.outside_outline  # the goal is in the seen room: stay in it
            seen_closed = seen_closed | costmap.outside_outline
        blocked = np.pad(closed, widths, constant_values=False)
        relaxed = np.pad(seen_closed, widths, constant_values=False)
        shadow = np.pad(costmap.shadow, widths, constant_values=False)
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


__all__ = ["costmap_for", "costmap_config", "distance_to_path", "marked_obstacles", "path_blocked", "plan_once", "remaining_length_m", "sample_path"]
