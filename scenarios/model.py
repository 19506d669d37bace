"""A scenario as loaded from its file, and one run of it after `vary:` is expanded.

Both are plain, frozen data: a RunSpec is pickled to a worker process or a Dask worker and must carry
everything the run needs (the mission's text when it was written inline, the world as a reference that
the worker resolves, generated worlds included).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

DEFAULT_RESOLUTION = (640, 480)
DEFAULT_MAX_SIM_S = 300.0


@dataclass(frozen=True)
class WorldRef:
    """A shipped world's name, a world file's absolute path, or a generated world (kind and seed)."""

    ref: str | None = None
    generate: str | None = None
    seed: int = 0

    def label(self) -> str:
        if self.generate:
            return f"{self.generate}-{self.seed}"
        return self.ref or "the mission's"

    def to_plain(self) -> Any:
        return {"generate": self.generate, "seed": self.seed} if self.generate else self.ref


@dataclass(frozen=True)
class Scenario:
    name: str
    file: str
    description: str = ""
    tags: tuple[str, ...] = ()
    mission_path: str | None = None  # absolute; None when the mission is inline
    mission_text: str | None = None  # the inline mission as YAML text
    world: WorldRef | None = None  # None: the mission's world
    parameters: dict[str, Any] = field(default_factory=dict)
    goals_from_world: dict[str, str] = field(default_factory=dict)
    run: dict[str, Any] = field(default_factory=dict)
    events: tuple[dict[str, Any], ...] = ()
    expect: dict[str, Any] = field(default_factory=dict)
    vary: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RunSpec:
    run_id: str
    scenario: str
    file: str
    mission_path: str | None
    mission_text: str | None
    world: WorldRef | None
    parameters: dict[str, Any]
    goals_from_world: dict[str, str]
    seed: int
    resolution: tuple[int, int]
    pose_source: str
    max_sim_s: float
    record_camera_every: int
    events: tuple[dict[str, Any], ...]
    expect: dict[str, Any]
    variation: dict[str, Any]

    def overrides(self, goals_map: dict[str, tuple[float, float]] | None = None) -> tuple[str, ...]:
        """The mission's `--set` texts: the parameters, then the points taken from the world's goals."""
        out = [f"{key}={flow_text(value)}" for key, value in self.parameters.items()]
        for param, goal in self.goals_from_world.items():
            if goals_map is None or goal not in goals_map:
                raise KeyError(goal)
            x, y = goals_map[goal]
            out.append(f"{param}={{x: {x:.4f}, y: {y:.4f}}}")
        return tuple(out)


def flow_text(value: Any) -> str:
    """A value as YAML flow text, which `--set` reads back (JSON is YAML)."""
    return json.dumps(value)
