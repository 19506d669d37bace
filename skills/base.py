"""Base class of every sk8o skill (a py_trees behaviour with the executive's context)."""

from __future__ import annotations

import typing

import py_trees
from py_trees.common import Status

from skills.context import ExecutiveContext, Ports

_STATUSES = tuple(Status)  # what py_trees checks an update() result against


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
        """py_trees' leaf tick (initialise when not running, update, stop when finished) under the ports.

        The same steps as `py_trees.behaviour.Behaviour.tick`, run in place rather than through a second
        generator: every skill is ticked every control period, so its overhead is paid thousands of times.
        """
        self.ctx.current_skill = self  # so an exception can name the skill and its mission line
        with self.ctx.blackboard.ports(self.ports):
            self.logger.debug(f"{self.__class__.__name__}.tick()")
            if self.status != Status.RUNNING:
                self.initialise()
            new_status = self.update()
            if new_status not in _STATUSES:
                self.logger.error("A behaviour returned an invalid status, setting to INVALID "
                                  f"[{new_status}][{self.name}]")
                new_status = Status.INVALID
            if new_status != Status.RUNNING:
                self.stop(new_status)
            self.status = new_status
        yield self  # a leaf yields itself once, at the end of its tick

    def stop(self, new_status: py_trees.common.Status) -> None:
        """py_trees' own stop (terminate, status) under this skill's ports: a parent halting the skill runs
        its terminate(), which may write to the blackboard too.

        The steps of `py_trees.behaviour.Behaviour.stop`, with its debug line formatted only when py_trees
        logs at debug level: a condition that succeeds stops every tick, and formatting two statuses
        costs more than the stop.
        """
        with self.ctx.blackboard.ports(self.ports):
            if py_trees.logging.level < py_trees.logging.Level.INFO:
                change = f"{self.status}->{new_status}" if self.status != new_status else f"{new_status}"
                self.logger.debug(f"{self.__class__.__name__}.stop({change})")
            self.terminate(new_status)
            self.status = new_status
            self.iterator = self.tick()

    def say(self, text: str) -> None:
        self.feedback_message = text

    def point(self, key: str = "goal") -> tuple[float, float] | None:
        """A point parameter, or the blackboard goal when the parameter is omitted."""
        value = self.params.get(key)
        if value is not None:
            return float(value["x"]), float(value["y"])
        return self.ctx.goal() if key == "goal" else None
