"""plan: one path from the current pose to the goal on the inflated grid."""

from __future__ import annotations

from py_trees.common import Status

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
)


@behaviour_for("plan")
class Plan(Skill):
    """Plan once, BFS by default (A* optional), known-free cells first, then unknown ones.

    Reads: pose, grid, blackboard `goal` (or the `goal` parameter). Writes: blackboard `path`,
    `path_id`; publishes `plan/path`.
    SUCCESS with a path; FAILURE with the planner's reason (no pose, no grid, unreachable goal...).
    Halted: nothing to undo.
    """

    def update(self) -> Status:
        ok, text = plan_once(self.ctx, self.point("goal"), self.params, trigger="initial")
        self.say(text)
        return Status.SUCCESS if ok else Status.FAILURE
