"""Importing this module registers every skill (spec + behaviour) in skills.spec.SKILLS."""

from __future__ import annotations

# The import order is the registration order: docs and `sk8o show` list skills the way a mission runs them.
# isort: off
from skills import (  # noqa: F401 - imported for their registration
    initialise_floor_plane,
    map_while_stationary,
    plan,
    follow_carrot,
    pause_on_excessive_rate,
    replan,
    stop_on_tracking_loss,
    goal_reached,
    wait,
    set_goal,
    log,
    back_up,
    rotate_in_place,
    clear_local_map,
)
# isort: on
from common.limits import MAX_SPEED_MPS, MAX_YAW_RATE_DPS
from skills.planning import PLANNERS
from skills.spec import SkillSpec

__all__ = ["MAX_SPEED_MPS", "MAX_YAW_RATE_DPS", "PLANNERS", "specs"]


def specs() -> dict[str, SkillSpec]:
    """All registered skills (the registry itself is skills.spec.SKILLS)."""
    from skills.spec import SKILLS

    return dict(SKILLS)
