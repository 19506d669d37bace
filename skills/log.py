"""log: a line for the operator on the bus."""

from __future__ import annotations

from py_trees.common import Status

from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "log",
    params=[
        Param("message", "str", required=True, doc="text to log"),
        Param("level", "str", default="info", choices=("debug", "info", "warning", "error")),
    ],
    doc="Log message at level on the bus; SUCCESS at once.",
    reads=(),
    writes=(),
)


@behaviour_for("log")
class Log(Skill):
    """Publishes `message` at `level` on the `log` topic. SUCCESS at once."""

    def update(self) -> Status:
        self.ctx.log(self.params["level"], self.params["message"])
        self.say(self.params["message"])
        return Status.SUCCESS
