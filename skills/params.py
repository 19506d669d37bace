"""Parameters that several skills share, and the robot limits they are checked against.

Limits follow SEED.md: forward speed <= 0.25 m/s, yaw rate <= 30 deg/s, replanning every 1.5 s, mapping
while stationary for 7.5 s (5 mapping periods), carrot circle 0.5 m, pose stale after 0.3 s. Each skill
declares its own parameters next to its class in skills/<name>.py.
"""

from __future__ import annotations

from skills.spec import Param

__all__ = ["ALLOW_UNKNOWN", "INFLATION", "MAX_SPEED_MPS", "MAX_YAW_RATE_DPS", "PLANNER", "PLANNERS", "TOLERANCE",
           "goal_param"]

MAX_SPEED_MPS = 0.25
"""Robot forward speed limit (thesis: velocity reference 8 = 25 cm/s)."""
MAX_YAW_RATE_DPS = 30.0
"""Robot yaw-rate limit (thesis: yaw-rate reference 1.0 = 30 deg/s; SLAM loses tracking above it)."""
PLANNERS = ("bfs", "astar")


def goal_param(doc: str) -> Param:
    return Param("goal", "point2", unit="m", doc=doc)


PLANNER = Param("planner", "str", default="bfs", choices=PLANNERS,
                 doc="grid search: 8-connected BFS (thesis) or A*")
INFLATION = Param("inflation_cells", "int", unit="cells", default=2, min=0, max=10,
                   doc="occupied cells grow by this many cells each side (2 -> 5x5, >= 20 cm clearance)")
ALLOW_UNKNOWN = Param("allow_unknown", "bool", default=True,
                          doc="search known-free cells first, then retry over unknown cells too")
TOLERANCE = Param("tolerance_m", "float", unit="m", default=0.15, min=0.02, max=2.0,
                   doc="distance to the goal at which it counts as reached")
