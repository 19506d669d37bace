"""wait: stay RUNNING for a while on the executive clock."""

from __future__ import annotations

from py_trees.common import Status

from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "wait",
    params=[Param("duration_s", "float", unit="s", required=True, min=0.0, max=3600.0,
                  doc="how long to stay RUNNING")],
    doc="Stay RUNNING for duration_s on the node clock, then SUCCESS; sends no command.",
    reads=(),
    writes=(),
)


@behaviour_for("wait")
class Wait(Skill):
    """RUNNING for `duration_s`, then SUCCESS. Sends no command (so zero). Halted: nothing."""

    def initialise(self) -> None:
        self._start_ns = self.ctx.now_ns

    def update(self) -> Status:
        elapsed_s = (self.ctx.now_ns - self._start_ns) / 1e9
        if elapsed_s >= self.params["duration_s"]:
            return Status.SUCCESS
        self.say(f"waiting {elapsed_s:.1f}/{self.params['duration_s']:.1f} s")
        return Status.RUNNING
