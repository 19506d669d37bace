"""clear_local_map: ask perception to forget the grid around the robot, so the next frames re-map it."""

from __future__ import annotations

from py_trees.common import Status

from bus_schemas import sk8o_msgs_pb2 as m
from skills import keys
from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "clear_local_map",
    params=[
        Param("radius_m", "float", unit="m", default=1.0, min=0.1, max=5.0,
              doc="forget the cells within this distance of the robot"),
        Param("forget_marks", "bool", default=False,
              doc="also forget the cells the executive marked occupied after a stall"),
    ],
    doc="Send perception/control CLEAR_REGION around the robot (Nav2's clear-costmap recovery): noise or a "
        "moved object that hems the robot in is forgotten and re-mapped from the next frames. SUCCESS at once.",
    reads=(),
    writes=(keys.MARKED_OBSTACLES,),
)


@behaviour_for("clear_local_map")
class ClearLocalMap(Skill):
    """Reads: pose. Writes: `perception/control` (CLEAR_REGION); empties `marked_obstacles` if asked.
    Blackboard keys: SPEC.reads / SPEC.writes, enforced.

    SUCCESS once the request is sent; FAILURE without a pose. Sends no command (zero). Halted: nothing.
    Cells that are forgotten are unknown, not free: the robot will not drive into them before the camera
    has seen them again (docs/navigation.md).
    """

    def update(self) -> Status:
        pose = self.ctx.inputs.robot_xy_yaw()
        if pose is None:
            self.say("no pose: nothing to clear around")
            return Status.FAILURE
        radius = float(self.params["radius_m"])
        msg = m.PerceptionControl(action=m.PerceptionControl.CLEAR_REGION, reason=f"{self.name}: recovery",
                                  requester="executive", centre_x_m=pose[0], centre_y_m=pose[1], radius_m=radius)
        msg.timestamp.FromNanoseconds(self.ctx.now_ns)
        self.ctx.out.perception.append(msg)
        if self.params["forget_marks"]:
            self.ctx.blackboard.set(keys.MARKED_OBSTACLES, [])
        self.say(f"cleared the map within {radius:.1f} m of ({pose[0]:.2f}, {pose[1]:.2f})")
        return Status.SUCCESS
