"""Can the robot get from a world's start to each of its goals on the true map?

The check is the conservative one the generated worlds are built to pass: the world's true occupancy
(:meth:`World.occupancy`, the mapping's 0.05-1 m height band) at 5 cm, every occupied cell grown by the
footprint radius plus a margin, then the free cells connected to the start (4-connected, so no path
squeezes diagonally between two cells). A goal must lie in the start's region and keep a clearance from
every obstacle: the planner's goal check rejects a goal close to an obstacle even when a path exists.
The start needs room to spin in place. People walking (actors) count where they stand at the start.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from common.gridmap import GridGeometry
from sim.collision import nearest_obstacle
from sim.robot import RobotParams
from sim.world import World

CELL_M = 0.05
"""Grid cell of the check: fine enough that a 0.9 m doorway is not lost to rasterisation."""
MARGIN_M = 0.15
"""Kept beyond the footprint from every obstacle on a route (the planner keeps its own margins too)."""
GOAL_CLEARANCE_M = 0.45
"""A goal this close to an obstacle's footprint is refused by the planner's goal check."""
START_CLEARANCE_M = 0.6
"""Room around the start: the robot turns in place there before it has mapped anything."""
BAND_TOP_M = 1.0
"""Top of the occupancy band: a desk top at 0.72 m counts, as it does in the robot's own map."""


@dataclass(frozen=True, eq=False)
class Reachability:
    """The rasterised check of one world, in the world frame (north up), for goal picking and pictures."""

    geometry: GridGeometry  # world-frame grid
    occupied: np.ndarray  # (rows, cols) bool: an obstacle touches the cell
    blocked: np.ndarray  # occupied grown by footprint + margin: the robot's centre may not be there
    reachable: np.ndarray  # free cells connected to the start (all False when the start is blocked)
    clearance_m: np.ndarray  # lower bound of each cell centre's distance to an obstacle
    inflation_m: float

    def reachable_at(self, x: float, y: float) -> bool:
        row, col = self.geometry.cell_of(x, y)
        return bool(self.geometry.contains(row, col) and self.reachable[row, col])


def _world_frame(world: World) -> World:
    """The same world with the start at the world origin, so World.occupancy rasterises in the world frame."""
    return dataclasses.replace(world, start_pose=(0.0, 0.0, 0.0))


def world_extent(world: World, pad_m: float = 0.5) -> tuple[float, float, float, float]:
    """x0, y0, x1, y1 covering the room, every obstacle, the start and the goals, plus a pad."""
    xs = [0.0, world.size_xy_m[0], world.start_pose[0]] + [g[0] for g in world.goals.values()]
    ys = [0.0, world.size_xy_m[1], world.start_pose[1]] + [g[1] for g in world.goals.values()]
    for wall in world.walls:
        xs += [float(wall.points_xy[:, 0].min()), float(wall.points_xy[:, 0].max())]
        ys += [float(wall.points_xy[:, 1].min()), float(wall.points_xy[:, 1].max())]
    for box in world.boxes:
        r = 0.5 * math.hypot(*box.size_xy)
        xs += [box.centre_xy[0] - r, box.centre_xy[0] + r]
        ys += [box.centre_xy[1] - r, box.centre_xy[1] + r]
    for cyl in world.cylinders:
        xs += [cyl.centre_xy[0] - cyl.radius_m, cyl.centre_xy[0] + cyl.radius_m]
        ys += [cyl.centre_xy[1] - cyl.radius_m, cyl.centre_xy[1] + cyl.radius_m]
    return min(xs) - pad_m, min(ys) - pad_m, max(xs) + pad_m, max(ys) + pad_m


def world_grid(world: World, cell_m: float = CELL_M) -> GridGeometry:
    """A world-frame grid over :func:`world_extent`."""
    x0, y0, x1, y1 = world_extent(world)
    return GridGeometry(cell_m, int(math.ceil((x1 - x0) / cell_m)), int(math.ceil((y1 - y0) / cell_m)), x0, y0)


