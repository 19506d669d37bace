"""The range a goal may lie in: finite map-frame metres with |x|, |y| <= GOAL_LIMIT_M.

Defined once, here (below the executive, so skills, the executive and the CLI can all import it):
the executive refuses an operator SET_GOAL outside it and `sk8o mission goal` refuses it before
sending. A NaN, an infinity or 1e308 m is always a mistake (a unit slip, a broken script) and would
otherwise reach the planner and the follower, which turn the goal into grid cells and distances.
SK8O drives in rooms and halls; 1 km from the start is far beyond anything it can map.
"""

from __future__ import annotations

import math

__all__ = ["GOAL_LIMIT_M", "goal_problem"]

GOAL_LIMIT_M = 1000.0
"""Largest |x| and |y| of a goal in the map frame, in metres (inclusive)."""


def goal_problem(x: float, y: float) -> str:
    """What is wrong with the goal (x, y) in map-frame metres; "" when it is inside the range."""
    for name, value in (("x", x), ("y", y)):
        if not math.isfinite(value):
            return f"{name} is not finite ({value})"
        if abs(value) > GOAL_LIMIT_M:
            return f"{name} = {value:g} m is outside the range |{name}| <= {GOAL_LIMIT_M:g} m (map frame)"
    return ""
