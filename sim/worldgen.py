"""Generated test worlds: offices, warehouses and mazes from a kind and a seed.

``generate_world("office", 7)`` returns the text of a world file (sim/worlds/README.md) that
``sim.world.load_world`` reads. The same kind, seed and options give the same text in any process (one
``numpy.random.default_rng`` drives every draw; nothing depends on ``hash()`` or on set order), so a
failing run can be reproduced from two words and a number.

Goals are picked after the layout, on the rasterised true map, and the emitted text is loaded again and
passed through :func:`check_reachable` before it is returned: every goal lies in the start's connected
region with obstacles grown by the footprint plus a margin, at least ``GOAL_CLEARANCE_M`` from any
obstacle, and the start has room to turn in place. Goals are picked with a wider margin than the check
uses, so no goal is reachable only through the narrow gap. A layout that fails is drawn again from a
seed derived from (seed, attempt), never emitted.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tempfile
import textwrap
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from sim.reachability import (
    GOAL_CLEARANCE_M,
    MARGIN_M,
    START_CLEARANCE_M,
    Reachability,
    check_reachable,
    exact_clearance_m,
    reachability,
)
from sim.robot import RobotParams
from sim.world import MAX_WORLD_BYTES, Box, Cylinder, ShinyPatch, Wall, World, load_world
from sim.worldgen_layout import INTEGER_OPTIONS, MAX_SOLIDS, OPTIONS, PAIRED_DEFAULTS, Layout
from sim.worldgen_maze import maze
from sim.worldgen_office import office
from sim.worldgen_warehouse import warehouse

__all__ = ["KINDS", "OPTIONS", "WorldGenError", "check_reachable", "generate_world", "generated_world",
           "world_name"]

KINDS = ("office", "warehouse", "maze")
LAYOUTS: dict[str, Callable[[np.random.Generator, Mapping[str, float]], Layout]] = {
    "office": office, "warehouse": warehouse, "maze": maze}
DEFAULT_GOALS = 4
MIN_GOALS = 3
MAX_GOALS = 12
MIN_GOAL_DISTANCE_M = 3.0
"""Goals at least this far from the start (as far as the world allows)."""
GOAL_SPACING_M = 1.5
"""Goals at least this far from each other."""
PICK_MARGIN_M = 0.25
"""Margin of the stricter pass goals are picked on: openings under about 0.9 m do not count as routes."""
MAX_ATTEMPTS = 40


class WorldGenError(ValueError):
    """A kind, seed or option that cannot give a world; ``str()`` is one line for a person."""


def world_name(kind: str, seed: int) -> str:
    """The name (and file stem) of a generated world: ``office_7``."""
    return f"{kind}_{seed}"


def generate_world(kind: str, seed: int, **options: float) -> str:
    """World YAML text for ``kind`` (one of KINDS) and ``seed`` (a whole number >= 0).

    ``options``: ``goals`` (how many, 3-12, default 4) and the kind's own (``OPTIONS[kind]``, e.g.
    ``clutter=1.5`` for an office, ``rows=8`` for a maze). WorldGenError for a bad kind, seed or option.
    """
    opts = _checked_options(kind, seed, options)
    count = int(opts.pop("goals", DEFAULT_GOALS))
    for attempt in range(MAX_ATTEMPTS):
        seed_text = f"{seed}" if attempt == 0 else f"[{seed}, {attempt}]"
        rng = np.random.default_rng(seed if attempt == 0 else [seed, attempt])
        layout = LAYOUTS[kind](rng, opts)
        if layout.solids > MAX_SOLIDS:
            continue
        bare = _world_of(layout, world_name(kind, seed), seed, {})
        x, y, _ = bare.start_pose
        if exact_clearance_m(bare, x, y)[0] < START_CLEARANCE_M:
            continue
        goals = _pick_goals(bare, rng, count, layout.goal_candidates)
        if goals is None:
            continue
        text = _emit(layout, kind, seed, opts, goals, seed_text, attempt)
        if len(text.encode()) >= MAX_WORLD_BYTES:
            continue
        if not check_reachable(_load_text(text, world_name(kind, seed))):
            return text
    raise WorldGenError(f"no {kind} layout with {count} reachable goals in {MAX_ATTEMPTS} attempts from seed {seed}"
                        f"{' with these options' if opts else ''}")


def generated_world(kind: str, seed: int, **options: float) -> World:
    """The loaded World of :func:`generate_world` (its ``path`` is ``generated:KIND:SEED``)."""
    return _load_text(generate_world(kind, seed, **options), world_name(kind, seed),
                      path=f"generated:{kind}:{seed}")


def _checked_options(kind: str, seed: int, options: Mapping[str, float]) -> dict[str, float]:
    if kind not in KINDS:
        raise WorldGenError(f"unknown kind {kind!r}, expected one of {', '.join(KINDS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise WorldGenError(f"seed must be a whole number >= 0, got {seed!r}")
    allowed = {"goals": (MIN_GOALS, MAX_GOALS), **OPTIONS[kind]}
    out: dict[str, float] = {}
    for key, value in options.items():
        if key not in allowed:
            raise WorldGenError(f"unknown option {key!r} for a {kind} world, expected one of {', '.join(allowed)}")
        lo, hi = allowed[key]
        integer = key in INTEGER_OPTIONS or key == "goals"
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) or not math.isfinite(value) \
                or (integer and float(value) != int(value)) or not lo <= value <= hi:
            kind_of = "a whole number" if integer else "a number"
            raise WorldGenError(f"option {key} must be {kind_of} in {lo:g}..{hi:g}, got {value!r}")
        out[key] = int(value) if integer else float(value)
    for stem, (lo, hi) in PAIRED_DEFAULTS.items():
        lo, hi = out.get(f"{stem}_min_m", lo), out.get(f"{stem}_max_m", hi)
        if f"{stem}_min_m" in allowed and lo > hi:
            raise WorldGenError(f"option {stem}_min_m ({lo:g}) is above {stem}_max_m ({hi:g})")
    return out


def _world_of(layout: Layout, name: str, seed: int, goals: dict[str, tuple[float, float]]) -> World:
    """The layout as a World directly (for picking goals before any text exists)."""
    x, y, yaw = layout.start
    return World(
        name=name, path=name, size_xy_m=layout.size, ceiling_height_m=layout.ceiling_m, seed=seed,
        start_pose=(x, y, math.radians(yaw)), goals=goals,
        walls=tuple(Wall(w.name, np.array(w.points, dtype=float), w.height_m, w.texture, 0) for w in layout.walls),
        boxes=tuple(Box(b.name, b.centre, b.size, b.height_m, b.z_min_m, math.radians(b.yaw_deg), b.texture, 0)
                    for b in layout.boxes),
        cylinders=tuple(Cylinder(c.name, c.centre, c.radius_m, c.height_m, c.z_min_m, c.texture, 0)
                        for c in layout.cylinders),
        shiny=tuple(ShinyPatch(s.name, s.p0, s.p1, s.z_min_m, s.z_max_m, s.invalid_fraction) for s in layout.shiny))


def _pick_goals(world: World, rng: np.random.Generator, count: int,
                candidates: np.ndarray | None) -> dict[str, tuple[float, float]] | None:
    """Spread-out goals in the start's region of the stricter pass, far from the start; None if too few."""
    strict = reachability(world, margin_m=PICK_MARGIN_M)
    ok = strict.reachable & (strict.clearance_m >= GOAL_CLEARANCE_M + 0.1)
    if candidates is None:
        rows, cols = np.nonzero(ok)
        keep = (rows % 2 == 0) & (cols % 2 == 0)  # every other cell: 10 cm apart is plenty
        px, py = strict.geometry.centre_of(rows[keep], cols[keep])
        pool = np.column_stack([px, py])
    else:
        rows, cols = strict.geometry.cell_of(candidates[:, 0], candidates[:, 1])
        inside = strict.geometry.contains(rows, cols)
        pool = candidates[inside][ok[rows[inside], cols[inside]]]
    if len(pool) < MIN_GOALS:
        return None
    start = np.array(world.start_pose[:2])
    from_start = np.hypot(*(pool - start).T)
    pool = pool[from_start >= min(MIN_GOAL_DISTANCE_M, 0.6 * float(from_start.max()))]
    nearest = np.hypot(*(pool - start).T)
    chosen: list[np.ndarray] = []
    while len(chosen) < count and len(pool):
        best = float(nearest.max())
        if chosen and best < GOAL_SPACING_M:
            break
        top = np.flatnonzero(nearest >= (0.6 if not chosen else 0.75) * best)
        if not chosen:  # goal0 out of straight reach where there is one: the test should need a plan
            hidden = top[_blocked_on_the_way(strict, start, pool[top])]
            top = hidden if len(hidden) else top
        i = int(top[int(rng.integers(len(top)))])
        point = np.round(pool[i], 2)
        if exact_clearance_m(world, float(point[0]), float(point[1]))[0] >= GOAL_CLEARANCE_M + 0.05:
            chosen.append(point)
            nearest = np.minimum(nearest, np.hypot(*(pool - point).T))
        keep = np.ones(len(pool), dtype=bool)
        keep[i] = False
        pool, nearest = pool[keep], nearest[keep]
    if len(chosen) < count:
        return None
    return {f"goal{k}": (float(p[0]), float(p[1])) for k, p in enumerate(chosen)}


