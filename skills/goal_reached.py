"""goal_reached: is the robot within tolerance of the goal?"""

from __future__ import annotations

import math

from py_trees.common import Status

from skills import keys
from skills.base import Skill
from skills.params import TOLERANCE, goal_param
from skills.spec import behaviour_for, register_skill

SPEC = register_skill(
    "goal_reached",
    category="condition",
    params=[goal_param("goal in the map frame; omitted: the blackboard goal"), TOLERANCE],
    doc="Condition: SUCCESS when the robot is within tolerance_m of the goal, FAILURE otherwise.",
    reads=(keys.GOAL,),
    writes=(),
)


@behaviour_for("goal_reached")
class GoalReached(Skill):
    """Condition. Reads: pose, the `goal` parameter or else the blackboard goal (SPEC.reads).
    SUCCESS within `tolerance_m`; FAILURE otherwise (also without pose or goal). Halted: nothing."""

    def update(self) -> Status:
        goal = self.point("goal")
        pose = self.ctx.inputs.robot_xy_yaw()
        if goal is None or pose is None:
            self.say("no goal" if goal is None else "no pose")
            return Status.FAILURE
        d = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        self.say(f"{d:.2f} m from the goal")
        return Status.SUCCESS if d <= self.params["tolerance_m"] else Status.FAILURE
