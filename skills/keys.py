"""The blackboard keys: every name that skills and the executive share through the blackboard, once.

A skill declares the keys it reads and writes in its `register_skill` spec (`reads=`, `writes=`) with
these constants, and the blackboard refuses any other key to it (skills.context.Blackboard). The tree
snapshots carry the changes under these names (`executive/tree` `blackboard_changes`), so debug tools and
recordings see the same words.
"""

from __future__ import annotations

__all__ = [
    "GOAL", "GOAL_SOURCE", "PATH", "PATH_ID", "REPLAN_REASON", "CARROT", "CROSS_TRACK_M", "FREE_AHEAD_M",
    "MARKED_OBSTACLES", "FLOOR_HEIGHT_M", "RATE_PAUSED", "TRACKING_LOST", "KEYS",
]

GOAL = "goal"
GOAL_SOURCE = "goal_source"
PATH = "path"
PATH_ID = "path_id"
REPLAN_REASON = "replan_reason"
CARROT = "carrot"
CROSS_TRACK_M = "cross_track_m"
FREE_AHEAD_M = "free_ahead_m"
MARKED_OBSTACLES = "marked_obstacles"
FLOOR_HEIGHT_M = "floor_height_m"
RATE_PAUSED = "rate_paused"
TRACKING_LOST = "tracking_lost"

KEYS: dict[str, str] = {
    GOAL: "the goal (x, y) in metres, map frame: set_goal, or the operator's SET_GOAL command",
    GOAL_SOURCE: "who set the goal by operator command (written by the executive, not by a skill)",
    PATH: "the adopted path, an (N, 2) array of map points in metres ending at the goal",
    PATH_ID: "number of the adopted path (1, 2, ...); a new number is a new plan",
    REPLAN_REASON: "why replan planned last: initial, goal_changed, blocked, strayed or period",
    CARROT: "the carrot point (x, y) follow_carrot steers to this tick",
    CROSS_TRACK_M: "the robot's distance from the path, metres",
    FREE_AHEAD_M: "free distance ahead of the footprint along the path, metres",
    MARKED_OBSTACLES: "map points (x, y) the executive marked occupied after a stall",
    FLOOR_HEIGHT_M: "the camera's height above the fitted floor plane, metres",
    RATE_PAUSED: "true while mapping and replanning are paused for an excessive camera rate",
    TRACKING_LOST: "true while SLAM tracking is lost or the pose is stale",
}
"""Every blackboard key and what its value is. A port that names a key not listed here is refused."""
