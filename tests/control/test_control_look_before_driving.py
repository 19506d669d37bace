"""Turn in place before driving, and the free-distance speed limit (docs/navigation.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from common.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from skills.control import CarrotFollower, FollowerParams, Polyline
from skills.control.free_space import FootprintCheck, free_ahead
from skills.planning.costmap import build_costmap

DT_S = 1.0 / 15.0
STRAIGHT = np.array([[0.0, 0.0], [5.0, 0.0]])
GEOMETRY = GridGeometry(0.1, 80, 40, -1.0, -2.0)  # x -1..7, y -2..2


def _grid(free_until_x_m: float, occupied_x_m: float | None = None) -> np.ndarray:
    """Seen free for x < free_until_x_m (|y| < 1.5), unknown beyond; an optional wall across at x."""
    log_odds = np.zeros(GEOMETRY.shape, dtype=np.float32)
    rows, cols = np.indices(GEOMETRY.shape)
    x, y = GEOMETRY.centre_of(rows, cols)
    log_odds[(x < free_until_x_m) & (np.abs(y) < 1.5)] = LOGODDS_MIN
    if occupied_x_m is not None:
        log_odds[(np.abs(x - occupied_x_m) < 0.05) & (np.abs(y) < 1.5)] = LOGODDS_MAX
    return log_odds


@pytest.mark.parametrize("law", ["thesis", "rpp"])
def test_large_heading_error_turns_in_place_for_both_laws(law):
    params = FollowerParams(law=law, smoothing_tau_s=0.0)
    follower = CarrotFollower(params)
    cmd = follower.update((1.0, 0.0, math.radians(50.0)), STRAIGHT, DT_S)
    assert cmd.speed_mps == 0.0 and cmd.mode == "turning in place"
    assert cmd.yaw_rate_rps < 0.0  # towards the path


@pytest.mark.parametrize("law", ["thesis", "rpp"])
def test_turning_goes_on_until_the_resume_angle_then_it_drives(law):
    params = FollowerParams(law=law, smoothing_tau_s=0.0)
    follower = CarrotFollower(params)
    follower.update((1.0, 0.0, math.radians(50.0)), STRAIGHT, DT_S)
    still = follower.update((1.0, 0.0, math.radians(30.0)), STRAIGHT, DT_S)  # below 40, above 15
    assert still.speed_mps == 0.0 and still.mode == "turning in place"
    drives = follower.update((1.0, 0.0, math.radians(10.0)), STRAIGHT, DT_S)
    assert drives.speed_mps > 0.0 and drives.mode == ""


def test_free_distance_ends_where_the_footprint_would_touch_unseen_cells():
    costmap = build_costmap(_grid(free_until_x_m=2.0), GEOMETRY)
    free = free_ahead(costmap, Polyline(STRAIGHT), 0.0, (0.0, 0.0))
    # The footprint's front reaches unseen cells once its centre is about a radius short of x = 2.
    assert 1.75 <= free.distance_m <= 2.0
    assert free.reason == "not seen free" and free.blocked_xy[0] == pytest.approx(free.distance_m + 0.05)


def test_free_distance_keeps_the_clearance_from_an_occupied_cell():
    costmap = build_costmap(_grid(free_until_x_m=6.0, occupied_x_m=3.0), GEOMETRY)
    free = free_ahead(costmap, Polyline(STRAIGHT), 0.0, (0.0, 0.0))
    assert free.reason == "occupied"
    # Wall cell centre at 3.05, its face at 3.0: stop with radius + clearance (0.21 m) to spare.
    assert free.distance_m + 0.21 <= 3.0 + 1e-6


def test_cells_under_the_robot_need_not_be_seen():
    log_odds = _grid(free_until_x_m=3.0)
    log_odds[GEOMETRY.cell_of(0.0, 0.0)] = 0.0  # the floor under the robot: never seen
    free = free_ahead(build_costmap(log_odds, GEOMETRY), Polyline(STRAIGHT), 0.0, (0.0, 0.0))
    assert free.distance_m > 2.5


def test_speed_is_capped_so_the_robot_stops_before_unseen_space():
    costmap = build_costmap(_grid(free_until_x_m=1.5), GEOMETRY)
    follower = CarrotFollower(FollowerParams(smoothing_tau_s=0.0))
    x, speeds = 0.0, []
    for _ in range(200):
        cmd = follower.update((x, 0.0, 0.0), STRAIGHT, DT_S, check=FootprintCheck(costmap, (x, 0.0, 0.0)))
        speeds.append(cmd.speed_mps)
        x += cmd.speed_mps * DT_S
    assert speeds[0] == pytest.approx(0.25)
    assert speeds[-1] == 0.0
    # Stopped with the footprint (0.16 m) still short of the unseen cells at x = 1.5.
    assert 1.0 < x <= 1.5 - 0.16


def test_without_the_limit_the_same_robot_drives_into_unseen_space():
    follower = CarrotFollower(FollowerParams(smoothing_tau_s=0.0))
    x = 0.0
    for _ in range(200):
        x += follower.update((x, 0.0, 0.0), STRAIGHT, DT_S).speed_mps * DT_S
    assert x > 1.5


def test_stopped_before_unseen_cells_off_the_heading_it_turns_to_look_at_them():
    # Path turns left at x = 1; the cells along the left leg are unseen.
    path = np.array([[0.0, 0.0], [0.8, 0.0], [0.8, 1.5]])
    log_odds = _grid(free_until_x_m=6.0)
    rows, cols = np.indices(GEOMETRY.shape)
    x, y = GEOMETRY.centre_of(rows, cols)
    log_odds[(y > 0.3)] = 0.0
    costmap = build_costmap(log_odds, GEOMETRY)
    follower = CarrotFollower(FollowerParams(smoothing_tau_s=0.0))
    pose = (0.75, 0.0, 0.0)
    cmd = follower.update(pose, path, DT_S, check=FootprintCheck(costmap, pose))
    assert cmd.speed_mps == 0.0
    assert cmd.yaw_rate_rps > 0.0  # turning left, towards the unseen leg


def _corner_world():
    """Seen free everywhere; a box whose corner a path rounds at the planner's clearance."""
    log_odds = np.full(GEOMETRY.shape, LOGODDS_MIN, dtype=np.float32)
    rows, cols = np.indices(GEOMETRY.shape)
    x, y = GEOMETRY.centre_of(rows, cols)
    box = (x > 1.0) & (x < 3.0) & (y > 0.3) & (y < 1.9)
    log_odds[box] = LOGODDS_MAX
    return log_odds, np.stack([x[box], y[box]], axis=1)


