"""Generated warehouses: a hall with rows of shelving, pillars, pallets and a blocked aisle."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from sim.worldgen_layout import FURNITURE_GAP_M, PAIRED_DEFAULTS, Layout, Placer, inside, pick, sides, span


def warehouse(rng: np.random.Generator, options: Mapping[str, float]) -> Layout:
    """A hall with rows of shelving and aisles between them, pillars, pallets and one blocked aisle."""
    w, h = span(rng, 14.0, 20.0, 0.1), span(rng, 12.0, 18.0, 0.1)
    ceiling = span(rng, 4.5, 6.0, 0.1)
    layout = Layout("warehouse", (w, h), ceiling, flip=(bool(rng.random() < 0.5), bool(rng.random() < 0.5)))
    aisle_lo = float(options.get("aisle_min_m", PAIRED_DEFAULTS["aisle"][0]))
    aisle_hi = float(options.get("aisle_max_m", PAIRED_DEFAULTS["aisle"][1]))
    layout.wall("outer", [(0, 0), (w, 0), (w, h), (0, h), (0, 0)], ceiling, "concrete")
    placer = Placer()
    west, east = span(rng, 3.0, 4.0), span(rng, 2.2, 3.2)  # open aisles at both ends of the rows
    x0, x1 = west, w - east
    segments = [(x0, x1)]
    if x1 - x0 > 9.0:  # a cross aisle splits long rows in two
        cross = span(rng, 2.0, 3.0)
        xm = x0 + span(rng, 0.35, 0.65) * (x1 - x0 - cross)
        segments = [(x0, xm), (xm + cross, x1)]

    # The start: in the west aisle, looking down the hall.
    sx, sy = span(rng, 1.2, west - 1.2), span(rng, 1.5, h - 1.5)
    layout.start = (sx, sy, round(float(rng.uniform(-35.0, 35.0)) % 360.0, 1))
    placer.keep_clear((sx - 1.0, sy - 1.0, sx + 1.0, sy + 1.0))

    rows: list[tuple[float, float]] = []  # (y0, y1) of each row of shelving
    aisles: list[float] = []
    y = span(rng, 1.5, 2.5)
    while True:
        depth = span(rng, 0.9, 1.2)
        if y + depth > h - 1.5:
            break
        rows.append((y, y + depth))
        aisle = span(rng, aisle_lo, aisle_hi)
        aisles.append(aisle)
        y += depth + aisle
    aisles = aisles[:-1]
    for k, (ry0, ry1) in enumerate(rows):
        height = span(rng, 2.0, 3.2)
        tex = pick(rng, ("metal", "wood", "cabinet"))
        for j, (sx0, sx1) in enumerate(segments):
            layout.box(f"rack{k + 1}{'ab'[j]}", ((sx0 + sx1) / 2, (ry0 + ry1) / 2), (sx1 - sx0, ry1 - ry0), height, tex)
            placer.take((sx0, ry0, sx1, ry1))

    notes = [f"{len(rows)} rows of shelving in {len(segments)} block{'s' if len(segments) > 1 else ''}, aisles "
             f"{min(aisles, default=0):.2f}-{max(aisles, default=0):.2f} m wide; open aisles at both ends of the rows."]
    if aisles:
        k = int(rng.integers(len(aisles)))
        j = int(rng.integers(len(segments)))
        sx0, sx1 = segments[j]
        bx = sx0 + span(rng, 0.35, 0.65) * (sx1 - sx0)
        ay0, ay1 = rows[k][1], rows[k + 1][0]
        layout.box("blocking_stack", (bx, (ay0 + ay1) / 2), (1.1, ay1 - ay0 + 0.1), span(rng, 1.2, 1.8), "poster")
        notes.append(f"Dead end: the aisle between rack{k + 1}{'ab'[j]} and rack{k + 2}{'ab'[j]} is blocked by a "
                     f"stack of pallets at {layout.at(bx, (ay0 + ay1) / 2)}.")

    # Pillars down the middle of the open aisles, where they leave a furniture gap on both sides.
    radius = span(rng, 0.2, 0.3)
    pillar_x = [west - FURNITURE_GAP_M - radius - 0.05, w - east / 2]
    if len(segments) > 1:
        pillar_x.append((segments[0][1] + segments[1][0]) / 2)
    spacing = span(rng, 4.0, 6.0)
    n = 0
    for px in pillar_x:
        for py in np.arange(spacing / 2 + (h % spacing) / 2, h - 1.0, spacing):
            zone = (px - radius, float(py) - radius, px + radius, float(py) + radius)
            if inside(zone, (0.0, 0.0, w, h), FURNITURE_GAP_M) and placer.fits(zone):
                n += 1
                layout.cylinder(f"pillar{n}", (px, float(py)), radius, ceiling, "concrete")
                placer.take(zone)

    # Pallets against the walls of the open aisles, empty or loaded.
    placed = 0
    for _ in range(int(options.get("pallets", int(rng.integers(4, 9))))):
        for _ in range(40):
            side = sides((0.0, 0.0, w, h))[int(rng.integers(4))]
            along, across = (1.2, 0.8) if rng.random() < 0.5 else (0.8, 1.2)
            if side.length < along + 0.4:
                continue
            t = span(rng, 0.2, side.length - along - 0.2)
            zone = side.rect(t, t + along, 0.05, 0.05 + across)
            if not placer.fits(zone, 1.2):
                continue
            placer.take(zone)
            loaded = rng.random() < 0.6
            placed += 1
            height = span(rng, 0.6, 1.4) if loaded else 0.15
            layout.box(f"pallet{placed}", side.point(t + along / 2, 0.05 + across / 2), (along, across), height,
                       pick(rng, ("poster", "wood")) if loaded else "wood", yaw_deg=side.yaw_deg)
            break
    notes.append(f"{n} pillars (r {radius:.2f} m) in the open aisles, {placed} pallets along the walls.")
    layout.notes = notes
    layout.summary = f"{w:.1f} x {h:.1f} m warehouse, {len(rows)} rows of shelving"
    layout.mirror()
    return layout
