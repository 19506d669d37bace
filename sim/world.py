"""Simulated worlds: the room geometry the renderer draws and the tests score maps against.

A world file (YAML, ``sim/worlds/<name>.yaml``) describes a room in its own frame (x, y on the
floor, z up, floor at z = 0): walls as polylines with a height, boxes and vertical cylinders,
shiny patches (surfaces whose depth the D455 gets wrong, like the thesis' whiteboard), people
walking a path (:class:`sim.actors.Actor`), the robot's start pose and named goal points. Every
value is checked before anything runs; a mistake raises :class:`WorldError` whose text is
``file:line:column: key: expected ..., got ...``.

The map frame is the world frame moved so that the robot's start pose (x, y, yaw) is its origin
(``T_world_map``); goals are written in the world frame and converted with :meth:`World.goals_map`.

A world is named (``"lab"``: no path separator, no .yaml/.yml suffix) or is a path; ``resolve_world`` reads
a relative path from a given folder (a mission's). Only a regular file of at most ``MAX_WORLD_BYTES`` is
read, nesting and YAML alias expansion are bounded, so /dev/zero, a fifo or an alias bomb is a WorldError.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.composer import Composer
from ruamel.yaml.error import MarkedYAMLError
from ruamel.yaml.events import AliasEvent

from common.boundedfile import FileTooBig, NotARegularFile, read_bounded
from common.geometry import make_transform, rot_z
from common.gridmap import GridGeometry
from common.yamlpos import byte_position, did_you_mean, mark_position, node_position, problem_position

if TYPE_CHECKING:
    from sim.actors import Actor

WORLDS_DIR = Path(__file__).resolve().parent / "worlds"
WORLD_SUFFIXES = (".yaml", ".yml")

MAX_WORLD_BYTES = 64 * 1024
"""A world file's size, checked before it is read (the shipped worlds are at most 6 kB)."""
MAX_WORLD_DEPTH = 32
"""Nesting of YAML lists and mappings (a world needs 5)."""
MAX_WORLD_VALUES = 50_000
"""Values a world expands to, counting each alias as the whole value it repeats."""

# Procedural materials the renderer knows; a surface names one of them.
TEXTURES = ("floor", "paint", "poster", "wood", "cabinet", "metal", "whiteboard", "concrete",
            "ceiling", "fabric")


class WorldError(ValueError):
    """A world file that cannot be used; ``str()`` is the whole message a person needs."""

    def __init__(self, path: str, line: int, column: int, key: str, message: str) -> None:
        self.path = path
        self.line = line
        self.column = column
        self.key = key
        self.message = message
        super().__init__(f"{path}:{line}:{column}: {key}: {message}")


@dataclass(frozen=True, eq=False)
class Wall:
    """A vertical wall along a polyline, from the floor up to ``height_m`` (zero thickness)."""

    name: str
    points_xy: np.ndarray  # (N, 2) metres, world frame
    height_m: float
    texture: str
    texture_seed: int


