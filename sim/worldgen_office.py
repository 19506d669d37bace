"""Generated offices: rooms joined by doorways, furnished, with a narrow gap and a dead end."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from sim.worldgen_layout import (
    MAX_SOLIDS,
    PAIRED_DEFAULTS,
    Layout,
    Placer,
    Rect,
    ShinySpec,
    Side,
    inside,
    pick,
    rotated,
    sides,
    span,
)


@dataclass
class _Office:
    """State while one office is laid out."""

    layout: Layout
    rng: np.random.Generator
    placer: Placer
    rooms: list[Rect]
    counts: dict[str, int] = field(default_factory=dict)

    def name(self, stem: str) -> str:
        self.counts[stem] = self.counts.get(stem, 0) + 1
        return f"{stem}{self.counts[stem]}"

    def room_side(self) -> tuple[Rect, Side]:
        room = self.rooms[int(self.rng.integers(len(self.rooms)))]
        return room, sides(room)[int(self.rng.integers(4))]


def office(rng: np.random.Generator, options: Mapping[str, float]) -> Layout:
    """Two or three rooms joined by doorways, desks on thin legs, chairs, cabinets, bins, a narrow gap
    behind a free-standing shelf and a dead-end alcove."""
    w, h = span(rng, 8.0, 14.0, 0.1), span(rng, 6.0, 10.0, 0.1)
    ceiling = span(rng, 2.6, 3.0, 0.1)
    layout = Layout("office", (w, h), ceiling, flip=(bool(rng.random() < 0.5), bool(rng.random() < 0.5)))
    rooms_wanted = int(options.get("rooms", 2 + int(rng.integers(2))))
    door_lo = float(options.get("doorway_min_m", PAIRED_DEFAULTS["doorway"][0]))
    door_hi = float(options.get("doorway_max_m", PAIRED_DEFAULTS["doorway"][1]))
    clutter = float(options.get("clutter", 1.0))
    placer = Placer()
    layout.wall("outer", [(0, 0), (w, 0), (w, h), (0, h), (0, 0)], ceiling, pick(rng, ("paint", "concrete")))

    # Wall A splits west from east; wall B (three rooms) splits the east part north from south.
    a = round(span(rng, 0.4, 0.55) * w, 2)
    b = round(span(rng, 0.42, 0.58) * h, 2)
    inner = pick(rng, ("paint", "poster", "concrete"))
    door_a = span(rng, door_lo, door_hi)
    if rooms_wanted >= 3:
        low = (0.6 + door_a / 2, b - 0.5 - door_a / 2)
        high = (b + 0.5 + door_a / 2, h - 0.6 - door_a / 2)
        ya = span(rng, *(low if rng.random() < 0.5 else high))
    else:
        ya = span(rng, 0.9 + door_a / 2, h - 0.9 - door_a / 2)
    layout.wall("inner_a1", [(a, 0), (a, ya - door_a / 2)], ceiling, inner)
    layout.wall("inner_a2", [(a, ya + door_a / 2), (a, h)], ceiling, inner)
    placer.keep_clear((a - 1.3, ya - door_a / 2 - 0.3, a + 1.3, ya + door_a / 2 + 0.3))
    doors = [door_a]
    rooms: list[Rect] = [(0.0, 0.0, a, h)]
    if rooms_wanted >= 3:
        door_b = span(rng, door_lo, door_hi)
        xb = span(rng, a + 0.6 + door_b / 2, w - 0.6 - door_b / 2)
        layout.wall("inner_b1", [(a, b), (xb - door_b / 2, b)], ceiling, inner)
        layout.wall("inner_b2", [(xb + door_b / 2, b), (w, b)], ceiling, inner)
        placer.keep_clear((xb - door_b / 2 - 0.3, b - 1.3, xb + door_b / 2 + 0.3, b + 1.3))
        doors.append(door_b)
        rooms += [(a, 0.0, w, b), (a, b, w, h)]
    else:
        rooms.append((a, 0.0, w, h))
    state = _Office(layout, rng, placer, rooms)

    # The start: in the west room, facing roughly into it.
    west = rooms[0]
    for _ in range(200):
        sx, sy = span(rng, west[0] + 1.0, west[2] - 1.0), span(rng, west[1] + 1.0, west[3] - 1.0)
        if placer.fits((sx - 1.0, sy - 1.0, sx + 1.0, sy + 1.0), 0.0):
            break
    cx, cy = (west[0] + west[2]) / 2, (west[1] + west[3]) / 2
    yaw = math.degrees(math.atan2(cy - sy, cx - sx)) if math.hypot(cx - sx, cy - sy) > 0.5 else 0.0
    layout.start = (sx, sy, round((yaw + rng.uniform(-40.0, 40.0)) % 360.0, 1))
    placer.keep_clear((sx - 1.0, sy - 1.0, sx + 1.0, sy + 1.0))

    alcove = _office_alcove(state)
    gap = _office_narrow_gap(state)
    _office_whiteboard(state)
    desks = max(1, round(clutter * w * h / 14.0))
    placed_desks = sum(_office_desk(state, island=rng.random() < 0.35) for _ in range(desks))
    for _ in range(max(1, round(clutter * 4))):
        _office_cabinet(state)
    for _ in range(max(1, round(clutter * 3))):
        _office_bin(state)

    layout.mirror()
    doors_text = ", ".join(f"{d:.2f}" for d in doors)
    layout.summary = (f"{w:.1f} x {h:.1f} m office, {len(rooms)} rooms, doorways {doors_text} m, "
                      f"{placed_desks} desks")
    layout.notes = [f"{len(rooms)} rooms joined by doorways of {doors_text} m; {placed_desks} desks (tops at about "
                    "0.7 m on 2-3 cm legs), chairs on thin legs, cabinets and bins along the walls."]
    if gap:
        layout.notes.append(gap)
    if alcove:
        layout.notes.append(alcove)
    return layout


def _office_alcove(state: _Office) -> str:
    """A dead end: two partitions out from a wall, 1.2-1.5 m apart and 1.4-2.0 m deep."""
    rng, layout = state.rng, state.layout
    for _ in range(60):
        room, side = state.room_side()
        width, depth = span(rng, 1.2, 1.5), span(rng, 1.4, 2.0)
        if side.length < width + 1.0 or side.depth < depth + 2.2:
            continue
        t = span(rng, 0.4, side.length - width - 0.4)
        zone = side.rect(t - 0.1, t + width + 0.1, 0.0, depth + 1.2)
        if not state.placer.fits(zone, 0.3):
            continue
        height = span(rng, 1.4, 2.0)
        tex = pick(rng, ("fabric", "paint", "wood"))
        layout.wall("alcove_l", [side.point(t, 0.0), side.point(t, depth)], height, tex)
        layout.wall("alcove_r", [side.point(t + width, 0.0), side.point(t + width, depth)], height, tex)
        state.placer.keep_clear(zone)
        return (f"Dead end: an alcove {width:.2f} m wide and {depth:.2f} m deep, centred near "
                f"{layout.at(*side.point(t + width / 2, depth / 2))}.")
    return ""


def _office_narrow_gap(state: _Office) -> str:
    """A free-standing shelf out from a wall leaving a 0.70-0.82 m slot: a shortcut too tight to plan
    through with margins, the long way round the far end stays open."""
    rng, layout = state.rng, state.layout
    for _ in range(60):
        room, side = state.room_side()
        gap, length, thick = span(rng, 0.70, 0.82), span(rng, 1.6, 2.4), span(rng, 0.35, 0.45)
        if side.depth < gap + length + 1.6 or side.length < thick + 2.0:
            continue
        t = span(rng, 0.8, side.length - thick - 0.8)
        body = side.rect(t, t + thick, gap, gap + length)
        slot = side.rect(t - 0.6, t + thick + 0.6, 0.0, gap)
        if not (state.placer.fits(body) and state.placer.fits(slot, 0.3)):
            continue
        centre = side.point(t + thick / 2, gap + length / 2)
        layout.box("shelf_gap", centre, (length, thick), span(rng, 1.5, 2.0), pick(rng, ("wood", "cabinet")),
                   yaw_deg=side.yaw_deg + 90.0)
        state.placer.take(body)
        state.placer.keep_clear(slot)
        return (f"Narrow gap: {gap:.2f} m between the shelf 'shelf_gap' and the wall, at "
                f"{layout.at(*side.point(t + thick / 2, gap / 2))}.")
    return ""


def _office_whiteboard(state: _Office) -> None:
    """A shiny patch on a wall (the thesis' whiteboard returned stray depth)."""
    rng = state.rng
    for _ in range(30):
        room, side = state.room_side()
        width = span(rng, 1.2, 2.0)
        if side.length < width + 0.6:
            continue
        t = span(rng, 0.3, side.length - width - 0.3)
        if not state.placer.fits(side.rect(t, t + width, 0.0, 0.05), 0.0):
            continue
        state.layout.shiny.append(ShinySpec("whiteboard", side.point(t, 0.0), side.point(t + width, 0.0),
                                            0.9, 2.0, round(float(rng.uniform(0.4, 0.7)), 2)))
        return


def _office_desk(state: _Office, island: bool) -> bool:
    """A desk (top at ~0.7 m on four 2-3 cm legs), against a wall or free-standing, often with a chair."""
    rng, layout = state.rng, state.layout
    if layout.solids + 11 > MAX_SOLIDS:
        return False
    for _ in range(40):
        room, side = state.room_side()
        length, depth = span(rng, 1.2, 1.6), span(rng, 0.6, 0.8)
        chair = rng.random() < 0.75
        reach = 0.75 if chair else 0.0  # room the chair takes in front of the desk
        if island:
            if side.depth < 2.0 + depth + reach + 0.1 or side.length < length + 2.0:
                continue
            t = span(rng, 1.0, side.length - length - 1.0)
            s = span(rng, 1.0, side.depth - depth - reach - 1.0)
        else:
            if side.length < length + 0.2:
                continue
            t, s = span(rng, 0.1, side.length - length - 0.1), 0.03
        zone = side.rect(t, t + length, s, s + depth + reach)
        if not (inside(zone, room) and state.placer.fits(zone)):
            continue
        state.placer.take(zone)
        centre = side.point(t + length / 2, s + depth / 2)
        name = state.name("desk")
        top_z = span(rng, 0.70, 0.72)
        layout.box(name, centre, (length, depth), 0.035, pick(rng, ("wood", "cabinet")), z_min_m=top_z,
                   yaw_deg=side.yaw_deg)
        leg_r = span(rng, 0.02, 0.03, 0.005)
        inset = 0.05 + leg_r
        for k, (du, dv) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
            leg = rotated(centre, side.yaw_deg, du * (length / 2 - inset), dv * (depth / 2 - inset))
            layout.cylinder(f"{name}_leg{k + 1}", leg, leg_r, top_z, "metal")
        if chair:
            chair_centre = side.point(t + length / 2 + span(rng, -length / 4, length / 4), s + depth + 0.37)
            # The chair faces the desk (-n), turned a little.
            facing = math.degrees(math.atan2(-side.n[1], -side.n[0])) + float(rng.uniform(-25.0, 25.0))
            _chair(state, chair_centre, facing)
        return True
    return False


def _chair(state: _Office, centre: tuple[float, float], facing_deg: float) -> None:
    """Seat and back on four thin legs; ``facing_deg`` is where a sitter would look."""
    layout, rng = state.layout, state.rng
    name = state.name("chair")
    seat, seat_z = 0.44, span(rng, 0.42, 0.46)
    tex = pick(rng, ("fabric", "fabric", "wood"))
    layout.box(f"{name}_seat", centre, (seat, seat), 0.05, tex, z_min_m=seat_z, yaw_deg=facing_deg)
    back = rotated(centre, facing_deg, -(seat / 2 - 0.02), 0.0)
    layout.box(f"{name}_back", back, (0.04, seat), 0.4, tex, z_min_m=seat_z + 0.05, yaw_deg=facing_deg)
    leg_r = span(rng, 0.012, 0.018, 0.001)
    for k, (du, dv) in enumerate(((-1, -1), (1, -1), (1, 1), (-1, 1))):
        leg = rotated(centre, facing_deg, du * (seat / 2 - 0.04), dv * (seat / 2 - 0.04))
        layout.cylinder(f"{name}_leg{k + 1}", leg, leg_r, seat_z, "metal")


def _office_cabinet(state: _Office) -> None:
    """A cabinet or shelf with its back to a wall."""
    rng, layout = state.rng, state.layout
    if layout.solids + 1 > MAX_SOLIDS:
        return
    for _ in range(40):
        room, side = state.room_side()
        width, depth = span(rng, 0.8, 1.6), span(rng, 0.4, 0.6)
        if side.length < width + 0.2:
            continue
        t = span(rng, 0.05, side.length - width - 0.05)
        zone = side.rect(t, t + width, 0.02, 0.02 + depth)
        if not (inside(zone, room) and state.placer.fits(zone)):
            continue
        state.placer.take(zone)
        layout.box(state.name("cabinet"), side.point(t + width / 2, 0.02 + depth / 2), (width, depth),
                   span(rng, 1.0, 2.0), pick(rng, ("cabinet", "wood", "metal")), yaw_deg=side.yaw_deg)
        return


def _office_bin(state: _Office) -> None:
    """A waste bin by a wall."""
    rng, layout = state.rng, state.layout
    if layout.solids + 1 > MAX_SOLIDS:
        return
    for _ in range(40):
        room, side = state.room_side()
        r = span(rng, 0.14, 0.2)
        if side.length < 2 * r + 0.4:
            continue
        t = span(rng, 0.1 + r, side.length - r - 0.1)
        s = r + 0.05
        zone = side.rect(t - r, t + r, s - r, s + r)
        if not (inside(zone, room) and state.placer.fits(zone)):
            continue
        state.placer.take(zone)
        layout.cylinder(state.name("bin"), side.point(t, s), r, span(rng, 0.4, 0.6),
                        pick(rng, ("metal", "concrete", "fabric")))
        return
