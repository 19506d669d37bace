"""The costmap rules: footprint clearance, unseen shadows of obstacles, inferred walls, clean no-path."""

from __future__ import annotations

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry, classify
from skills.planning import PASS_KNOWN_FREE, PASS_NOT_OBSTACLE, plan_path
from skills.planning.costmap import CostmapConfig, build_costmap, infer_walls
from skills.planning.result import PASS_AVOIDING_SHADOWS, PASS_THROUGH_INFERRED

GEOMETRY = GridGeometry(0.1, 80, 80, -1.0, -4.0)  # x -1..7, y -4..4


def _xy():
    rows, cols = np.indices(GEOMETRY.shape)
    return GEOMETRY.centre_of(rows, cols)


def _plan(log_odds, start, goal, config=None, planner="bfs"):
    costmap = build_costmap(log_odds, GEOMETRY, config)
    return plan_path(log_odds, GEOMETRY, start, goal, blocked=costmap.blocked, avoid=costmap.shadow,
                     planner=planner), costmap


def _samples(path_xy) -> np.ndarray:
    from skills.planning.route import sample_path

    return sample_path(path_xy, 0.02)


def _clearance(points, obstacle_xy) -> float:
    """Nearest distance from sampled path points to obstacle cell centres."""
    return float(np.min(np.hypot(points[:, None, 0] - obstacle_xy[None, :, 0],
                                 points[:, None, 1] - obstacle_xy[None, :, 1])))


def test_every_path_keeps_the_footprint_plus_clearance_from_occupied_cells():
    x, y = _xy()
    log_odds = np.full(GEOMETRY.shape, LOGODDS_MIN, dtype=np.float32)
    box = (np.abs(x - 3.0) < 0.5) & (np.abs(y) < 0.5)
    log_odds[box] = LOGODDS_MAX
    result, _ = _plan(log_odds, (0.0, 0.0), (6.0, 0.0))
    assert result.ok
    faces = np.stack([x[box], y[box]], axis=1)
    # Occupied cells' centres stand 5 cm inside the box's faces.
    assert _clearance(_samples(result.path_xy), faces) - 0.05 >= 0.16 + 0.05 - 1e-6


def _unknown_part(path_xy, log_odds) -> np.ndarray:
    pts = _samples(path_xy)
    rows, cols = GEOMETRY.cell_of(pts[:, 0], pts[:, 1])
    return pts[log_odds[rows, cols] == 0.0]


def _long_wall_seen_from_one_side():
    """A 3 m wall along y = 0.5 from x = 1 to 4, seen from the south; north of it unknown."""
    x, y = _xy()
    log_odds = np.zeros(GEOMETRY.shape, dtype=np.float32)
    log_odds[(y < 0.45) & (x < 5.0)] = LOGODDS_MIN
    wall = (np.abs(y - 0.5) < 0.05) & (x > 1.0) & (x < 4.0)
    log_odds[wall] = LOGODDS_MAX
    return log_odds, np.stack([x[wall], y[wall]], axis=1)


@pytest.mark.parametrize("planner", ["bfs", "astar"])
def test_a_route_round_an_obstacle_end_keeps_off_its_unseen_shadow(planner):
    log_odds, wall = _long_wall_seen_from_one_side()
    result, costmap = _plan(log_odds, (2.5, 0.0), (2.5, 1.5), planner=planner)
    assert result.ok and result.pass_used == PASS_AVOIDING_SHADOWS
    # Where the route runs through unknown cells it keeps the shadow's reach from the wall.
    assert _clearance(_unknown_part(result.path_xy, log_odds), wall) >= 0.5 - 0.05
    # Without the shadow rule the same request hugs the unseen end at the footprint's clearance.
    plain = plan_path(log_odds, GEOMETRY, (2.5, 0.0), (2.5, 1.5), blocked=costmap.blocked, planner=planner)
    assert plain.ok and plain.pass_used == PASS_NOT_OBSTACLE
    assert _clearance(_unknown_part(plain.path_xy, log_odds), wall) < 0.35


def test_the_known_free_pass_still_comes_first():
    x, y = _xy()
    log_odds = np.full(GEOMETRY.shape, LOGODDS_MIN, dtype=np.float32)
    result, _ = _plan(log_odds, (0.0, 0.0), (5.0, 0.0))
    assert result.ok and result.pass_used == PASS_KNOWN_FREE


def _room_with_unseen_stretch(gap_m: float, gap_seen_free: bool):
    """A wall across x = 3 with a hole of ``gap_m`` at y = 0; the near side is seen, the far one not."""
    x, y = _xy()
    log_odds = np.zeros(GEOMETRY.shape, dtype=np.float32)
    log_odds[x < 2.95] = LOGODDS_MIN
    wall = (np.abs(x - 3.0) < 0.05)
    hole = np.abs(y) < gap_m / 2
    log_odds[wall & ~hole] = LOGODDS_MAX
    if gap_seen_free:
        log_odds[wall & hole] = LOGODDS_MIN
        log_odds[(x > 3.0) & (x < 3.5) & hole] = LOGODDS_MIN
    return log_odds