@dataclass(frozen=True)
class Box:
    """An upright box turned by ``yaw_rad`` about its centre; spans z_min_m .. z_min_m + height_m."""

    name: str
    centre_xy: tuple[float, float]
    size_xy: tuple[float, float]
    height_m: float
    z_min_m: float
    yaw_rad: float
    texture: str
    texture_seed: int

    @property
    def z_max_m(self) -> float:
        return self.z_min_m + self.height_m


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder (chair leg, bin, pillar); spans z_min_m .. z_min_m + height_m."""

    name: str
    centre_xy: tuple[float, float]
    radius_m: float
    height_m: float
    z_min_m: float
    texture: str
    texture_seed: int

    @property
    def z_max_m(self) -> float:
        return self.z_min_m + self.height_m


@dataclass(frozen=True)
class ShinyPatch:
    """A vertical rectangle from ``p0`` to ``p1`` whose depth is invalid or too far.

    It faces the left side of the direction p0 -> p1 (place it on a wall with the room on that side).
    """

    name: str
    p0_xy: tuple[float, float]
    p1_xy: tuple[float, float]
    z_min_m: float
    z_max_m: float
    invalid_fraction: float


@dataclass(frozen=True, eq=False)
class World:
    """One room: geometry in the world frame, the robot's start pose and named goals."""

    name: str
    path: str
    size_xy_m: tuple[float, float]
    ceiling_height_m: float
    seed: int
    start_pose: tuple[float, float, float]  # x_m, y_m, yaw_rad in the world frame
    goals: dict[str, tuple[float, float]]  # world frame
    walls: tuple[Wall, ...] = ()
    boxes: tuple[Box, ...] = ()
    cylinders: tuple[Cylinder, ...] = ()
    shiny: tuple[ShinyPatch, ...] = ()
    description: str = ""
    actors: tuple[Actor, ...] = ()  # people walking; placed at a sim time (Actor.position)

    @property
    def shiny_patches(self) -> tuple[ShinyPatch, ...]:
        return self.shiny

    def T_world_map(self) -> np.ndarray:
        """Map frame -> world frame: the map origin is the start pose on the floor."""
        x, y, yaw = self.start_pose
        return make_transform(rot_z(yaw), (x, y, 0.0))

    def goals_map(self) -> dict[str, tuple[float, float]]:
        """Named goals in the map frame (what a mission running on the robot would use)."""
        x0, y0, yaw = self.start_pose
        c, s = math.cos(yaw), math.sin(yaw)
        out = {}
        for name, (gx, gy) in self.goals.items():
            dx, dy = gx - x0, gy - y0
            out[name] = (c * dx + s * dy, -s * dx + c * dy)
        return out

    def occupancy(self, geometry: GridGeometry, z_min_m: float = 0.05,
                  z_max_m: float = 1.0, t_s: float = 0.0) -> np.ndarray:
        """True occupancy of the world in a map-frame grid: cells that any obstacle touches.

        Only obstacles with some part between ``z_min_m`` and ``z_max_m`` count (the thesis'
        height band), so a desk top at 0.72 m counts and a ceiling lamp would not. Actors count
        where they are at sim time ``t_s``.
        """
        rows, cols = np.indices(geometry.shape)
        mx, my = geometry.centre_of(rows, cols)
        x0, y0, yaw = self.start_pose
        c, s = math.cos(yaw), math.sin(yaw)
        wx = x0 + c * mx - s * my
        wy = y0 + s * mx + c * my
        half = 0.5 * geometry.cell_size_m
        occupied = np.zeros(geometry.shape, dtype=bool)
        for wall in self.walls:
            if wall.height_m < z_min_m:
                continue
            for a, b in zip(wall.points_xy[:-1], wall.points_xy[1:], strict=True):
                occupied |= _segment_touches_cells(wx, wy, a, b, half)
        for box in self.boxes:
            if box.z_max_m < z_min_m or box.z_min_m > z_max_m:
                continue
            cb, sb = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
            dx, dy = wx - box.centre_xy[0], wy - box.centre_xy[1]
            lx = cb * dx + sb * dy
            ly = -sb * dx + cb * dy
            # A cell (rotated into the box frame) reaches at most half a diagonal beyond its centre.
            reach = half * (abs(cb) + abs(sb))
            occupied |= (np.abs(lx) <= box.size_xy[0] / 2 + reach) & (
                np.abs(ly) <= box.size_xy[1] / 2 + reach)
        for cyl in self.cylinders + tuple(actor.body(t_s) for actor in self.actors):
            if cyl.z_max_m < z_min_m or cyl.z_min_m > z_max_m:
                continue
            dx = np.maximum(np.abs(wx - cyl.centre_xy[0]) - half, 0.0)
            dy = np.maximum(np.abs(wy - cyl.centre_xy[1]) - half, 0.0)
            occupied |= dx * dx + dy * dy <= cyl.radius_m ** 2
        return occupied


def _segment_touches_cells(wx: np.ndarray, wy: np.ndarray, a: np.ndarray, b: np.ndarray,
                           half_m: float) -> np.ndarray:
    """Cells (given by centres) whose square the segment a-b passes through (conservative)."""
    ab = b - a
    length2 = float(ab @ ab)
    if length2 == 0.0:
        px, py = a
    else:
        u = np.clip(((wx - a[0]) * ab[0] + (wy - a[1]) * ab[1]) / length2, 0.0, 1.0)
        px = a[0] + u * ab[0]
        py = a[1] + u * ab[1]
    return (np.abs(wx - px) <= half_m * 1.0001) & (np.abs(wy - py) <= half_m * 1.0001) | (
        np.hypot(wx - px, wy - py) <= half_m)


