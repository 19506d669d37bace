"""The executive's costmap cache (skills.planning_step.costmap_for): one costmap per set of cells, rules
and marks, and a new one as soon as any of them changes."""

from __future__ import annotations

import numpy as np

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, OCCUPIED, GridGeometry
from skills import keys
from skills.context import ExecutiveContext
from skills.inputs import GridView
from skills.planning_step import costmap_for

GEOMETRY = GridGeometry(0.1, 40, 30, -2.0, -1.5)
PARAMS = {"robot_radius_m": 0.16, "clearance_m": 0.05}


def _room() -> np.ndarray:
    log_odds = np.full(GEOMETRY.shape, LOGODDS_MIN, dtype=np.float32)
    log_odds[0, :] = log_odds[-1, :] = log_odds[:, 0] = log_odds[:, -1] = LOGODDS_MAX
    return log_odds


def _view(log_odds: np.ndarray, seq: int) -> GridView:
    """A grid as the input collector hands it over: a fresh array per message."""
    return GridView(log_odds.copy(), GEOMETRY, seq, seq * 1_000_000)


def test_one_grid_message_builds_its_costmap_once():
    ctx = ExecutiveContext()
    grid = _view(_room(), 1)
    assert costmap_for(ctx, grid, PARAMS) is costmap_for(ctx, grid, PARAMS)


def test_a_new_grid_message_with_the_same_cells_keeps_the_costmap():
    ctx = ExecutiveContext()
    first = costmap_for(ctx, _view(_room(), 1), PARAMS)
    assert costmap_for(ctx, _view(_room(), 2), PARAMS) is first


def test_a_new_grid_message_with_one_cell_changed_gets_a_new_costmap():
    ctx = ExecutiveContext()
    costmap_for(ctx, _view(_room(), 1), PARAMS)
    changed = _room()
    changed[15, 20] = LOGODDS_MAX  # an obstacle appears in the middle of the room
    costmap = costmap_for(ctx, _view(changed, 2), PARAMS)
    assert costmap.classes[15, 20] == OCCUPIED and costmap.blocked[15, 22]
    back = costmap_for(ctx, _view(_room(), 3), PARAMS)  # and it goes away again
    assert back.classes[15, 20] != OCCUPIED and not back.blocked[15, 22]


def test_a_moved_grid_with_the_same_cells_gets_a_new_costmap():
    ctx = ExecutiveContext()
    first = costmap_for(ctx, _view(_room(), 1), PARAMS)
    moved = GridGeometry(0.1, 40, 30, -1.0, -1.5)
    second = costmap_for(ctx, GridView(_room(), moved, 2, 2), PARAMS)
    assert second is not first and second.geometry == moved


def test_new_marks_or_new_rules_get_a_new_costmap():
    ctx = ExecutiveContext()
    grid = _view(_room(), 1)
    plain = costmap_for(ctx, grid, PARAMS)
    wider = costmap_for(ctx, grid, {**PARAMS, "robot_radius_m": 0.3})
    assert wider is not plain and wider.blocked.sum() > plain.blocked.sum()
    ctx.blackboard.set(keys.MARKED_OBSTACLES, [(0.05, 0.05)])
    marked = costmap_for(ctx, grid, PARAMS)
    assert marked is not plain and marked.classes[GEOMETRY.cell_of(0.05, 0.05)] == OCCUPIED
