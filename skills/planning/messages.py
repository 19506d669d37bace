"""PlanResult <-> `plan/path` (PlannedPath) so the plan skill and viewers share one layout."""

from __future__ import annotations

import numpy as np

from bus_schemas import sk8o_msgs_pb2 as m
from skills.planning.result import PlanResult


def plan_to_msg(result: PlanResult, start_xy: tuple[float, float], goal_xy: tuple[float, float],
                stamp_ns: int, *, plan_id: int = 0, trigger: str = "",
                frame_id: str = "map") -> m.PlannedPath:
    """A `plan/path` message for a plan (the pruned map-frame waypoints)."""
    msg = m.PlannedPath(frame_id=frame_id, ok=result.ok, reason=result.reason,
                        planner=result.planner, search_pass=result.pass_used or "",
                        length_m=result.length_m, plan_id=plan_id, trigger=trigger)
    msg.timestamp.FromNanoseconds(int(stamp_ns))
    msg.start.x, msg.start.y = float(start_xy[0]), float(start_xy[1])
    msg.goal.x, msg.goal.y = float(goal_xy[0]), float(goal_xy[1])
    if result.path_xy is not None:
        for x, y in result.path_xy:
            msg.points.add(x=float(x), y=float(y))
    return msg


def msg_to_path(msg: m.PlannedPath) -> np.ndarray:
    """(N, 2) map-frame waypoints of a `plan/path` message, ready for the carrot follower."""
    return np.array([(p.x, p.y) for p in msg.points], dtype=float).reshape(-1, 2)
