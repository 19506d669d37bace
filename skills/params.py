"""Parameters that several skills share, and the robot limits they are checked against.

Limits follow the thesis on the robot: forward speed <= 0.25 m/s, yaw rate <= 30 deg/s, replanning
every 1.5 s, mapping while stationary for 7.5 s (5 mapping periods), carrot circle 0.5 m, pose stale
after 0.3 s. Each skill declares its own parameters next to its class in skills/<name>.py.
"""

from __future__ import annotations

from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_DPS
from skills.planning.planner import PLANNERS
from skills.spec import Param

__all__ = ["ALLOW_UNKNOWN", "CLEARANCE", "COSTMAP_PARAMS", "INFER_GAP", "INFLATION", "MAX_SPEED_MPS",
           "MAX_YAW_RATE_DPS", "PLANNER", "ROBOT_RADIUS", "SHADOW_REACH", "TOLERANCE",
           "goal_param"]



def goal_param(doc: str) -> Param:
    return Param("goal", "point2", unit="m", doc=doc)


PLANNER = Param("planner", "str", default="bfs", choices=PLANNERS,
                 doc="grid search: 8-connected BFS (thesis) or A*")
INFLATION = Param("inflation_cells", "int", unit="cells", min=0, max=10,
                   doc="thesis-style square inflation by this many cells each side (2 -> 5x5) instead of "
                       "the footprint's radius + clearance; omitted: footprint")
ROBOT_RADIUS = Param("robot_radius_m", "float", unit="m", default=0.16, min=0.05, max=1.0,
                     doc="footprint radius (SK8O is 0.32 m wide)")
CLEARANCE = Param("clearance_m", "float", unit="m", default=0.05, min=0.0, max=0.5,
                  doc="kept beyond the footprint from every occupied cell")
INFER_GAP = Param("infer_gap_m", "float", unit="m", default=1.0, min=0.0, max=5.0,
                  doc="an unseen gap narrower than this between occupied cells counts as wall until seen "
                      "through (0: off)")
SHADOW_REACH = Param("shadow_reach_m", "float", unit="m", default=0.5, min=0.0, max=3.0,
                     doc="unknown cells this near an obstacle (its unseen ends and back) are avoided when "
                         "possible")
COSTMAP_PARAMS = (INFLATION, ROBOT_RADIUS, CLEARANCE, INFER_GAP, SHADOW_REACH)
"""The footprint and unseen-space rules (skills.planning.costmap); plan, replan and follow_carrot share them."""
ALLOW_UNKNOWN = Param("allow_unknown", "bool", default=True,
                          doc="search known-free cells first, then retry over unknown cells too")
TOLERANCE = Param("tolerance_m", "float", unit="m", default=0.15, min=0.02, max=2.0,
                   doc="distance to the goal at which it counts as reached")
