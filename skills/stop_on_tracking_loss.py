"""stop_on_tracking_loss: no driving without a fresh, tracked pose."""

from __future__ import annotations

from py_trees.common import Status

from bus_schemas import sk8o_msgs_pb2 as m
from skills import keys
from skills.base import Skill
from skills.spec import Param, behaviour_for, register_skill

SPEC = register_skill(
    "stop_on_tracking_loss",
    category="guard",
    params=[
        Param("stale_after_s", "float", unit="s", default=0.3, min=0.05, max=5.0,
              doc="a pose older than this counts as lost"),
        Param("relocalise_timeout_s", "float", unit="s", default=10.0, min=0.0, max=300.0,
              doc="wait this long for relocalisation before failing the mission"),
    ],
    doc="Guard: tracking lost or pose stale -> zero command at once, wait up to relocalise_timeout_s for "
        "relocalisation, then resume or fail with the reason.",
    reads=(),
    writes=(keys.TRACKING_LOST,),
)


_GOOD = (m.TrackingStatus.OK, m.TrackingStatus.RELOCALISED)


@behaviour_for("stop_on_tracking_loss")
class StopOnTrackingLoss(Skill):
    """Guard condition: tracking OK and pose fresh.

    Reads: `slam/tracking`, the pose's stamp. Writes: whether tracking is lost (SPEC.writes, enforced).
    SUCCESS while tracking is OK/relocalised and the pose is younger than `stale_after_s`; RUNNING
    (guarded branch halted: zero command in the same tick) while lost, for up to
    `relocalise_timeout_s`; FAILURE after that, with the reason. Halted: nothing to undo.
    """

    def initialise(self) -> None:
        self._lost_since_ns: int | None = None

    def update(self) -> Status:
        inputs = self.ctx.inputs
        tracking = inputs.tracking
        problem = None
        if tracking is None:
            problem = "no tracking state"
        elif tracking.state not in _GOOD:
            state = m.TrackingStatus.State.Name(tracking.state).lower()
            problem = f"tracking {state}" + (f" ({tracking.reason})" if tracking.reason else "")
        else:
            problem = inputs.pose_problem(self.params["stale_after_s"])
        if problem is None:
            if self._lost_since_ns is not None:
                self._lost_since_ns = None
                self.ctx.blackboard.set(keys.TRACKING_LOST, False)
            self.say("tracking ok")
            return Status.SUCCESS
        now = self.ctx.now_ns
        if self._lost_since_ns is None:
            self._lost_since_ns = now
            self.ctx.counters["tracking_stops"] += 1
            self.ctx.blackboard.set(keys.TRACKING_LOST, True)
        waited_s = (now - self._lost_since_ns) / 1e9
        if waited_s >= self.params["relocalise_timeout_s"]:
            self.say(f"{problem}: not relocalised within {self.params['relocalise_timeout_s']:.1f} s")
            return Status.FAILURE
        self.say(f"{problem}: stopped, waiting for relocalisation ({waited_s:.1f} s)")
        return Status.RUNNING
