"""`vary:` expanded into runs: every combination of the seeds, worlds and parameter values given.

A run's id names its scenario and what varied ("office_sweep[world=office-7]"), so a table, a JUnit
file and `--rerun-failed` all point at the same run; the order is the file's, so a suite is repeatable.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

from scenarios.model import DEFAULT_MAX_SIM_S, DEFAULT_RESOLUTION, RunSpec, Scenario, WorldRef


@dataclass(frozen=True)
class RunOptions:
    """What the command line sets for every run (None: the scenario's own, else the default)."""

    resolution: tuple[int, int] | None = None
    pose_source: str | None = None
    max_sim_s: float | None = None
    record_camera_every: int | None = None


def expand(scenario: Scenario, options: RunOptions | None = None) -> list[RunSpec]:
    options = options or RunOptions()
    run = scenario.run
    axes: list[tuple[str, list[tuple[Any, str]]]] = []  # (axis, [(value, label)])
    vary = scenario.vary
    if "seed" in vary:
        seeds = vary["seed"]
        if isinstance(seeds, dict):
            seeds = list(range(int(seeds.get("from", 0)), int(seeds.get("from", 0)) + int(seeds["count"])))
        axes.append(("seed", [(int(s), str(s)) for s in seeds]))
    if "world" in vary:
        worlds = vary["world"]
        if isinstance(worlds, dict):
            first = int(worlds.get("seed", 0))
            refs = [WorldRef(generate=worlds["generate"], seed=first + k) for k in range(int(worlds["count"]))]
        else:
            refs = [_world(w) for w in worlds]
        axes.append(("world", [(ref, ref.label()) for ref in refs]))
    for name, values in vary.get("parameters", {}).items():
        axes.append((f"parameters.{name}", [(v, _label(v)) for v in values]))

    width, height = options.resolution or _resolution(run.get("resolution")) or DEFAULT_RESOLUTION
    specs = []
    for combination in itertools.product(*(values for _, values in axes)) if axes else [()]:
        seed = int(run.get("seed", 0))
        world = scenario.world
        parameters = dict(scenario.parameters)
        variation: dict[str, Any] = {}
        for (axis, _), (value, label) in zip(axes, combination, strict=True):
            variation[axis] = label
            if axis == "seed":
                seed = value
            elif axis == "world":
                world = value
            else:
                parameters[axis.removeprefix("parameters.")] = value
        shown = ",".join(f"{axis.removeprefix('parameters.')}={label}" for axis, label in variation.items())
        run_id = f"{scenario.name}[{shown}]" if shown else scenario.name
        specs.append(RunSpec(
            run_id=run_id, scenario=scenario.name, file=scenario.file, mission_path=scenario.mission_path,
            mission_text=scenario.mission_text, world=world, parameters=parameters,
            goals_from_world=dict(scenario.goals_from_world), seed=seed, resolution=(width, height),
            pose_source=options.pose_source or run.get("pose_source", "slam"),
            max_sim_s=float(options.max_sim_s or run.get("max_sim_s", DEFAULT_MAX_SIM_S)),
            record_camera_every=int(options.record_camera_every if options.record_camera_every is not None
                                    else run.get("record_camera_every", 0)),
            events=scenario.events, expect=dict(scenario.expect), variation=variation))
    return specs


def _world(value: Any) -> WorldRef:
    if isinstance(value, WorldRef):
        return value
    if isinstance(value, dict):
        return WorldRef(generate=value["generate"], seed=int(value.get("seed", 0)))
    return WorldRef(ref=str(value))


def _resolution(text: str | None) -> tuple[int, int] | None:
    if not text:
        return None
    w, h = (int(v) for v in text.split("x"))
    return w, h


def _label(value: Any) -> str:
    if isinstance(value, dict):
        return "{" + ",".join(f"{k}:{_label(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ",".join(_label(v) for v in value) + "]"
    return str(value)
