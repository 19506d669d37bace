"""Base class of every sk8o skill (a py_trees behaviour with the executive's context)."""

from __future__ import annotations

import typing

import py_trees

from skills.context import ExecutiveContext


class Skill(py_trees.behaviour.Behaviour):
    """Base of every sk8o skill: holds the context, the mission parameters and where it was declared."""

    def __init__(self, name: str, ctx: ExecutiveContext, params: dict[str, typing.Any], where: str = "") -> None:
        super().__init__(name)
        self.ctx = ctx
        self.params = params
        self.where = where

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        self.ctx.current_skill = self  # so an exception can name the skill and its mission line
        yield from super().tick()

    def say(self, text: str) -> None:
        self.feedback_message = text

    def point(self, key: str = "goal") -> tuple[float, float] | None:
        """A point parameter, or the blackboard goal when the parameter is omitted."""
        value = self.params.get(key)
        if value is not None:
            return float(value["x"]), float(value["y"])
        return self.ctx.goal() if key == "goal" else None