def _blocked_on_the_way(reach: Reachability, start: np.ndarray, points: np.ndarray) -> np.ndarray:
    """For each point, whether the straight line from the start crosses a blocked cell."""
    steps = int(np.ceil(float(np.hypot(*(points - start).T).max(initial=0.0)) / reach.geometry.cell_size_m)) + 2
    t = np.linspace(0.0, 1.0, steps)[None, :, None]
    samples = start + t * (points[:, None, :] - start)
    rows, cols = reach.geometry.cell_of(samples[..., 0], samples[..., 1])
    inside = reach.geometry.contains(rows, cols)
    blocked = np.ones(rows.shape, dtype=bool)
    blocked[inside] = reach.blocked[rows[inside], cols[inside]]
    return np.asarray(blocked.any(axis=1))


def _load_text(text: str, name: str, path: str | None = None) -> World:
    """Load world text through the real loader (so what is checked is what a file will give)."""
    with tempfile.TemporaryDirectory(prefix="sk8o-world-") as folder:
        file = Path(folder) / f"{name}.yaml"
        file.write_text(text, encoding="utf-8")
        world = load_world(file)
    return dataclasses.replace(world, path=path or name)


# --- YAML text --------------------------------------------------------------------------------


def _n(v: float) -> str:
    """A number as short as it can be written: 1.2, 0.035, 3 (never -0)."""
    text = f"{float(v):.3f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _pt(p: tuple[float, float]) -> str:
    return f"[{_n(p[0])}, {_n(p[1])}]"


