"""initialise_floor_plane: ask perception for the floor, succeed when it is published."""

from __future__ import annotations

from py_trees.common import Status

from bus_schemas import sk8o_msgs_pb2 as m
from skills import keys
from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "initialise_floor_plane",
    params=[Param("timeout_s", "float", unit="s", default=10.0, min=0.1, max=120.0,
                  doc="give up and fail after this long without a published floor")],
    doc="Ask perception to fit the floor plane; SUCCESS when the floor is published, FAILURE with "
        "perception's reason or after timeout_s.",
    reads=(),
    writes=(keys.FLOOR_HEIGHT_M,),
)


@behaviour_for("initialise_floor_plane")
class InitialiseFloorPlane(Skill):
    """Request a floor fit and wait for perception's answer.

    Reads: the `perception/floor` input. Writes: a `perception/control` INIT_FLOOR request on start;
    the floor height (blackboard keys: SPEC.reads / SPEC.writes, enforced).
    SUCCESS when a valid floor newer than the request arrives; FAILURE with perception's reason when it
    reports an invalid floor, or after `timeout_s`. RUNNING while waiting, with zero command.
    Halted: nothing to undo (zero command is the default).
    """

    def initialise(self) -> None:
        self._start_ns = self.ctx.now_ns
        self.ctx.request_perception(m.PerceptionControl.INIT_FLOOR, "mission start")

    def update(self) -> Status:
        floor = self.ctx.inputs.floor
        if floor is not None and floor.msg.timestamp.ToNanoseconds() >= self._start_ns:
            if floor.msg.valid:
                self.ctx.blackboard.set(keys.FLOOR_HEIGHT_M, floor.msg.camera_height_m)
                self.say(f"floor found: camera {floor.msg.camera_height_m:.3f} m above it")
                return Status.SUCCESS
            self.say(f"floor not found: {floor.msg.reason}")
            return Status.FAILURE
        if self.ctx.now_ns - self._start_ns >= self.params["timeout_s"] * 1e9:
            self.say(f"no floor from perception within {self.params['timeout_s']:.1f} s")
            return Status.FAILURE
        self.say("waiting for the floor plane")
        return Status.RUNNING
