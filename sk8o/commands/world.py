"""`sk8o world generate|check`: generated test worlds, and the reachability check of any world file."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from sk8o.busargs import non_negative_int, positive_int

# Spelled out here so that `sk8o --help` does not import scipy; tests keep them equal to sim.worldgen.KINDS.
KIND_NAMES = ("office", "warehouse", "maze")
CHECK_RULE = ("on the true map: the world's occupancy in the mapping's height band at 5 cm, obstacles grown by "
              "the 0.16 m footprint plus a 0.15 m margin, 4-connected; each goal keeps 0.45 m from any obstacle and "
              "the start has 0.6 m all round to turn in place")
GUARANTEE = ("Every goal (goal0, goal1, ...; 4 by default, at least 3 m from the start where the world allows and "
             "1.5 m apart) is reachable from the start " + CHECK_RULE + ". Goals are picked with a 0.25 m margin, so "
             "none is reachable only through the narrow gap, and goal0 is out of straight reach of the start where "
             "the layout allows (the drive needs a plan).")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("world", help="generate test worlds (office, warehouse, maze) and check world files",
                       description="Generated test worlds for 'sk8o sim --world FILE', and the reachability check "
                       "every generated world passes. " + GUARANTEE)
    p.set_defaults(func=lambda args: _fail("expected a subcommand, generate or check (see 'sk8o world --help')"))
    wsub = p.add_subparsers(dest="world_command", metavar="SUBCOMMAND")

    g = wsub.add_parser(
        "generate", help="write generated world files",
        description="Write a world file for a kind and a seed; the same kind, seed and options always give the "
        "same file. office: an 8-14 x 6-10 m floor split into 2-3 rooms by walls with 1.0-1.2 m doorways, desks "
        "(tops at 0.7 m on 2-3 cm legs: the thin-obstacle case), chairs on thin legs, cabinets, bins, a whiteboard "
        "whose depth is unreliable, a 0.70-0.82 m gap behind a free-standing shelf and a dead-end alcove. "
        "warehouse: a 14-20 x 12-18 m hall with rows of shelving, 1.1-2.0 m aisles, open aisles at the row ends, "
        "pillars, pallets and one aisle blocked half-way (a dead end). maze: a grid of 1.4-2.0 m cells from a "
        "randomised depth-first search (dead ends by construction). " + GUARANTEE + " The file's comments say how "
        "it was made and give the goals in the map frame, for 'sk8o sim ... --set goal.x=X --set goal.y=Y'. "
        "Exit status 2, with one line, on misuse (unknown kind or option, a file that exists without --force, "
        "a path that cannot be written).")
    g.add_argument("--kind", required=True, metavar="KIND", help=f"one of {', '.join(KIND_NAMES)}")
    g.add_argument("--seed", type=non_negative_int, default=0, metavar="N",
                   help="seed, a whole number >= 0 (default 0)")
    g.add_argument("-o", "--output", required=True, metavar="PATH",
                   help="world file to write (.yaml); with --count, or when PATH is a folder, the folder to write "
                   "KIND_SEED.yaml files into (created if missing)")
    g.add_argument("--count", type=positive_int, default=1, metavar="K", help="write K worlds, seeds N .. N+K-1")
    g.add_argument("--picture", default=None, metavar="PNG",
                   help="also draw each world from above (true occupancy, the grown obstacles, what the start "
                   "reaches, the start as an arrow, goals as labelled dots); with several worlds a folder for "
                   "KIND_SEED.png files")
    g.add_argument("--set", dest="options", action="append", default=[], metavar="NAME=VALUE",
                   help="a generator option (repeatable): goals=3..12 (default 4); office: rooms=2|3 (default "
                   "drawn), clutter=0..2 (furniture density, default 1), doorway_min_m, doorway_max_m (0.9..1.6, "
                   "default 1.0, 1.2); warehouse: aisle_min_m, aisle_max_m (1.0..3.0, default 1.1, 2.0), "
                   "pallets=0..12; maze: rows, cols (2..10, default 4-6, 5-7), cell_m (1.4..3.0), loops "
                   "(walls knocked through, default 0)")
    g.add_argument("--force", action="store_true", help="overwrite files that exist")
    g.set_defaults(func=run_generate)

    c = wsub.add_parser(
        "check", help="check that a world's goals are reachable (exit 1 if not)",
        description="Check world files (or shipped world names) the way generated worlds are checked. "
        "Every goal must be reachable from the start " + CHECK_RULE + ". Prints each problem; exit status 0 "
        "when every world passes, 1 when one has a problem, 2 when a world cannot be read.")
    c.add_argument("files", nargs="+", metavar="FILE", help="world YAML files or shipped world names")
    c.add_argument("--picture", default=None, metavar="DIR", help="also draw each world into DIR/NAME.png")
    c.set_defaults(func=run_check)


def _fail(message: str) -> int:
    print(f"sk8o world: {message}", file=sys.stderr)
    return 2


def _parse_options(items: list[str]) -> dict[str, float]:
    """NAME=VALUE strings as numbers (the generator checks names and ranges)."""
    options: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not sep or not name or not math.isfinite(value):
            raise ValueError(f"--set expects NAME=NUMBER, e.g. clutter=1.5, got {item!r}")
        options[name.strip()] = int(value) if value.is_integer() else value
    return options


def _targets(args: argparse.Namespace) -> tuple[list[tuple[int, Path]], list[Path | None]]:
    """(seed, world file) for each world, and its picture file (or None); ValueError for misuse."""
    out = Path(args.output)
    seeds = range(args.seed, args.seed + args.count)
    folder = args.count > 1 or out.is_dir() or args.output.endswith(("/", "\\"))
    if folder:
        if out.exists() and not out.is_dir():
            raise ValueError(f"{out} is a file; with --count, -o is a folder")
        files = [out / f"{args.kind}_{seed}.yaml" for seed in seeds]
    else:
        if out.suffix not in (".yaml", ".yml"):
            raise ValueError(f"-o {out}: expected a .yaml file name (or a folder with --count)")
        files = [out]
    pictures: list[Path | None] = [None] * len(files)
    if args.picture:
        pic = Path(args.picture)
        if len(files) > 1 or pic.is_dir():
            if pic.exists() and not pic.is_dir():
                raise ValueError(f"--picture {pic} is a file; with several worlds it is a folder")
            pictures = [pic / f.with_suffix(".png").name for f in files]
        elif pic.suffix.lower() != ".png":
            raise ValueError(f"--picture {pic}: expected a .png file name")
        else:
            pictures = [pic]
    if not args.force:
        existing = [p for p in [*files, *pictures] if p is not None and p.exists()]
        if existing:
            more = f" (and {len(existing) - 1} more)" if len(existing) > 1 else ""
            raise ValueError(f"{existing[0]} exists{more}; use --force to overwrite")
    return list(zip(seeds, files, strict=True)), pictures


def run_generate(args: argparse.Namespace) -> int:
    from sim.world import WorldError, load_world
    from sim.world_picture import write_world_picture
    from sim.worldgen import KINDS, WorldGenError, generate_world

    if args.kind not in KINDS:
        return _fail(f"unknown kind {args.kind!r}, expected one of {', '.join(KINDS)}")
    try:
        options = _parse_options(args.options)
        targets, pictures = _targets(args)
        first = generate_world(args.kind, args.seed, **options)  # bad options end here, before any file exists
    except (ValueError, WorldGenError) as exc:
        return _fail(str(exc))
    for (seed, path), picture in zip(targets, pictures, strict=True):
        try:
            text = first if seed == args.seed else generate_world(args.kind, seed, **options)
            for target in (path, picture):
                if target is not None and target.parent != Path(""):
                    target.parent.mkdir(parents=True, exist_ok=True)
            with open(path, "w" if args.force else "x", encoding="utf-8") as f:
                f.write(text)
            world = load_world(path)
        except FileExistsError:
            return _fail(f"{path} exists; use --force to overwrite")
        except OSError as exc:
            return _fail(f"cannot write {exc.filename or path}: {exc.strerror or exc}")
        except (WorldGenError, WorldError) as exc:
            return _fail(str(exc))
        x, y = world.goals_map()["goal0"]
        print(f"wrote {path}: {world.description.removeprefix('generated ')}; {len(world.goals)} goals, "
              f"goal0 at map ({x:.2f}, {y:.2f})", flush=True)
        if picture is not None:
            try:
                write_world_picture(world, picture)
            except OSError as exc:
                return _fail(f"cannot write {picture}: {exc.strerror or exc}")
            print(f"wrote picture {picture}", flush=True)
    return 0


def run_check(args: argparse.Namespace) -> int:
    from sim.reachability import check_reachable
    from sim.world import WorldError, load_world
    from sim.world_picture import write_world_picture

    worlds = []
    for ref in args.files:  # every input first: a typo in the third file must not cost two checks
        try:
            worlds.append((ref, load_world(ref)))
        except WorldError as exc:
            return _fail(str(exc))
    failed = 0
    for ref, world in worlds:
        problems = check_reachable(world)
        for problem in problems:
            print(f"{ref}: {problem}")
        if problems:
            failed += 1
        else:
            n = len(world.goals)
            print(f"{ref}: ok, {n} goal{'s' if n != 1 else ''} reachable" if n else f"{ref}: ok (no goals)")
        if args.picture:
            picture = Path(args.picture) / f"{Path(ref).stem}.png"
            try:
                picture.parent.mkdir(parents=True, exist_ok=True)
                write_world_picture(world, picture)
            except OSError as exc:
                return _fail(f"cannot write {picture}: {exc.strerror or exc}")
            print(f"wrote picture {picture}")
    if len(worlds) > 1:
        print(f"{len(worlds) - failed} of {len(worlds)} worlds passed")
    return 1 if failed else 0