def _emit(layout: Layout, kind: str, seed: int, options: Mapping[str, float], goals: dict[str, tuple[float, float]],
          seed_text: str, attempt: int) -> str:
    name = world_name(kind, seed)
    x, y, yaw = (float(_n(v)) for v in layout.start)  # as the file will give them to World.goals_map()
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    in_map = ", ".join(f"{g} ({c * (gx - x) + s * (gy - y):.2f}, {-s * (gx - x) + c * (gy - y):.2f})"
                       for g, (gx, gy) in goals.items())
    option_text = " ".join(f"--set {k}={v:g}" for k, v in options.items())
    inflation = RobotParams().radius_m + MARGIN_M
    header = [
        f"Generated test world: kind {kind}, seed {seed}. {layout.summary}.",
        f"Made by sim/worldgen.py ('sk8o world generate --kind {kind} --seed {seed}"
        f"{' ' + option_text if option_text else ''}'): numpy default_rng({seed_text}), layout attempt {attempt + 1}. "
        "Regenerate rather than edit: the same kind, seed and options give the same file.",
        f"Checked on the true map: every goal lies in the start's region with obstacles grown by {inflation:.2f} m "
        f"(footprint + {MARGIN_M:.2f} m margin, 5 cm cells) and keeps {GOAL_CLEARANCE_M:.2f} m from any obstacle; "
        f"the start has {START_CLEARANCE_M:.2f} m all round.",
        *layout.notes,
        f"Goals in the map frame (origin at the start, x along its heading): {in_map}.",
    ]
    lines = [line for paragraph in header
             for line in textwrap.wrap(paragraph, 110, initial_indent="# ", subsequent_indent="#   ",
                                       break_on_hyphens=False)]
    lines += [
        f"name: {name}",
        f"description: {json.dumps(f'generated {layout.summary}')}",
        f"size_m: {_pt(layout.size)}",
        f"ceiling_height_m: {_n(layout.ceiling_m)}",
        f"seed: {seed}",
        f"start: {{x: {_n(x)}, y: {_n(y)}, yaw_deg: {_n(yaw)}}}",
        "goals:",
        *(f"  {g}: {_pt(p)}" for g, p in goals.items()),
    ]
    if layout.walls:
        lines.append("walls:")
        lines += [f"  - {{name: {w.name}, points: [{', '.join(_pt(p) for p in w.points)}], "
                  f"height_m: {_n(w.height_m)}, texture: {w.texture}}}" for w in layout.walls]
    if layout.boxes:
        lines.append("boxes:")
        for b in layout.boxes:
            extra = (f", z_min_m: {_n(b.z_min_m)}" if b.z_min_m else "") + (f", yaw_deg: {_n(b.yaw_deg)}" if b.yaw_deg
                                                                             else "")
            lines.append(f"  - {{name: {b.name}, centre: {_pt(b.centre)}, size: {_pt(b.size)}, "
                         f"height_m: {_n(b.height_m)}{extra}, texture: {b.texture}}}")
    if layout.cylinders:
        lines.append("cylinders:")
        for cyl in layout.cylinders:
            extra = f", z_min_m: {_n(cyl.z_min_m)}" if cyl.z_min_m else ""
            lines.append(f"  - {{name: {cyl.name}, centre: {_pt(cyl.centre)}, radius_m: {_n(cyl.radius_m)}, "
                         f"height_m: {_n(cyl.height_m)}{extra}, texture: {cyl.texture}}}")
    if layout.shiny:
        lines.append("shiny:")
        lines += [f"  - {{name: {p.name}, from: {_pt(p.p0)}, to: {_pt(p.p1)}, z_min_m: {_n(p.z_min_m)}, "
                  f"z_max_m: {_n(p.z_max_m)}, invalid_fraction: {_n(p.invalid_fraction)}}}" for p in layout.shiny]
    return "\n".join(lines) + "\n"
