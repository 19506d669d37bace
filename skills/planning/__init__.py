"""Grid planners (thesis BFS, octile A*), obstacle inflation and path pruning: no bus code."""

from skills.planning.inflation import clearance_cost, inflate
from skills.planning.messages import msg_to_path, plan_to_msg
from skills.planning.planner import PLANNERS, plan_path, snap_to_free
from skills.planning.result import PASS_KNOWN_FREE, PASS_NOT_OBSTACLE, PlanningError, PlanResult
from skills.planning.search import octile_cells, path_length_cells, plan_astar, plan_bfs
from skills.planning.smoothing import prune_path, segments_clear

__all__ = [
    "PASS_KNOWN_FREE", "PASS_NOT_OBSTACLE", "PLANNERS", "PlanResult", "PlanningError",
    "clearance_cost", "inflate", "msg_to_path", "plan_to_msg", "octile_cells", "path_length_cells", "plan_astar",
    "plan_bfs",
    "plan_path", "prune_path", "segments_clear", "snap_to_free",
]