def _drive(follower, path, costmap, guard: bool, pose=(0.0, 0.0, 0.0), ticks=600):
    x, y, yaw = pose
    trajectory = []
    for _ in range(ticks):
        cmd = follower.update((x, y, yaw), path, DT_S, check=FootprintCheck(costmap, (x, y, yaw)) if guard else None)
        if cmd.done:
            break
        yaw += cmd.yaw_rate_rps * DT_S
        x += cmd.speed_mps * math.cos(yaw) * DT_S
        y += cmd.speed_mps * math.sin(yaw) * DT_S
        trajectory.append((x, y))
    return np.array(trajectory), cmd


def test_a_law_that_would_cut_a_corner_towards_an_obstacle_is_kept_off_it_and_still_gets_round():
    log_odds, box = _corner_world()
    costmap = build_costmap(log_odds, GEOMETRY)
    # Along the box's south face at the planner's clearance, then a sharp left up its east face.
    keep = costmap.keep_out_m
    y0, x1 = 0.35 - keep - 0.01, 2.95 + keep + 0.01  # box cell centres: south row y 0.35, east column x 2.95
    path = np.array([[0.0, y0], [x1, y0], [x1, 1.5]])

    def nearest(traj):
        return float(np.min(np.hypot(traj[:, None, 0] - box[None, :, 0], traj[:, None, 1] - box[None, :, 1])))

    loose, _ = _drive(CarrotFollower(FollowerParams(law="thesis")), path, costmap, guard=False, pose=(0.0, y0, 0.0))
    guarded, last = _drive(CarrotFollower(FollowerParams(law="thesis")), path, costmap, guard=True,
                           pose=(0.0, y0, 0.0))
    assert nearest(loose) < keep - 0.04, "the thesis law cuts the corner towards the box"
    assert nearest(guarded) >= keep - 0.03, "checked on its own arc, it does not"
    assert np.hypot(*(guarded[-1] - path[-1])) < 0.2, "and it still gets round"
