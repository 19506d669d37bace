"""What a planner returns: the route, which search found it, or why there is none."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Which pass of the search found the path (thesis: known-free first, then not-obstacle).
PASS_KNOWN_FREE = "known_free"
PASS_NOT_OBSTACLE = "not_obstacle"
# Between the two: not an obstacle and clear of the unseen shadows of obstacles (skills.planning.costmap).
PASS_AVOIDING_SHADOWS = "avoiding_shadows"
# Last: across walls that were only inferred (never seen), when nothing else reaches the goal.
PASS_THROUGH_INFERRED = "through_inferred_walls"


class PlanningError(ValueError):
    """A planning request that cannot be served as asked (bad arrays, bad parameters)."""


def _empty_cells() -> np.ndarray:
    return np.zeros((0, 2), dtype=np.int64)


@dataclass(frozen=True)
class PlanResult:
    """Outcome of one planning request.

    ``cells`` is the full 8-connected cell path (row, col) from start to goal. ``path_xy`` is the
    pruned path in map coordinates (filled by :func:`skills.planning.plan_path`; None for the
    cell-level planners). ``reason`` explains a failure, or notes a snapped start/goal on success.
    """

    ok: bool
    planner: str
    reason: str = ""
    pass_used: str | None = None
    cells: np.ndarray = field(default_factory=_empty_cells)
    length_cells: float = 0.0
    start_rc: tuple[int, int] | None = None
    goal_rc: tuple[int, int] | None = None
    path_xy: np.ndarray | None = None
    length_m: float = 0.0
    start_snapped: bool = False
    goal_snapped: bool = False
