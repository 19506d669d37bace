"""Base class of every sk8o skill (a py_trees behaviour with the executive's context)."""

from __future__ import annotations

import typing

import py_trees

from skills.context import ExecutiveContext, Ports


class Skill(py_trees.behaviour.Behaviour):
    """Base of every sk8o skill: holds the context, the mission parameters and where it was declared.

    Its blackboard ports (the `reads`/`writes` of its spec, skills.spec.register_skill) are in force on
    `ctx.blackboard` for the whole of its tick (initialise, update, and the stop a finished tick makes)
    and of every stop its parents make (terminate): any other key raises skills.context.PortError.
    """

    skill_spec: typing.ClassVar[typing.Any] = None  # set by SkillSpec.attach on each skill's class

    def __init__(self, name: str, ctx: ExecutiveContext, params: dict[str, typing.Any], where: str = "") -> None:
        super().__init__(name)
        self.ctx = ctx
        self.params = params
        self.where = where
        spec = type(self).skill_spec
        if spec is None or not spec.declares_ports:
            skill = spec.name if spec is not None else type(self).__name__
            self.ports = Ports(skill, name, (), (), declared=False)
        else:
            self.ports = Ports(spec.name, name, tuple(spec.reads), tuple(spec.writes))

    def tick(self) -> typing.Iterator[py_trees.behaviour.Behaviour]:
        self.ctx.current_skill = self  # so an exception can name the skill and its mission line
        with self.ctx.blackboard.ports(self.ports):
            ticked = list(super().tick())  # a leaf yields itself once, at the end of its tick
        yield from ticked

    def stop(self, new_status: py_trees.common.Status) -> None:
        # py_trees' own stop (terminate, status) under this skill's ports: a parent halting the skill
        # runs its terminate(), which may write to the blackboard too.
        with self.ctx.blackboard.ports(self.ports):
            super().stop(new_status)

    def say(self, text: str) -> None:
        self.feedback_message = text

    def point(self, key: str = "goal") -> tuple[float, float] | None:
        """A point parameter, or the blackboard goal when the parameter is omitted."""
        value = self.params.get(key)
        if value is not None:
            return float(value["x"]), float(value["y"])
        return self.ctx.goal() if key == "goal" else None
