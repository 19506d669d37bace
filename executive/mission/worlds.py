"""The world a mission names: found the way the simulator finds it, and checked by `sk8o validate`.

`world: lab` (no path separator, no .yaml/.yml suffix) is a shipped world, sim/worlds/lab.yaml; anything
else is a world file, and a relative path is read from the mission file's folder, so a mission and its
world can move together and be run from anywhere. The checks are those of the simulator's own loader
(sim.world.load_world): a regular file, at most sim.world.MAX_WORLD_BYTES, a valid world.
"""

from __future__ import annotations

from pathlib import Path

from executive.mission.errors import MissionError, listing, nearest
from executive.mission.model import Mission
from executive.mission.yamlsource import Pos
from sim.world import WorldError, is_world_name, list_worlds, load_world, resolve_world

__all__ = ["mission_world", "world_errors"]


def mission_world(mission: Mission) -> str | None:
    """The mission's world as load_world should get it (None when the mission names none)."""
    if mission.world is None:
        return None
    return resolve_world(mission.world, Path(mission.file).parent)


def world_errors(ref: str, pos: Pos, base_dir: str | Path) -> list[MissionError]:
    """What is wrong with the world `ref`, written at `pos` in a mission in `base_dir` ([] when it loads).

    Problems with the file as a whole point at the mission's `world:`; problems inside it point into it.
    """
    if is_world_name(ref) and ref not in list_worlds():
        names = list_worlds()
        return [MissionError(pos.file, pos.line, pos.column, f"unknown world '{ref}'", key="world",
                             expected=f"a shipped world ({listing(names)}) or a path to a world file",
                             suggestion=nearest(ref, names))]
    target = resolve_world(ref, base_dir)
    try:
        load_world(target)
    except WorldError as exc:
        return [_from_world_error(exc, ref, target, pos)]
    return []


def _from_world_error(exc: WorldError, ref: str, target: str, pos: Pos) -> MissionError:
    if exc.line <= 0:  # about the file as a whole: say so where the mission names it
        where = f" (path: {target})" if target != ref else ""
        return MissionError(pos.file, pos.line, pos.column, f"world '{ref}': {exc.message}{where}", key="world")
    return MissionError(exc.path, exc.line, exc.column,
                        f"{exc.key}: {exc.message} (the world named at {pos.file}:{pos.line})", key=exc.key)
