"""What a generated world is before it becomes YAML: plain geometry, and the placement helpers the kinds share.

Each kind (sim/worldgen_office.py, _warehouse.py, _maze.py) draws everything from the one
``numpy.random.Generator`` it is given, in a fixed order, so a seed always gives the same world. Furniture
is placed by rejection: a candidate rectangle must keep a gap from what is already placed and stay out of
the keep-out zones (the start, the approaches to doorways, the mouth of the alcove, the narrow gap), so
the rooms stay connected; whether they really are is decided afterwards on the rasterised map
(sim.worldgen), not here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.world import TEXTURES

MAX_SOLIDS = 140
"""Boxes plus cylinders in one world: the renderer draws every face, so a 320x240 run stays fast."""
FURNITURE_GAP_M = 0.9
"""Free space kept between two pieces of furniture: wider than the planner's inflated footprint."""


def _texture(name: str) -> str:
    if name not in TEXTURES:  # a renamed material must fail here, not as a WorldError at load
        raise ValueError(f"unknown texture {name!r}")
    return name


@dataclass
class WallSpec:
    name: str
    points: list[tuple[float, float]]
    height_m: float
    texture: str


@dataclass
class BoxSpec:
    name: str
    centre: tuple[float, float]
    size: tuple[float, float]
    height_m: float
    z_min_m: float
    yaw_deg: float
    texture: str


@dataclass
class CylinderSpec:
    name: str
    centre: tuple[float, float]
    radius_m: float
    height_m: float
    z_min_m: float
    texture: str


@dataclass
class ShinySpec:
    name: str
    p0: tuple[float, float]
    p1: tuple[float, float]
    z_min_m: float
    z_max_m: float
    invalid_fraction: float


@dataclass
class Layout:
    """One generated world before goals are picked: geometry, start and what the comments should say."""

    kind: str
    size: tuple[float, float]
    ceiling_m: float
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, yaw in degrees
    walls: list[WallSpec] = field(default_factory=list)
    boxes: list[BoxSpec] = field(default_factory=list)
    cylinders: list[CylinderSpec] = field(default_factory=list)
    shiny: list[ShinySpec] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    summary: str = ""
    goal_candidates: np.ndarray | None = None  # (N, 2) points goals must be picked from, or None: anywhere
    flip: tuple[bool, bool] = (False, False)  # mirror east-west, north-south once laid out (see mirror())

    @property
    def solids(self) -> int:
        return len(self.boxes) + len(self.cylinders)

    def wall(self, name: str, points: list[tuple[float, float]], height_m: float, texture: str) -> None:
        self.walls.append(WallSpec(name, [(_r(x), _r(y)) for x, y in points], _r(height_m), _texture(texture)))

    def box(self, name: str, centre: tuple[float, float], size: tuple[float, float], height_m: float,
            texture: str, z_min_m: float = 0.0, yaw_deg: float = 0.0) -> None:
        self.boxes.append(BoxSpec(name, (_r(centre[0]), _r(centre[1])), (_r(size[0]), _r(size[1])),
                                  _r(height_m), _r(z_min_m), round(yaw_deg % 180.0, 1), _texture(texture)))

    def cylinder(self, name: str, centre: tuple[float, float], radius_m: float, height_m: float,
                 texture: str, z_min_m: float = 0.0) -> None:
        self.cylinders.append(CylinderSpec(name, (_r(centre[0]), _r(centre[1])), _r(radius_m), _r(height_m),
                                           _r(z_min_m), _texture(texture)))

    def at(self, x: float, y: float) -> str:
        """"(x, y)" where a point laid out now ends up after mirror(), for the notes."""
        w, h = self.size
        return f"({w - x if self.flip[0] else x:.1f}, {h - y if self.flip[1] else y:.1f})"

    def mirror(self) -> None:
        """Mirror everything in place about the room's centre lines as ``flip`` says (more variety from
        one recipe); called once, after the layout is complete."""
        flip_x, flip_y = self.flip
        if not (flip_x or flip_y):
            return
        w, h = self.size

        def p(q: tuple[float, float]) -> tuple[float, float]:
            return (_r(w - q[0]) if flip_x else q[0], _r(h - q[1]) if flip_y else q[1])

        for wall in self.walls:
            wall.points = [p(q) for q in wall.points]
        for box in self.boxes:
            box.centre = p(box.centre)
            if flip_x != flip_y:
                box.yaw_deg = round((-box.yaw_deg) % 180.0, 1)
        for cyl in self.cylinders:
            cyl.centre = p(cyl.centre)
        for patch in self.shiny:
            patch.p0, patch.p1 = p(patch.p0), p(patch.p1)
            if flip_x != flip_y:  # one reflection turns the patch's facing side round
                patch.p0, patch.p1 = patch.p1, patch.p0
        x, y, yaw = self.start
        yaw = 180.0 - yaw if flip_x else yaw
        yaw = -yaw if flip_y else yaw
        self.start = (*p((x, y)), round(yaw % 360.0, 1))
        if self.goal_candidates is not None:
            c = self.goal_candidates.copy()
            if flip_x:
                c[:, 0] = w - c[:, 0]
            if flip_y:
                c[:, 1] = h - c[:, 1]
            self.goal_candidates = c


