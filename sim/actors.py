"""People who walk through a simulated world: a vertical cylinder moving along a polyline.

An actor is pure data plus a position function of sim time, so the collision check, the ground-truth
occupancy and the renderer all place it from the same number and agree on where it is at each step.
Everything is in the world frame (the room's own x, y; see :mod:`sim.world`).
"""

from __future__ import annotations

import bisect
import hashlib
import math
import numbers
from dataclasses import dataclass, replace
from functools import cached_property
from itertools import accumulate
from typing import Any

import numpy as np

from sim.world import TEXTURES, Cylinder

ACTOR_MODES = ("once", "loop", "back_and_forth")
"""once: stop at the last waypoint; loop: walk back to the first and around again; back_and_forth:
turn at either end."""


@dataclass(frozen=True)
class Actor:
    """A person walking the polyline ``waypoints`` at ``speed_mps`` from sim time ``start_s``.

    Before ``start_s`` the actor stands at the first waypoint. For collision and rendering it is a
    vertical cylinder of ``radius_m`` from the floor up to ``height_m``.
    """

    name: str
    waypoints: tuple[tuple[float, float], ...]
    speed_mps: float
    radius_m: float = 0.25
    height_m: float = 1.7
    start_s: float = 0.0
    mode: str = "once"
    texture: str = "fabric"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"an actor needs a non-empty name, got {self.name!r}")
        where = f"actor '{self.name}'"
        points = _points(self.waypoints, where)
        object.__setattr__(self, "waypoints", points)
        for key in ("speed_mps", "radius_m", "height_m"):
            value = getattr(self, key)
            if not _finite(value) or value <= 0:
                raise ValueError(f"{where}: {key} must be a number > 0, got {value!r}")
            object.__setattr__(self, key, float(value))
        if not _finite(self.start_s) or self.start_s < 0:
            raise ValueError(f"{where}: start_s must be a sim time >= 0 s, got {self.start_s!r}")
        object.__setattr__(self, "start_s", float(self.start_s))
        if self.mode not in ACTOR_MODES:
            raise ValueError(f"{where}: mode must be one of {', '.join(ACTOR_MODES)}, got {self.mode!r}")
        if self.texture not in TEXTURES:
            raise ValueError(f"{where}: texture must be one of {', '.join(TEXTURES)}, got {self.texture!r}")

    @cached_property
    def _path(self) -> tuple[tuple[float, float], ...]:
        """The points walked in one pass: closed for "loop"."""
        return self.waypoints + (self.waypoints[0],) if self.mode == "loop" else self.waypoints

    @cached_property
    def _along(self) -> tuple[float, ...]:
        """Distance along the path at each of its points."""
        path = self._path
        return tuple(accumulate((math.dist(a, b) for a, b in zip(path[:-1], path[1:], strict=True)), initial=0.0))

    @property
    def path_length_m(self) -> float:
        """Length of one pass: first to last waypoint, and back to the first for "loop"."""
        return self._along[-1]

    @property
    def walk_end_s(self) -> float:
        """Sim time a "once" walk ends at the last waypoint (inf for the modes that go on)."""
        if self.mode != "once" and self.path_length_m > 0:
            return math.inf
        return self.start_s + self.path_length_m / self.speed_mps

    @property
    def texture_seed(self) -> int:
        """Stable per-name texture placement (Python's hash() is salted per process)."""
        digest = hashlib.blake2b(f"actor/{self.name}".encode(), digest_size=4).digest()
        return int.from_bytes(digest, "little")

    def position(self, t_s: float) -> tuple[float, float]:
        """(x, y) in the world frame at sim time ``t_s``."""
        s = self._distance_along(float(t_s))
        along = self._along
        i = min(max(bisect.bisect_right(along, s) - 1, 0), len(along) - 2)
        (x0, y0), (x1, y1) = self._path[i], self._path[i + 1]
        seg = along[i + 1] - along[i]
        u = (s - along[i]) / seg if seg > 0 else 0.0
        return x0 + u * (x1 - x0), y0 + u * (y1 - y0)

    def positions(self, t_s: Any) -> np.ndarray:
        """(N, 2) positions at an array of sim times (for plots and path checks)."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        s = np.vectorize(self._distance_along, otypes=[float])(t)
        path = np.asarray(self._path)
        return np.stack([np.interp(s, self._along, path[:, 0]), np.interp(s, self._along, path[:, 1])], axis=1)

    def body(self, t_s: float) -> Cylinder:
        """The cylinder the actor occupies at ``t_s``: what collides and what is drawn."""
        return Cylinder(self.name, self.position(t_s), self.radius_m, self.height_m, 0.0, self.texture,
                        self.texture_seed)

    def standing_at(self, xy: tuple[float, float]) -> Actor:
        """The same person standing still at ``xy`` from now on."""
        return replace(self, waypoints=(xy, xy))

    def _distance_along(self, t_s: float) -> float:
        """Distance walked along the path at ``t_s``, folded by the mode."""
        length = self._along[-1]
        walked = max(t_s - self.start_s, 0.0) * self.speed_mps
        if length <= 0.0 or self.mode == "once":
            return min(walked, length)
        if self.mode == "loop":
            return walked % length
        folded = walked % (2.0 * length)
        return folded if folded <= length else 2.0 * length - folded


def _finite(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _points(waypoints: Any, where: str) -> tuple[tuple[float, float], ...]:
    """Waypoints as a tuple of float pairs, or a ValueError saying which one is wrong."""
    try:
        items = list(waypoints)
    except TypeError:
        items = None
    if items is None or len(items) < 2:
        raise ValueError(f"{where}: waypoints must be at least 2 points (x, y) in the world frame, "
                         f"got {waypoints!r}")
    out = []
    for i, p in enumerate(items):
        pair = list(p) if isinstance(p, (tuple, list, np.ndarray)) else None
        if pair is None or len(pair) != 2 or not all(_finite(v) for v in pair):
            raise ValueError(f"{where}: waypoint {i} must be 2 finite numbers (x, y), got {p!r}")
        out.append((float(pair[0]), float(pair[1])))
    return tuple(out)
