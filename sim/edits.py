"""A world changed during a run: objects added, moved and removed by name.

A World is a value: every edit returns a new one (``dataclasses.replace`` with new tuples, the other
objects shared), so whoever still holds the old world keeps a consistent picture, and the renderer
can tell by comparing the two what it has to redraw. Everything is in the world frame.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

from common.yamlpos import did_you_mean
from sim.actors import Actor
from sim.world import TEXTURES, Box, Cylinder, Wall, World

KINDS = ("wall", "box", "cylinder", "person")
"""What object_kind says; "person" is an actor, named as the collision check names it."""


class UnknownObjectError(KeyError):
    """No object of that name; ``str()`` is the whole message (a plain KeyError would quote it)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "unknown object"


def object_names(world: World) -> tuple[str, ...]:
    """Names of the walls, boxes, cylinders and actors, in that order."""
    return tuple(o.name for _, objects in _groups(world) for o in objects)


def object_kind(world: World, name: str) -> str:
    """"wall", "box", "cylinder" or "person"; UnknownObjectError when no object has that name."""
    for kind, objects in _groups(world):
        if any(o.name == name for o in objects):
            return kind
    raise _unknown(world, name)


def _groups(world: World) -> tuple[tuple[str, Sequence[Wall | Box | Cylinder | Actor]], ...]:
    """The world's objects by kind."""
    return tuple(zip(KINDS, (world.walls, world.boxes, world.cylinders, world.actors), strict=True))


def with_box(world: World, box: Box) -> World:
    """``world`` with ``box`` added."""
    if not isinstance(box, Box):
        raise TypeError(f"add_box needs a sim.world.Box, got {type(box).__name__}")
    where = _new_name(world, box.name, "box")
    _check_xy(box.centre_xy, f"{where}: centre_xy")
    _check_xy(box.size_xy, f"{where}: size_xy", positive=True)
    _check_number(box.height_m, f"{where}: height_m", positive=True)
    _check_number(box.z_min_m, f"{where}: z_min_m", minimum=0.0)
    _check_number(box.yaw_rad, f"{where}: yaw_rad")
    _check_texture(box.texture, where)
    return replace(world, boxes=(*world.boxes, box))


def with_cylinder(world: World, cylinder: Cylinder) -> World:
    """``world`` with ``cylinder`` added."""
    if not isinstance(cylinder, Cylinder):
        raise TypeError(f"add_cylinder needs a sim.world.Cylinder, got {type(cylinder).__name__}")
    where = _new_name(world, cylinder.name, "cylinder")
    _check_xy(cylinder.centre_xy, f"{where}: centre_xy")
    _check_number(cylinder.radius_m, f"{where}: radius_m", positive=True)
    _check_number(cylinder.height_m, f"{where}: height_m", positive=True)
    _check_number(cylinder.z_min_m, f"{where}: z_min_m", minimum=0.0)
    _check_texture(cylinder.texture, where)
    return replace(world, cylinders=(*world.cylinders, cylinder))


def with_actor(world: World, actor: Actor) -> World:
    """``world`` with ``actor`` added (an Actor checks its own values when it is made)."""
    if not isinstance(actor, Actor):
        raise TypeError(f"add_actor needs a sim.actors.Actor, got {type(actor).__name__}")
    _new_name(world, actor.name, "actor")
    return replace(world, actors=(*world.actors, actor))


def moved(world: World, name: str, xy: tuple[float, float], yaw_deg: float | None = None) -> World:
    """``world`` with the box or cylinder ``name`` centred at ``xy`` (a box also turned to ``yaw_deg``
    when given), or the actor ``name`` standing still at ``xy`` instead of walking.

    Walls do not move (remove one instead); a cylinder or an actor has no yaw, so ``yaw_deg`` is ignored.
    """
    kind = object_kind(world, name)
    if object_names(world).count(name) > 1:
        raise ValueError(f"more than one object is named '{name}': cannot tell which to move")
    point = _check_xy(xy, f"new position of {kind} '{name}'")
    if yaw_deg is not None:
        _check_number(yaw_deg, f"new yaw of {kind} '{name}'")
    if kind == "wall":
        raise ValueError(f"wall '{name}' cannot be moved (boxes, cylinders and actors can); remove it instead")
    if kind == "box":
        return replace(world, boxes=tuple(
            replace(b, centre_xy=point, yaw_rad=b.yaw_rad if yaw_deg is None else math.radians(yaw_deg))
            if b.name == name else b for b in world.boxes))
    if kind == "cylinder":
        return replace(world, cylinders=tuple(replace(c, centre_xy=point) if c.name == name else c
                                              for c in world.cylinders))
    return replace(world, actors=tuple(a.standing_at(point) if a.name == name else a for a in world.actors))


def without(world: World, name: str) -> World:
    """``world`` without the wall, box, cylinder or actor ``name`` (every one of that name)."""
    object_kind(world, name)
    return replace(world, walls=tuple(o for o in world.walls if o.name != name),
                   boxes=tuple(o for o in world.boxes if o.name != name),
                   cylinders=tuple(o for o in world.cylinders if o.name != name),
                   actors=tuple(o for o in world.actors if o.name != name))


def _unknown(world: World, name: str) -> UnknownObjectError:
    names = object_names(world)
    listed = ", ".join(names[:12]) + (f" and {len(names) - 12} more" if len(names) > 12 else "")
    return UnknownObjectError(f"no object named {name!r} in world '{world.name}'"
                              f"{did_you_mean(str(name), names)} (objects: {listed or 'none'})")


def _new_name(world: World, name: Any, what: str) -> str:
    """The name of an object about to be added, checked to be new; returns how messages call it."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"a new {what} needs a non-empty name, got {name!r}")
    for kind, objects in _groups(world):
        if any(o.name == name for o in objects):
            raise ValueError(f"cannot add {what} '{name}': world '{world.name}' already has a {kind} of that name")
    return f"{what} '{name}'"


def _check_number(value: Any, what: str, positive: bool = False, minimum: float | None = None) -> float:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    if ok and positive:
        ok = value > 0
    if ok and minimum is not None:
        ok = value >= minimum
    if not ok:
        rule = " > 0" if positive else f" >= {minimum}" if minimum is not None else ""
        raise ValueError(f"{what} must be a finite number{rule}, got {value!r}")
    return float(value)


def _check_xy(xy: Any, what: str, positive: bool = False) -> tuple[float, float]:
    try:
        x, y = xy
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be 2 numbers (x, y) in the world frame, got {xy!r}") from None
    return _check_number(x, what, positive), _check_number(y, what, positive)


def _check_texture(texture: Any, where: str) -> None:
    if texture not in TEXTURES:
        raise ValueError(f"{where}: texture must be one of {', '.join(TEXTURES)}, got {texture!r}"
                         f"{did_you_mean(str(texture), TEXTURES)}")
