"""Ground-truth clearance between the robot's footprint and the world's obstacles.

The footprint is a circle on the floor; an obstacle counts when some part of it is lower than
the robot's body height (a desk top at 0.72 m does not touch a 0.6 m tall robot, its legs do).
Actors (people) are cylinders standing on the floor, placed where they are at the sim time asked for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.world import World

DEFAULT_BODY_HEIGHT_M = 0.60


@dataclass(frozen=True)
class NearestObstacle:
    """The obstacle whose footprint is nearest to a point, and the distance to it.

    ``kind`` is "wall", "box", "cylinder" or "person" ("" when the world has no obstacle the body can touch);
    ``clearance_m`` is negative inside the obstacle's footprint.
    """

    kind: str
    name: str
    clearance_m: float

    @property
    def label(self) -> str:
        """How people name it: ``box 'crate'`` (empty when there is no obstacle)."""
        return f"{self.kind} '{self.name}'" if self.kind else ""


NO_OBSTACLE = NearestObstacle("", "", math.inf)


def nearest_obstacle(world: World, x: float, y: float, body_height_m: float = DEFAULT_BODY_HEIGHT_M,
                     t_s: float = 0.0) -> NearestObstacle:
    """The obstacle footprint nearest to the point (x, y) in the world frame at sim time ``t_s``, with its
    clearance."""
    best = NO_OBSTACLE
    p = np.array([x, y], dtype=float)
    for wall in world.walls:
        a = wall.points_xy[:-1]
        ab = wall.points_xy[1:] - a
        length2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
        u = np.clip(np.einsum("ij,ij->i", p - a, ab) / length2, 0.0, 1.0)
        closest = a + u[:, None] * ab
        d = float(np.min(np.hypot(*(closest - p).T)))
        if d < best.clearance_m:
            best = NearestObstacle("wall", wall.name, d)
    for box in world.boxes:
        if box.z_min_m >= body_height_m:
            continue
        c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
        dx, dy = x - box.centre_xy[0], y - box.centre_xy[1]
        qx = abs(c * dx + s * dy) - box.size_xy[0] / 2
        qy = abs(-s * dx + c * dy) - box.size_xy[1] / 2
        d = math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0)
        if d < best.clearance_m:
            best = NearestObstacle("box", box.name, d)
    for cyl in world.cylinders:
        if cyl.z_min_m >= body_height_m:
            continue
        d = math.hypot(x - cyl.centre_xy[0], y - cyl.centre_xy[1]) - cyl.radius_m
        if d < best.clearance_m:
            best = NearestObstacle("cylinder", cyl.name, d)
    for actor in world.actors:
        ax, ay = actor.position(t_s)
        d = math.hypot(x - ax, y - ay) - actor.radius_m
        if d < best.clearance_m:
            best = NearestObstacle("person", actor.name, d)
    return best


def min_clearance_m(world: World, x: float, y: float, body_height_m: float = DEFAULT_BODY_HEIGHT_M,
                    t_s: float = 0.0) -> float:
    """Distance in metres from the point (x, y) to the nearest obstacle footprint (negative inside)."""
    return nearest_obstacle(world, x, y, body_height_m, t_s).clearance_m


def footprint_collides(world: World, x: float, y: float, radius_m: float = 0.16,
                       body_height_m: float = DEFAULT_BODY_HEIGHT_M, t_s: float = 0.0) -> bool:
    """True when a footprint circle of ``radius_m`` at (x, y) overlaps an obstacle at sim time ``t_s``."""
    return min_clearance_m(world, x, y, body_height_m, t_s) < radius_m
