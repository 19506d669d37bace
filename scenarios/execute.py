"""One run of a scenario, start to verdict: resolve its world and mission, simulate, draw, judge.

`execute_run` is what a worker process or a Dask worker calls; it never raises for a bad run (a world
that does not load, a mission that a varied value breaks, an event that cannot happen): those are ERROR
results with the reason, so one bad run cannot take a suite down.
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass
from pathlib import Path

from bus import BusConfig
from executive.mission import MissionErrors
from scenarios.events import EventEngine, EventError
from scenarios.expect import judge
from scenarios.model import RunSpec, WorldRef
from scenarios.results import ERROR, FAILED, PASSED, RunResult
from sim.scenario import ScenarioConfig, run_scenario
from sim.world import WorldError, load_world

ISOLATED = BusConfig(multicast_scouting=False, gossip_scouting=False)
"""A run talks to nobody: runs side by side in one machine must not hear each other."""


def slug(run_id: str) -> str:
    """A file name for a run id: "office_sweep[world=office-7]" -> "office_sweep-world=office-7"."""
    return re.sub(r"[^A-Za-z0-9_.=+-]+", "-", run_id).strip("-")


def resolve_world(world: WorldRef | None, out_dir: Path) -> str | None:
    """The world argument for the runner: a name, a path, or a generated world written into out_dir."""
    if world is None:
        return None
    if world.generate is None:
        return world.ref
    from sim.worldgen import generate_world

    path = out_dir / "worlds" / f"{world.generate}-{world.seed}.yaml"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(generate_world(world.generate, world.seed), encoding="utf-8")
        tmp.replace(path)  # atomic: two workers making the same world never see half a file
    return str(path)


@dataclass(frozen=True)
class RunInputs:
    """What a run gives the stack: the mission file, its `--set` overrides and the world (None: the
    mission's). Also what the process topology and the benchmarks take from a scenario."""

    mission: str
    overrides: tuple[str, ...]
    world: str | None


def run_inputs(spec: RunSpec, out_dir: Path) -> RunInputs:
    """Resolve a run's mission (an inline one is written into out_dir), world and overrides."""
    out_dir.mkdir(parents=True, exist_ok=True)
    world = resolve_world(spec.world, out_dir)
    mission = spec.mission_path
    if mission is None:
        mission_file = out_dir / f"{slug(spec.run_id)}.mission.yaml"
        mission_file.write_text(spec.mission_text or "", encoding="utf-8")
        mission = str(mission_file)
    goals = None
    if spec.goals_from_world:
        if world is None:
            raise ValueError("goals_from_world needs the scenario to name a world")
        goals = load_world(world).goals_map()
    try:
        overrides = spec.overrides(goals)
    except KeyError as exc:
        raise ValueError(f"the world has no goal {exc}; it has {', '.join(sorted(goals or {})) or 'none'}") from None
    return RunInputs(mission, overrides, world)


def execute_run(spec: RunSpec, out_dir: Path, picture: bool = True) -> RunResult:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = RunResult(run_id=spec.run_id, scenario=spec.scenario, file=spec.file, variation=dict(spec.variation),
                       worker=f"pid {os.getpid()}")
    wall0 = time.perf_counter()
    record = out_dir / f"{slug(spec.run_id)}.mcap"
    record.unlink(missing_ok=True)
    engine = EventEngine(spec.events)
    try:
        inputs = run_inputs(spec, out_dir)
        cfg = ScenarioConfig(inputs.mission, overrides=inputs.overrides, world=inputs.world, seed=spec.seed,
                             width=spec.resolution[0], height=spec.resolution[1], pose_source=spec.pose_source,
                             record=str(record), record_camera_every=spec.record_camera_every,
                             max_sim_s=spec.max_sim_s, bus=ISOLATED, publish=False, step_hooks=(engine,))
        summary, _ = run_scenario(cfg)
    except (MissionErrors, WorldError, EventError, ValueError, OSError) as exc:
        result.outcome = ERROR
        result.failures = [f"the run could not be carried out: {_one_line(exc)}"]
        result.wall_s = time.perf_counter() - wall0
        result.recording = str(record) if record.exists() else None
        return result
    result.summary = summary.to_dict()
    result.summary["events"] = [f"t={e.t_s:.2f} s {e.name} ({e.action})" for e in engine.fired]
    result.recording = str(record)
    if picture:
        result.picture = _picture(record)
    result.failures = judge(spec.expect, result.summary, record)
    result.outcome = PASSED if not result.failures else FAILED
    result.wall_s = time.perf_counter() - wall0
    return result


def _picture(record: Path) -> str | None:
    from debug.plot import plot_recording

    out = record.with_suffix(".png")
    try:
        plot_recording(record, out)
    except Exception:  # noqa: BLE001 - a picture that cannot be drawn must not hide the verdict
        return None
    return str(out)


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if len(text) == 1 else f"{text[0]} (and {len(text) - 1} more lines)" if text else type(exc).__name__