def test_an_unseen_gap_narrower_than_the_rule_is_inferred_wall_crossed_only_as_a_last_resort():
    log_odds = _room_with_unseen_stretch(0.8, gap_seen_free=False)
    # Close the room: walls along y = +-3.5 and x = -0.9, all seen.
    x, y = _xy()
    log_odds[(np.abs(np.abs(y) - 3.5) < 0.05) & (x < 3.05)] = LOGODDS_MAX
    log_odds[(np.abs(x + 0.9) < 0.05) & (np.abs(y) < 3.55)] = LOGODDS_MAX
    result, costmap = _plan(log_odds, (0.0, 0.0), (5.0, 0.0))
    assert costmap.inferred.any()
    assert not result.ok and "unreachable" in result.reason
    last = plan_path(log_odds, GEOMETRY, (0.0, 0.0), (5.0, 0.0), blocked=costmap.blocked, avoid=costmap.shadow,
                     relaxed=costmap.seen_blocked)
    assert last.ok and last.pass_used == PASS_THROUGH_INFERRED
    assert np.abs(last.path_xy[:, 1]).max() < 0.4, "through the unseen gap, the only way"


def test_the_same_gap_seen_free_is_passable():
    log_odds = _room_with_unseen_stretch(0.8, gap_seen_free=True)
    result, costmap = _plan(log_odds, (0.0, 0.0), (5.0, 0.0))
    assert not costmap.inferred[GEOMETRY.cell_of(3.0, 0.0)]
    assert result.ok


def test_a_gap_wider_than_the_rule_stays_open_while_unseen():
    log_odds = _room_with_unseen_stretch(1.6, gap_seen_free=False)
    result, _ = _plan(log_odds, (0.0, 0.0), (5.0, 0.0))
    assert result.ok


def test_inferred_walls_never_cover_cells_seen_free_or_occupied():
    rng = np.random.default_rng(3)
    log_odds = rng.choice([LOGODDS_MIN, 0.0, LOGODDS_MAX], size=(60, 60), p=[0.4, 0.4, 0.2]).astype(np.float32)
    classes = classify(log_odds)
    inferred = infer_walls(classes, 10)
    assert not (inferred & (classes != 1)).any()


def test_a_goal_inside_a_closed_pen_is_a_clean_no_path():
    x, y = _xy()
    log_odds = np.full(GEOMETRY.shape, LOGODDS_MIN, dtype=np.float32)
    pen = (np.abs(x - 4.0) < 0.85) & (np.abs(y) < 0.85)
    inside = (np.abs(x - 4.0) < 0.75) & (np.abs(y) < 0.75)
    log_odds[pen & ~inside] = LOGODDS_MAX
    log_odds[inside] = 0.0  # never seen: the panels are taller than the camera
    result, _ = _plan(log_odds, (0.0, 0.0), (4.0, 0.0))
    assert not result.ok and "unreachable" in result.reason


def test_costmap_config_rejects_nonsense():
    from skills.planning import PlanningError

    with pytest.raises(PlanningError, match="robot_radius_m"):
        CostmapConfig(robot_radius_m=float("nan"))


def _room_with_a_long_unseen_stretch():
    """A seen room (x -0.9..3, y -3.5..3.5). A pen in its south-east corner uses the east wall as its
    fourth side, and the camera never saw two 1.4 m stretches of that wall: one beside the robot's half of
    the room, one inside the pen. The goal is in the pen."""
    x, y = _xy()
    log_odds = np.zeros(GEOMETRY.shape, dtype=np.float32)
    room = (x > -0.9) & (x < 3.0) & (np.abs(y) < 3.5)
    log_odds[room] = LOGODDS_MIN
    walls = ((np.abs(np.abs(y) - 3.5) < 0.05) & (x > -0.95) & (x < 3.05)) | \
        ((np.abs(x + 0.9) < 0.05) & (np.abs(y) < 3.55)) | ((np.abs(x - 3.0) < 0.05) & (np.abs(y) < 3.55))
    pen = ((np.abs(x - 1.5) < 0.05) & (y < -0.5)) | ((np.abs(y + 0.5) < 0.05) & (x > 1.45) & (x < 3.05))
    log_odds[walls | pen] = LOGODDS_MAX
    inside_pen = (x > 1.55) & (x < 2.95) & (y < -0.55)
    log_odds[inside_pen] = 0.0  # the panels are taller than the camera: never seen inside
    for y0 in (0.5, -2.9):  # the two unseen stretches of the east wall
        log_odds[(np.abs(x - 3.0) < 0.2) & (y > y0) & (y < y0 + 1.4)] = 0.0
    return log_odds


def test_a_goal_inside_the_seen_room_is_not_reached_by_leaving_the_room_through_an_unseen_stretch():
    log_odds = _room_with_a_long_unseen_stretch()
    costmap = build_costmap(log_odds, GEOMETRY)
    goal = (2.3, -2.0)
    assert costmap.goal_inside_outline(*GEOMETRY.cell_of(*goal))
    closed = costmap.blocked | costmap.outside_outline
    result = plan_path(log_odds, GEOMETRY, (0.0, 0.0), goal, blocked=closed, avoid=costmap.shadow)
    assert not result.ok and "unreachable" in result.reason
    # Without the outline the planner leaves the room through one unseen stretch and comes in by the other.
    loose = plan_path(log_odds, GEOMETRY, (0.0, 0.0), goal, blocked=costmap.blocked)
    assert loose.ok and loose.path_xy[:, 0].max() > 3.0


def test_a_goal_beyond_the_seen_outline_keeps_optimistic_routing():
    log_odds = _room_with_a_long_unseen_stretch()
    costmap = build_costmap(log_odds, GEOMETRY)
    assert not costmap.goal_inside_outline(*GEOMETRY.cell_of(5.5, 1.0))
    result = plan_path(log_odds, GEOMETRY, (0.0, 0.0), (5.5, 1.0), blocked=costmap.blocked, avoid=costmap.shadow)
    assert result.ok
