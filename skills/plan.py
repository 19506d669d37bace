"""plan: one path from the current pose to the goal on the inflated grid."""

from __future__ import annotations

from py_trees.common import Status

from skills import keys
from skills.base import Skill
from skills.params import ALLOW_UNKNOWN, COSTMAP_PARAMS, PLANNER, goal_param
from skills.planning_step import plan_once
from skills.spec import behaviour_for, register_skill

SPEC = register_skill(
    "plan",
    params=[
        goal_param("goal in the map frame; omitted: the blackboard goal (see set_goal)"),
        PLANNER,
        *COSTMAP_PARAMS,
        ALLOW_UNKNOWN,
    ],
    doc="Plan from the current pose to the goal on the inflated grid, write the path to the blackboard and "
        "publish plan/path; FAILURE with the planner's reason.",
    reads=(keys.GOAL, keys.PATH_ID, keys.MARKED_OBSTACLES),
    writes=(keys.PATH, keys.PATH_ID),
)


@behaviour_for("plan")
class Plan(Skill):
    """Plan once, BFS by default (A* optional), known-free cells first, then unknown ones.

    Reads: pose, grid, the goal (parameter, or else the blackboard's). Writes: the path; publishes
    `plan/path`. Blackboard keys: SPEC.reads / SPEC.writes, enforced.
    SUCCESS with a path; FAILURE with the planner's reason (no pose, no grid, unreachable goal...).
    Halted: nothing to undo.
    """

    def update(self) -> Status:
        ok, text = plan_once(self.ctx, self.point("goal"), self.params, trigger="initial")
        self.say(text)
        return Status.SUCCESS if ok else Status.FAILURE