def _r(v: float) -> float:
    """Millimetres are plenty; short numbers keep the files small and diffable."""
    return round(float(v), 3)


# --- placement --------------------------------------------------------------------------------


Rect = tuple[float, float, float, float]  # x0, y0, x1, y1


class Placer:
    """Rectangles already taken and zones to keep clear; answers "does this candidate fit?"."""

    def __init__(self) -> None:
        self.items = np.zeros((0, 4))
        self.keepouts = np.zeros((0, 4))

    @staticmethod
    def _gaps(rect: Rect, rects: np.ndarray) -> np.ndarray:
        x0, y0, x1, y1 = rect
        dx = np.maximum(0.0, np.maximum(rects[:, 0] - x1, x0 - rects[:, 2]))
        dy = np.maximum(0.0, np.maximum(rects[:, 1] - y1, y0 - rects[:, 3]))
        return np.hypot(dx, dy)

    def fits(self, rect: Rect, gap_m: float = FURNITURE_GAP_M) -> bool:
        overlaps_keepout = ((self.keepouts[:, 0] < rect[2]) & (rect[0] < self.keepouts[:, 2])
                            & (self.keepouts[:, 1] < rect[3]) & (rect[1] < self.keepouts[:, 3]))
        return not overlaps_keepout.any() and bool(np.all(self._gaps(rect, self.items) >= gap_m))

    def take(self, rect: Rect) -> None:
        self.items = np.vstack([self.items, rect])

    def keep_clear(self, rect: Rect) -> None:
        self.keepouts = np.vstack([self.keepouts, rect])


@dataclass(frozen=True)
class Side:
    """One side of a room rectangle: origin on the wall, u along it, n into the room (n = u turned left)."""

    origin: np.ndarray
    u: np.ndarray
    n: np.ndarray
    length: float
    depth: float  # room extent along n

    def point(self, t: float, s: float) -> tuple[float, float]:
        q = self.origin + t * self.u + s * self.n
        return float(q[0]), float(q[1])

    def rect(self, t0: float, t1: float, s0: float, s1: float) -> Rect:
        a = self.origin + t0 * self.u + s0 * self.n
        b = self.origin + t1 * self.u + s1 * self.n
        return (min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))

    @property
    def yaw_deg(self) -> float:
        """Heading of u: a box with its length along the wall."""
        return math.degrees(math.atan2(self.u[1], self.u[0]))


def sides(room: Rect) -> list[Side]:
    x0, y0, x1, y1 = room
    w, h = x1 - x0, y1 - y0
    return [Side(np.array([x0, y0]), np.array([1.0, 0.0]), np.array([0.0, 1.0]), w, h),
            Side(np.array([x1, y0]), np.array([0.0, 1.0]), np.array([-1.0, 0.0]), h, w),
            Side(np.array([x1, y1]), np.array([-1.0, 0.0]), np.array([0.0, -1.0]), w, h),
            Side(np.array([x0, y1]), np.array([0.0, -1.0]), np.array([1.0, 0.0]), h, w)]


def inside(rect: Rect, room: Rect, margin_m: float = 0.0) -> bool:
    return (rect[0] >= room[0] + margin_m and rect[1] >= room[1] + margin_m
            and rect[2] <= room[2] - margin_m and rect[3] <= room[3] - margin_m)


def rotated(centre: tuple[float, float], yaw_deg: float, dx: float, dy: float) -> tuple[float, float]:
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    return centre[0] + c * dx - s * dy, centre[1] + s * dx + c * dy


def pick(rng: np.random.Generator, options: tuple[str, ...]) -> str:
    return options[int(rng.integers(len(options)))]


def span(rng: np.random.Generator, lo: float, hi: float, step: float = 0.01) -> float:
    """A uniform draw rounded to ``step`` (tidy numbers in the file)."""
    return round(float(rng.uniform(lo, hi)) / step) * step


# --- options --------------------------------------------------------------------------------

OPTIONS: dict[str, dict[str, tuple[float, float]]] = {
    "office": {"rooms": (2, 3), "doorway_min_m": (0.9, 1.6), "doorway_max_m": (0.9, 1.6), "clutter": (0.0, 2.0)},
    "warehouse": {"aisle_min_m": (1.0, 3.0), "aisle_max_m": (1.0, 3.0), "pallets": (0, 12)},
    "maze": {"rows": (2, 10), "cols": (2, 10), "cell_m": (1.4, 3.0), "loops": (0, 40)},
}
"""What each kind takes as options, with the allowed ranges."""
PAIRED_DEFAULTS = {"doorway": (1.0, 1.2), "aisle": (1.1, 2.0)}
"""Defaults of the NAME_min_m / NAME_max_m option pairs (a draw is uniform between them)."""
INTEGER_OPTIONS = frozenset({"rooms", "pallets", "rows", "cols", "loops"})
