"""replan: keep the path current: every period, at once when it is blocked or the robot strays."""

from __future__ import annotations

import numpy as np
from py_trees.common import Status

from skills import keys
from skills.base import Skill
from skills.params import ALLOW_UNKNOWN, COSTMAP_PARAMS, PLANNER, goal_param
from skills.planning.route import StrayCheck, as_polyline
from skills.planning_step import path_blocked, plan_once
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "replan",
    params=[
        goal_param("goal in the map frame; omitted: the blackboard goal"),
        Param("period_s", "float", unit="s", default=1.5, min=0.1, max=60.0,
              doc="plan again at this period (the mapping period)"),
        Param("margin_m", "float", unit="m", default=0.3, min=0.0, max=10.0,
              doc="keep the current path unless the new one is shorter by this much (no flip-flop)"),
        Param("stray_distance_m", "float", unit="m", default=0.5, min=0.05, max=5.0,
              doc="plan at once when the robot is farther than this from the path"),
        PLANNER,
        *COSTMAP_PARAMS,
        ALLOW_UNKNOWN,
    ],
    doc="Policy around plan: plans every period_s, and at once when the path is blocked in a new grid or "
        "the robot strays from it; RUNNING while it keeps the path current, FAILURE when no path exists.",
    reads=(keys.GOAL, keys.PATH, keys.PATH_ID, keys.MARKED_OBSTACLES),
    writes=(keys.PATH, keys.PATH_ID, keys.REPLAN_REASON),
)


@behaviour_for("replan")
class Replan(Skill):
    """The policy around planning (runs beside follow_carrot).

    Reads: pose, grid, the goal, the current path. Writes: the path and why it planned; publishes
    `plan/path`. Blackboard keys: SPEC.reads / SPEC.writes, enforced.
    Plans when `period_s` has passed, at once when a new grid blocks the current path, when the robot is
    farther than `stray_distance_m` from it, or when the goal changed. A new path replaces the old one
    only if it is shorter by `margin_m` (or the old one is blocked). RUNNING while it keeps the path
    current; FAILURE when no path exists (reason from the planner). Halted: nothing to undo.
    """

    def _stray_check(self, path: np.ndarray) -> StrayCheck:
        """The adopted path's stray check, made once per path (it is asked every tick)."""
        cached = getattr(self, "_route", None)
        if cached is None or cached[0] is not path:
            cached = self._route = (path, StrayCheck(as_polyline(path)))
        return cached[1]

    def initialise(self) -> None:
        self._last_ns = self.ctx.now_ns
        self._last_grid_seq = self.ctx.inputs.grid.seq if self.ctx.inputs.grid is not None else None
        self._goal = self.point("goal")

    def update(self) -> Status:
        ctx = self.ctx
        goal = self.point("goal")
        grid = ctx.inputs.grid
        pose = ctx.inputs.robot_xy_yaw()
        path = ctx.blackboard.get(keys.PATH)
        trigger = None
        if path is None:
            trigger = "initial"
        elif goal != self._goal:
            trigger = "goal_changed"
        elif grid is not None and grid.seq != self._last_grid_seq and path_blocked(ctx, grid, path, self.params, pose):
            trigger = "blocked"
        elif pose is not None and self._stray_check(path).beyond(pose, self.params["stray_distance_m"]):
            trigger = "strayed"
        elif ctx.now_ns - self._last_ns >= self.params["period_s"] * 1e9:
            trigger = "period"
        if grid is not None:
            self._last_grid_seq = grid.seq
        if trigger is None:
            return Status.RUNNING
        self._last_ns = ctx.now_ns
        self._goal = goal
        force = trigger != "period"
        ok, text = plan_once(ctx, goal, self.params, trigger=trigger,
                             keep_unless_shorter_by_m=None if force else self.params["margin_m"])
        ctx.blackboard.set(keys.REPLAN_REASON, trigger)
        self.say(f"{trigger}: {text}")
        return Status.RUNNING if ok else Status.FAILURE
