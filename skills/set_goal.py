"""set_goal: write the goal (or one of a list of waypoints) to the blackboard."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from py_trees.common import Status

from skills import keys
from skills.base import Skill
from skills.params import goal_param
from skills.spec import Param, behaviour_for, register_skill


def check_set_goal(params: Mapping[str, Any]) -> list[str]:
    has_goal = params.get("goal") is not None
    has_list = params.get("waypoints") is not None
    if has_goal == has_list:
        return ["set_goal needs exactly one of 'goal' or 'waypoints' (with 'index')"]
    if has_list:
        index = params.get("index")
        count = len(params["waypoints"])
        if index is None:
            return ["set_goal with 'waypoints' needs 'index': which waypoint becomes the goal"]
        if isinstance(index, int) and not 0 <= index < count:
            return [f"index {index} is out of range: there are {count} waypoints, so 0..{count - 1}"]
    return []


SPEC = register_skill(
    "set_goal",
    params=[
        goal_param("the new goal in the map frame"),
        Param("waypoints", "points2", unit="m", min=1, doc="a list of goals; index picks one"),
        Param("index", "int", min=0, doc="with waypoints: which one becomes the goal (from 0)"),
    ],
    check=check_set_goal,
    doc="Write the goal (or waypoints[index]) to the blackboard goal; SUCCESS at once.",
    reads=(keys.GOAL,),
    writes=(keys.GOAL, keys.PATH),
)


@behaviour_for("set_goal")
class SetGoal(Skill):
    """Writes the goal (x, y) in metres; clears the path so the next plan is fresh (SPEC.writes). SUCCESS."""

    def update(self) -> Status:
        point = self.params.get("goal")
        if point is None:
            point = self.params["waypoints"][self.params["index"]]
        goal = (float(point["x"]), float(point["y"]))
        if self.ctx.goal() != goal:
            self.ctx.blackboard.set(keys.GOAL, goal)
            self.ctx.blackboard.delete(keys.PATH)
        self.say(f"goal ({goal[0]:.2f}, {goal[1]:.2f}) m")
        return Status.SUCCESS