def list_worlds() -> list[str]:
    """Names of the shipped worlds (file stems in ``sim/worlds``)."""
    return sorted(p.stem for p in WORLDS_DIR.glob("*.yaml"))


def is_world_name(ref: str | Path) -> bool:
    """A shipped world's name ("lab"), not a path: no path separator and no .yaml/.yml suffix."""
    text = str(ref)
    separators = {sep for sep in ("/", os.sep, os.altsep) if sep is not None}
    return not any(sep in text for sep in separators) and Path(text).suffix not in WORLD_SUFFIXES


def resolve_world(ref: str, base_dir: str | Path | None) -> str:
    """What load_world should get for `ref` written in a file in `base_dir`: a name as it is, a relative
    path joined to base_dir (a mission's world is found next to the mission, wherever it is run from)."""
    if is_world_name(ref) or base_dir is None or Path(ref).is_absolute():
        return ref
    return str(Path(base_dir) / ref)


def load_world(name_or_path: str | Path) -> World:
    """Load and validate a world by name (``"lab"``) or by path to a YAML file."""
    path = Path(name_or_path)
    if is_world_name(name_or_path):
        candidate = WORLDS_DIR / f"{name_or_path}.yaml"
        if not candidate.exists():
            names = list_worlds()
            raise WorldError(str(name_or_path), 0, 0, "world", f"expected one of {', '.join(names)} or a .yaml "
                             f"path{did_you_mean(str(name_or_path), names)}")
        path = candidate
    text = _read_world_text(path)
    yaml = YAML(typ="rt")
    yaml.Composer = _DepthComposer
    try:
        doc = yaml.load(text)
    except _TooDeep as exc:
        raise WorldError(str(path), *mark_position(exc.mark), "yaml",
                         f"nested deeper than {MAX_WORLD_DEPTH} levels") from None
    except RecursionError:  # defensive: _DepthComposer stops long before
        raise WorldError(str(path), 1, 1, "yaml", "nested too deeply to read") from None
    except MarkedYAMLError as exc:
        line, col = problem_position(exc, default=(0, 0))
        raise WorldError(str(path), line, col, "yaml", f"not valid YAML: {exc.problem}") from None
    _check_expansion(doc, str(path))
    return _Parser(str(path)).world(doc, default_name=path.stem)


