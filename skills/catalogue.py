"""Parameter specs of the mission skills (issue 7), in one place until each skill gets its own module.

Limits follow SEED.md: forward speed <= 0.25 m/s, yaw rate <= 30 deg/s, replanning every 1.5 s, mapping
while stationary for 7.5 s (5 mapping periods), carrot circle 0.5 m, pose stale after 0.3 s. When a skill
moves into skills/<name>.py, move its `register_skill` call with it and import that module here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from skills.spec import Param, SkillSpec, register_skill

__all__ = ["MAX_SPEED_MPS", "MAX_YAW_RATE_DPS", "PLANNERS"]

MAX_SPEED_MPS = 0.25
"""Robot forward speed limit (thesis: velocity reference 8 = 25 cm/s)."""
MAX_YAW_RATE_DPS = 30.0
"""Robot yaw-rate limit (thesis: yaw-rate reference 1.0 = 30 deg/s; SLAM loses tracking above it)."""
PLANNERS = ("bfs", "astar")


def _goal_param(doc: str) -> Param:
    return Param("goal", "point2", unit="m", doc=doc)


_planner = Param("planner", "str", default="bfs", choices=PLANNERS,
                 doc="grid search: 8-connected BFS (thesis) or A*")
_inflation = Param("inflation_cells", "int", unit="cells", default=2, min=0, max=10,
                   doc="occupied cells grow by this many cells each side (2 -> 5x5, >= 20 cm clearance)")
_unknown_fallback = Param("allow_unknown", "bool", default=True,
                          doc="search known-free cells first, then retry over unknown cells too")
_tolerance = Param("tolerance_m", "float", unit="m", default=0.15, min=0.02, max=2.0,
                   doc="distance to the goal at which it counts as reached")

register_skill(
    "initialise_floor_plane",
    params=[Param("timeout_s", "float", unit="s", default=10.0, min=0.1, max=120.0,
                  doc="give up and fail after this long without a published floor")],
    doc="Ask perception to fit the floor plane; SUCCESS when the floor is published, FAILURE with "
        "perception's reason or after timeout_s.",
)

register_skill(
    "map_while_stationary",
    params=[
        Param("duration_s", "float", unit="s", default=7.5, min=0.0, max=120.0,
              doc="hold zero velocity this long while mapping integrates (7.5 s = 5 mapping periods)"),
        Param("min_known_cells", "int", unit="cells", default=0, min=0,
              doc="succeed earlier once the grid has this many known cells (0: wait the full duration)"),
    ],
    doc="Hold zero velocity while the map fills; SUCCESS after duration_s or once min_known_cells are known.",
)

register_skill(
    "plan",
    params=[
        _goal_param("goal in the map frame; omitted: the blackboard goal (see set_goal)"),
        _planner,
        _inflation,
        _unknown_fallback,
    ],
    doc="Plan from the current pose to the goal on the inflated grid, write the path to the blackboard and "
        "publish plan/path; FAILURE with the planner's reason.",
)

register_skill(
    "follow_carrot",
    params=[
        Param("lookahead_m", "float", unit="m", default=0.5, min=0.1, max=2.0,
              doc="radius of the carrot circle around the camera"),
        Param("max_speed_mps", "float", unit="m/s", default=MAX_SPEED_MPS, min=0.0, max=MAX_SPEED_MPS,
              doc="forward speed at zero heading error"),
        Param("max_yaw_rate_dps", "float", unit="deg/s", default=MAX_YAW_RATE_DPS, min=0.0,
              max=MAX_YAW_RATE_DPS, doc="yaw-rate command saturation"),
        Param("filter_time_constant_s", "float", unit="s", default=1.0 / 3.0, min=0.0, max=2.0,
              doc="first-order smoothing of the commands (thesis: averaging over 1/3 s)"),
        _tolerance,
        Param("no_progress_timeout_s", "float", unit="s", default=10.0, min=0.5, max=600.0,
              doc="fail when the distance to the goal has not shrunk for this long"),
    ],
    doc="Drive along the blackboard path with the carrot law, publishing cmd/auto; RUNNING until within "
        "tolerance_m of the goal (SUCCESS); FAILURE when no progress; zero command on every termination.",
)

register_skill(
    "pause_on_excessive_rate",
    category="guard",
    params=[
        Param("max_yaw_rate_dps", "float", unit="deg/s", default=45.0, min=1.0, max=360.0,
              doc="pause mapping and replanning while |yaw rate| exceeds this"),
        Param("max_pitch_rate_dps", "float", unit="deg/s", default=30.0, min=1.0, max=360.0,
              doc="pause mapping and replanning while |pitch rate| exceeds this"),
        Param("resume_after_s", "float", unit="s", default=0.2, min=0.0, max=10.0,
              doc="rates must stay below their limits this long before resuming"),
    ],
    doc="Guard: while a camera rate exceeds its limit, pause mapping (perception/control) and hold "
        "replanning; resumes when the rates are back. Motion blur smears the map above these rates.",
)

register_skill(
    "replan",
    params=[
        _goal_param("goal in the map frame; omitted: the blackboard goal"),
        Param("period_s", "float", unit="s", default=1.5, min=0.1, max=60.0,
              doc="plan again at this period (the mapping period)"),
        Param("margin_m", "float", unit="m", default=0.3, min=0.0, max=10.0,
              doc="keep the current path unless the new one is shorter by this much (no flip-flop)"),
        Param("stray_distance_m", "float", unit="m", default=0.5, min=0.05, max=5.0,
              doc="plan at once when the robot is farther than this from the path"),
        _planner,
        _inflation,
        _unknown_fallback,
    ],
    doc="Policy around plan: plans every period_s, and at once when the path is blocked in a new grid or "
        "the robot strays from it; RUNNING while it keeps the path current, FAILURE when no path exists.",
)

register_skill(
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
)

register_skill(
    "goal_reached",
    category="condition",
    params=[_goal_param("goal in the map frame; omitted: the blackboard goal"), _tolerance],
    doc="Condition: SUCCESS when the robot is within tolerance_m of the goal, FAILURE otherwise.",
)

register_skill(
    "wait",
    params=[Param("duration_s", "float", unit="s", required=True, min=0.0, max=3600.0,
                  doc="how long to stay RUNNING")],
    doc="Stay RUNNING for duration_s on the node clock, then SUCCESS; sends no command.",
)


def _check_set_goal(params: Mapping[str, Any]) -> list[str]:
    has_goal = params.get("goal") is not None
    has_list = params.get("waypoints") is not None
    if has_goal == has_list:
        return ["set_goal needs exactly one of 'goal' or 'waypoints' (with 'index')"]
    if has_list:
        index = params.get("index")
        count = len(params["waypoints"])
        if index is None:
            return ["set_goal with 'waypoints' needs 'index': which waypoint becomes the goal"]
        if isinstance(index, int) and not 0 <= index < count:
            return [f"index {index} is out of range: there are {count} waypoints, so 0..{count - 1}"]
    return []


register_skill(
    "set_goal",
    params=[
        _goal_param("the new goal in the map frame"),
        Param("waypoints", "points2", unit="m", min=1, doc="a list of goals; index picks one"),
        Param("index", "int", min=0, doc="with waypoints: which one becomes the goal (from 0)"),
    ],
    check=_check_set_goal,
    doc="Write the goal (or waypoints[index]) to the blackboard goal; SUCCESS at once.",
)

register_skill(
    "log",
    params=[
        Param("message", "str", required=True, doc="text to log"),
        Param("level", "str", default="info", choices=("debug", "info", "warning", "error")),
    ],
    doc="Log message at level on the bus; SUCCESS at once.",
)


def specs() -> dict[str, SkillSpec]:
    """All skills declared here (the registry itself is skills.spec.SKILLS)."""
    from skills.spec import SKILLS

    return dict(SKILLS)