def true_occupancy(world: World, geometry: GridGeometry) -> np.ndarray:
    """World-frame occupancy over ``geometry`` in the mapping's height band."""
    return _world_frame(world).occupancy(geometry, z_max_m=BAND_TOP_M)


def reachability(world: World, margin_m: float = MARGIN_M, robot_radius_m: float | None = None,
                 cell_m: float = CELL_M) -> Reachability:
    """Rasterise, inflate and label the world once (see the module docstring)."""
    radius = RobotParams().radius_m if robot_radius_m is None else robot_radius_m
    geometry = world_grid(world, cell_m)
    occupied = true_occupancy(world, geometry)
    # An occupied cell's obstacle may stand anywhere in it: subtract half its diagonal from the distance.
    slack = cell_m * math.sqrt(0.5)
    if occupied.any():
        centre_distance = np.asarray(ndimage.distance_transform_edt(~occupied)) * cell_m
    else:
        centre_distance = np.full(occupied.shape, np.inf)
    clearance = np.where(occupied, 0.0, np.maximum(centre_distance - slack, 0.0))
    inflation = radius + margin_m
    blocked = occupied | (clearance < inflation)
    labels, _ = ndimage.label(~blocked)
    row, col = geometry.cell_of(world.start_pose[0], world.start_pose[1])
    start_label = int(labels[row, col]) if geometry.contains(row, col) else 0
    reachable = labels == start_label if start_label else np.zeros(occupied.shape, dtype=bool)
    return Reachability(geometry, occupied, blocked, reachable, clearance, inflation)


def exact_clearance_m(world: World, x: float, y: float) -> tuple[float, str]:
    """Distance from (x, y) to the nearest obstacle footprint in the occupancy band, and what it is."""
    near = nearest_obstacle(world, x, y, body_height_m=BAND_TOP_M)
    return near.clearance_m, near.label


def check_reachable(world: World, margin_m: float = MARGIN_M, robot_radius_m: float | None = None,
                    goal_clearance_m: float = GOAL_CLEARANCE_M,
                    start_clearance_m: float = START_CLEARANCE_M) -> list[str]:
    """What stops the robot from reaching the world's goals, one line each; [] when every goal is fine."""
    start, goals = _problems(world, margin_m, robot_radius_m, goal_clearance_m, start_clearance_m)
    return start + list(goals.values())


def goal_problems(world: World, margin_m: float = MARGIN_M, robot_radius_m: float | None = None,
                  goal_clearance_m: float = GOAL_CLEARANCE_M) -> dict[str, str]:
    """The goals :func:`check_reachable` objects to, by name (a goal past a blocked start is not judged)."""
    return _problems(world, margin_m, robot_radius_m, goal_clearance_m, 0.0)[1]


def _problems(world: World, margin_m: float, robot_radius_m: float | None, goal_clearance_m: float,
              start_clearance_m: float) -> tuple[list[str], dict[str, str]]:
    start: list[str] = []
    goals: dict[str, str] = {}
    x0, y0, _ = world.start_pose
    start_gap, start_near = exact_clearance_m(world, x0, y0)
    if start_gap < start_clearance_m:
        start.append(f"start ({x0:.2f}, {y0:.2f}): only {max(start_gap, 0.0):.2f} m from {start_near} "
                     f"(needs {start_clearance_m:.2f} m to turn in place)")
    reach = reachability(world, margin_m, robot_radius_m)
    start_free = reach.reachable_at(x0, y0)
    if not start_free and not start:
        start.append(f"start ({x0:.2f}, {y0:.2f}): inside the obstacles grown by {reach.inflation_m:.2f} m")
    for name, (gx, gy) in world.goals.items():
        gap, near = exact_clearance_m(world, gx, gy)
        where = f"goal '{name}' ({gx:.2f}, {gy:.2f})"
        if gap < goal_clearance_m:
            goals[name] = f"{where}: only {max(gap, 0.0):.2f} m from {near} (needs {goal_clearance_m:.2f} m)"
        elif start_free and not reach.reachable_at(gx, gy):
            goals[name] = (f"{where}: not reachable from the start with obstacles grown by "
                           f"{reach.inflation_m:.2f} m (footprint + margin)")
    return start, goals