def _read_world_text(path: Path) -> str:
    """The file's text, read only when it is a regular file within MAX_WORLD_BYTES (never blocks on a
    fifo, never reads /dev/zero); WorldError with line 0 otherwise."""
    def fail(message: str) -> WorldError:
        return WorldError(str(path), 0, 0, "world", message)

    try:
        data = read_bounded(path, MAX_WORLD_BYTES)
    except FileTooBig as exc:
        raise fail(f"{exc}, the limit for a world") from None
    except NotARegularFile as exc:
        raise fail(str(exc)) from None
    except FileNotFoundError:
        raise fail("file does not exist") from None
    except OSError as exc:
        raise fail(f"cannot read it: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise WorldError(str(path), *byte_position(data, exc.start), "yaml", "not UTF-8 text") from None



class _TooDeep(Exception):
    """Composing stopped at the event (`mark`) that would nest past MAX_WORLD_DEPTH."""

    def __init__(self, mark: Any) -> None:
        super().__init__("nested too deeply")
        self.mark = mark


class _DepthComposer(Composer):
    """ruamel's composer, stopped before nesting passes MAX_WORLD_DEPTH (and Python's recursion limit)."""

    def __init__(self, loader: Any = None) -> None:
        super().__init__(loader)
        self.nesting = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.parser.peek_event()
        if isinstance(event, AliasEvent):
            return super().compose_node(parent, index)
        if self.nesting >= MAX_WORLD_DEPTH:
            raise _TooDeep(event.start_mark)
        self.nesting += 1
        try:
            return super().compose_node(parent, index)
        finally:
            self.nesting -= 1


def _check_expansion(doc: Any, path: str) -> None:
    """Refuse a document whose aliases repeat values past MAX_WORLD_VALUES, at the top-level key where
    the count runs out: the loader walks every repeat, so a small file could otherwise cost minutes."""
    if not isinstance(doc, CommentedMap):
        return
    left = MAX_WORLD_VALUES
    for key in doc:
        stack = [doc[key]]
        while stack:
            value = stack.pop()
            left -= 1
            if left < 0:  # a key merged in with << has no position of its own: 1:1
                raise WorldError(path, *node_position(doc, key), str(key),
                                 f"the world expands to more than {MAX_WORLD_VALUES} values (through YAML aliases?)")
            if isinstance(value, dict):
                stack.extend(value.values())
            elif isinstance(value, list):
                stack.extend(value)


# --- validation -------------------------------------------------------------------------------


class _Parser:
    """Turns a ruamel round-trip document into a World, with positions for every error."""

    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, node: Any, key: Any, where: str, message: str) -> WorldError:
        """The error at key (or item) `key` of `node`, else at `node`, else at 1:1."""
        return WorldError(self.path, *node_position(node, key), where, message)

    def mapping(self, node: Any, where: str, allowed: dict[str, bool], parent: Any = None,
                parent_key: Any = None) -> CommentedMap:
        """Check that ``node`` is a mapping with only ``allowed`` keys (True = required)."""
        if not isinstance(node, CommentedMap):
            raise self.fail(parent, parent_key, where, f"expected a mapping, got {_show(node)}")
        for key in node:
            if key not in allowed:
                raise self.fail(node, key, f"{where}.{key}" if where else str(key),
                                f"unknown key, expected one of {', '.join(allowed)}{did_you_mean(str(key), allowed)}")
        for key, required in allowed.items():
            if required and key not in node:
                raise self.fail(parent if parent is not None else node, parent_key, where or key,
                                f"missing required key '{key}'")
        return node

    def number(self, node: CommentedMap, key: str, where: str, default: float | None = None,
               minimum: float | None = None, maximum: float | None = None,
               strict_min: bool = False) -> float:
        if key not in node:
            if default is None:
                raise self.fail(node, None, where, f"missing required key '{key}'")
            return float(default)
        value = node[key]
        name = f"{where}.{key}" if where else key
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(node, key, name, f"expected a number, got {_show(value)}")
        value = float(value)
        if not math.isfinite(value):
            raise self.fail(node, key, name, f"expected a finite number, got {value}")
        if minimum is not None and (value < minimum or (strict_min and value <= minimum)):
            rel = ">" if strict_min else ">="
            raise self.fail(node, key, name, f"expected a number {rel} {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise self.fail(node, key, name, f"expected a number <= {maximum}, got {value}")
        return value

    def point(self, node: Any, key: Any, where: str, positive: bool = False) -> tuple[float, float]:
        value = node[key]
        ok = (isinstance(value, list) and len(value) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value))
        if ok and positive:
            ok = all(v > 0 for v in value)
        if not ok:
            what = "2 positive numbers" if positive else "2 numbers [x, y]"
            raise self.fail(node, key, where, f"expected a list of {what}, got {_show(value)}")
        return float(value[0]), float(value[1])

    def text(self, node: CommentedMap, key: str, where: str, default: str | None = None,
             choices: tuple[str, ...] | None = None) -> str:
        if key not in node:
            if default is None:
                raise self.fail(node, None, where, f"missing required key '{key}'")
            return default
        value = node[key]
        name = f"{where}.{key}"
        if not isinstance(value, str):
            raise self.fail(node, key, name, f"expected a string, got {_show(value)}")
        if choices is not None and value not in choices:
            raise self.fail(node, key, name,
                            f"expected one of {', '.join(choices)}, got '{value}'{did_you_mean(value, choices)}")
        return value

    def integer(self, node: CommentedMap, key: str, where: str, default: int) -> int:
        if key not in node:
            return default
        value = node[key]
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(node, key, f"{where}.{key}", f"expected an integer, got {_show(value)}")
        return int(value)

    def sequence(self, doc: CommentedMap, key: str) -> list:
        if key not in doc:
            return []
        value = doc[key]
        if not isinstance(value, CommentedSeq):
            raise self.fail(doc, key, key, f"expected a list, got {_show(value)}")
        return value

    def world(self, doc: Any, default_name: str) -> World:
        if not isinstance(doc, CommentedMap):
            raise WorldError(self.path, 1, 1, "world", f"expected a mapping at the top, got {_show(doc)}")
        self.mapping(doc, "", {"name": False, "description": False, "size_m": True,
                               "ceiling_height_m": False, "seed": False, "start": True,
                               "goals": False, "walls": False, "boxes": False,
                               "cylinders": False, "shiny": False, "actors": False})
        name = self.text(doc, "name", "world", default=default_name)
        description = self.text(doc, "description", "world", default="")
        size = self.point(doc, "size_m", "size_m", positive=True)
        ceiling = self.number(doc, "ceiling_height_m", "", default=2.6, minimum=0.5)
        seed = self.integer(doc, "seed", "world", default=0)

        start_node = self.mapping(doc["start"], "start", {"x": True, "y": True, "yaw_deg": False},
                                  doc, "start")
        start = (self.number(start_node, "x", "start"), self.number(start_node, "y", "start"),
                 math.radians(self.number(start_node, "yaw_deg", "start", default=0.0)))

        goals: dict[str, tuple[float, float]] = {}
        if "goals" in doc:
            goal_node = doc["goals"]
            if not isinstance(goal_node, CommentedMap):
                raise self.fail(doc, "goals", "goals", f"expected a mapping name: [x, y], got {_show(goal_node)}")
            for gname in goal_node:
                goals[str(gname)] = self.point(goal_node, gname, f"goals.{gname}")

        walls = []
        for i, node in enumerate(self.sequence(doc, "walls")):
            where = f"walls[{i}]"
            m = self.mapping(node, where, {"name": False, "points": True, "height_m": False,
                                           "texture": False, "texture_seed": False},
                             doc["walls"], i)
            pts_node = m["points"]
            if not isinstance(pts_node, CommentedSeq) or len(pts_node) < 2:
                raise self.fail(m, "points", f"{where}.points",
                                f"expected a list of at least 2 points [x, y], got {_show(pts_node)}")
            pts = np.array([self.point(pts_node, j, f"{where}.points[{j}]")
                            for j in range(len(pts_node))])
            wname = self.text(m, "name", where, default=f"wall{i}")
            walls.append(Wall(wname, pts, self.number(m, "height_m", where, default=ceiling,
                                                      minimum=0.0, strict_min=True),
                              self.text(m, "texture", where, default="paint", choices=TEXTURES),
                              self.integer(m, "texture_seed", where, _surface_seed(seed, wname))))

        boxes = []
        for i, node in enumerate(self.sequence(doc, "boxes")):
            where = f"boxes[{i}]"
            m = self.mapping(node, where, {"name": False, "centre": True, "size": True,
                                           "height_m": True, "z_min_m": False, "yaw_deg": False,
                                           "texture": False, "texture_seed": False},
                             doc["boxes"], i)
            bname = self.text(m, "name", where, default=f"box{i}")
            boxes.append(Box(bname, self.point(m, "centre", f"{where}.centre"),
                             self.point(m, "size", f"{where}.size", positive=True),
                             self.number(m, "height_m", where, minimum=0.0, strict_min=True),
                             self.number(m, "z_min_m", where, default=0.0, minimum=0.0),
                             math.radians(self.number(m, "yaw_deg", where, default=0.0)),
                             self.text(m, "texture", where, default="wood", choices=TEXTURES),
                             self.integer(m, "texture_seed", where, _surface_seed(seed, bname))))

        cylinders = []
        for i, node in enumerate(self.sequence(doc, "cylinders")):
            where = f"cylinders[{i}]"
            m = self.mapping(node, where, {"name": False, "centre": True, "radius_m": True,
                                           "height_m": True, "z_min_m": False, "texture": False,
                                           "texture_seed": False},
                             doc["cylinders"], i)
            cname = self.text(m, "name", where, default=f"cylinder{i}")
            cylinders.append(Cylinder(cname, self.point(m, "centre", f"{where}.centre"),
                                      self.number(m, "radius_m", where, minimum=0.0, strict_min=True),
                                      self.number(m, "height_m", where, minimum=0.0, strict_min=True),
                                      self.number(m, "z_min_m", where, default=0.0, minimum=0.0),
                                      self.text(m, "texture", where, default="metal", choices=TEXTURES),
                                      self.integer(m, "texture_seed", where, _surface_seed(seed, cname))))

        shiny = []
        for i, node in enumerate(self.sequence(doc, "shiny")):
            where = f"shiny[{i}]"
            m = self.mapping(node, where, {"name": False, "from": True, "to": True,
                                           "z_min_m": True, "z_max_m": True,
                                           "invalid_fraction": False}, doc["shiny"], i)
            z0 = self.number(m, "z_min_m", where, minimum=0.0)
            z1 = self.number(m, "z_max_m", where, minimum=z0, strict_min=True)
            p0 = self.point(m, "from", f"{where}.from")
            p1 = self.point(m, "to", f"{where}.to")
            if p0 == p1:
                raise self.fail(m, "to", f"{where}.to", "expected a point different from 'from'")
            shiny.append(ShinyPatch(self.text(m, "name", where, default=f"shiny{i}"), p0, p1, z0, z1,
                                    self.number(m, "invalid_fraction", where, default=0.6,
                                                minimum=0.0, maximum=1.0)))

        taken = {obj.name: kind for kind, objs in (("wall", walls), ("box", boxes), ("cylinder", cylinders))
                 for obj in objs}
        return World(name=name, path=self.path, size_xy_m=size, ceiling_height_m=ceiling,
                     seed=seed, start_pose=start, goals=goals, walls=tuple(walls),
                     boxes=tuple(boxes), cylinders=tuple(cylinders), shiny=tuple(shiny),
                     description=description, actors=self.actors(doc, taken))

    def actors(self, doc: CommentedMap, taken: dict[str, str]) -> tuple[Actor, ...]:
        """People walking a path; each name is used by no other object, so a contact names one thing."""
        from sim.actors import ACTOR_MODES, Actor  # sim.actors builds on this module's Cylinder

        actors = []
        for i, node in enumerate(self.sequence(doc, "actors")):
            where = f"actors[{i}]"
            m = self.mapping(node, where, {"name": False, "path": True, "speed_mps": True, "radius_m": False,
                                           "height_m": False, "start_s": False, "mode": False, "texture": False},
                             doc["actors"], i)
            aname = self.text(m, "name", where, default=f"actor{i}")
            if aname in taken:
                raise self.fail(m, "name" if "name" in m else None, f"{where}.name",
                                f"expected a name no other object has, '{aname}' is a {taken[aname]}'s")
            taken[aname] = "actor"
            path_node = m["path"]
            if not isinstance(path_node, CommentedSeq) or len(path_node) < 2:
                raise self.fail(m, "path", f"{where}.path",
                                f"expected a list of at least 2 points [x, y], got {_show(path_node)}")
            path = tuple(self.point(path_node, j, f"{where}.path[{j}]") for j in range(len(path_node)))
            actors.append(Actor(aname, path, self.number(m, "speed_mps", where, minimum=0.0, strict_min=True),
                                self.number(m, "radius_m", where, default=0.25, minimum=0.0, strict_min=True),
                                self.number(m, "height_m", where, default=1.7, minimum=0.0, strict_min=True),
                                self.number(m, "start_s", where, default=0.0, minimum=0.0),
                                self.text(m, "mode", where, default="once", choices=ACTOR_MODES),
                                self.text(m, "texture", where, default="fabric", choices=TEXTURES)))
        return tuple(actors)


def _surface_seed(world_seed: int, surface_name: str) -> int:
    """A stable per-surface texture seed (Python's hash() is salted per process)."""
    digest = hashlib.blake2b(f"{world_seed}/{surface_name}".encode(), digest_size=4).digest()
    return int.from_bytes(digest, "little")


def _show(value: Any) -> str:
    if isinstance(value, (CommentedMap, dict)):
        return "a mapping"
    if isinstance(value, (CommentedSeq, list)):
        return f"[{', '.join(_show(v) for v in value)}]" if len(value) <= 4 else f"a list of {len(value)}"
    if value is None:
        return "nothing"
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:60]}... ({len(text)} characters)"
