"""Turn in place before driving, and the free-distance speed limit (docs/navigation.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bus.gridmap import LOGODDS_MAX, LOGODDS_MIN, GridGeometry
from skills.control import CarrotFollower, FollowerParams, Polyline
from skills.control.free_space import free_ahead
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
        cmd = follower.update((x, 0.0, 0.0), STRAIGHT, DT_S,
                              free_space=lambda path, s, x=x: free_ahead(costmap, path, s, (x, 0.0)))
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
    cmd = follower.update(pose, path, DT_S, free_space=lambda p, s: free_ahead(costmap, p, s, pose[:2]))
    assert cmd.speed_mps == 0.0
    assert cmd.yaw_rate_rps > 0.0  # turning left, towards the unseen leg
