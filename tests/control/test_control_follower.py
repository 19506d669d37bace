"""Carrot follower: the thesis law and RPP, alone and in closed loop with SK8O's dynamics."""

import math

import numpy as np
import pytest

from sim.dynamics import Sk8oDynamics
from sim.profiles import PROFILES
from skills.control import CarrotFollower, FollowerError, FollowerParams, Polyline

DT_S = 1.0 / 15.0
STRAIGHT = np.array([[0.0, 0.0], [5.0, 0.0]])


def drive(params: FollowerParams, path: np.ndarray, seed: int = 0, max_s: float = 120.0):
    """Closed loop at 15 Hz with ground-truth pose; returns (commands, cross-track errors, state)."""
    follower = CarrotFollower(params)
    dynamics = Sk8oDynamics(start_pose=(0.0, 0.0, 0.0), seed=seed)
    state = dynamics.state
    line = Polyline(path)
    commands, errors = [], []
    for _ in range(int(max_s / DT_S)):
        cmd = follower.update((state.x, state.y, state.yaw), path, DT_S)
        commands.append(cmd)
        if cmd.done:
            break
        state = dynamics.step(cmd.speed_mps, cmd.yaw_rate_rps, DT_S)
        errors.append(abs(line.project(np.array([state.x, state.y])).cross_track_m))
    return commands, np.array(errors), state


def test_carrot_sits_on_the_path_half_a_metre_ahead():
    cmd = CarrotFollower().update((1.0, 0.0, 0.0), STRAIGHT, DT_S)
    assert cmd.carrot_xy == pytest.approx((1.5, 0.0))
    assert cmd.distance_remaining_m == pytest.approx(4.0)


def test_carrot_takes_the_later_of_two_intersections_when_off_the_path():
    cmd = CarrotFollower().update((2.0, 0.3, 0.0), STRAIGHT, DT_S)
    # The 0.5 m circle crosses the line at x = 2 -/+ 0.4: the carrot is the one nearer the goal.
    assert cmd.carrot_xy == pytest.approx((2.4, 0.0))
    assert cmd.cross_track_m == pytest.approx(0.3)


def test_robot_facing_away_turns_on_the_spot_at_the_yaw_rate_limit():
    params = FollowerParams(smoothing_tau_s=0.0)
    cmd = CarrotFollower(params).update((0.0, 0.0, math.radians(170.0)), STRAIGHT, DT_S)
    assert cmd.speed_mps == 0.0
    assert cmd.yaw_rate_rps == pytest.approx(-params.max_yaw_rate_rps)


def test_speed_falls_as_heading_error_grows_below_the_turn_in_place_angle():
    params = FollowerParams(smoothing_tau_s=0.0)
    speeds = [CarrotFollower(params).update((1.0, 0.0, math.radians(a)), STRAIGHT, DT_S).speed_mps
              for a in (0.0, 15.0, 25.0, 38.0)]
    assert speeds[0] == pytest.approx(params.max_speed_mps)
    assert all(a > b > 0.0 for a, b in zip(speeds, speeds[1:], strict=False))  # consecutive pairs


def test_references_rise_with_a_one_third_second_first_order_lag():
    follower = CarrotFollower()
    speeds = [follower.update((1.0, 0.0, 0.0), STRAIGHT, DT_S).speed_mps for _ in range(5)]
    # Five 15 Hz steps = 1/3 s = one time constant: 1 - 1/e of the target.
    assert speeds[-1] == pytest.approx(0.25 * (1.0 - math.exp(-1.0)), rel=1e-6)
    follower.reset()
    assert follower.update((1.0, 0.0, 0.0), STRAIGHT, DT_S).speed_mps == pytest.approx(speeds[0])


def test_closed_loop_path_does_not_finish_where_it_starts():
    circle = PROFILES["circle_2m"].path_xy
    cmd = CarrotFollower().update((0.0, 0.0, 0.0), circle, DT_S)
    assert not cmd.done
    assert cmd.distance_remaining_m == pytest.approx(Polyline(circle).length_m, abs=1e-6)


def test_bad_inputs_raise_follower_error():
    with pytest.raises(FollowerError, match="pose"):
        CarrotFollower().update((math.nan, 0.0, 0.0), STRAIGHT, DT_S)
    with pytest.raises(FollowerError, match="path"):
        CarrotFollower().update((0.0, 0.0, 0.0), np.zeros((3, 3)), DT_S)
    with pytest.raises(FollowerError, match="law"):
        FollowerParams(law="stanley")


@pytest.mark.parametrize("law", ["thesis", "rpp"])
def test_straight_5m_stays_within_3cm_and_stops_at_the_goal(law):
    commands, errors, state = drive(FollowerParams(law=law), STRAIGHT)
    assert commands[-1].done
    assert (commands[-1].speed_mps, commands[-1].yaw_rate_rps) == (0.0, 0.0)
    assert errors.max() <= 0.03
    assert math.hypot(state.x - 5.0, state.y) <= 0.08


@pytest.mark.parametrize("law", ["thesis", "rpp"])
def test_circle_2m_stays_within_4cm(law):
    commands, errors, _ = drive(FollowerParams(law=law), PROFILES["circle_2m"].path_xy)
    assert commands[-1].done
    assert errors.max() <= 0.04


def test_rpp_keeps_the_l_corner_within_8cm():
    commands, errors, _ = drive(FollowerParams(law="rpp"), PROFILES["l_4m_3m"].path_xy)
    assert commands[-1].done
    assert errors.max() <= 0.08


@pytest.mark.parametrize("law", ["thesis", "rpp"])
def test_commands_never_exceed_the_thesis_limits(law):
    params = FollowerParams(law=law)
    commands, _, _ = drive(params, PROFILES["l_4m_3m"].path_xy)
    assert max(abs(c.speed_mps) for c in commands) <= params.max_speed_mps + 1e-12
    assert max(abs(c.yaw_rate_rps) for c in commands) <= params.max_yaw_rate_rps + 1e-12


def test_thesis_law_on_the_l_stays_within_the_thesis_real_robot_error():
    commands, errors, _ = drive(FollowerParams(law="thesis"), PROFILES["l_4m_3m"].path_xy)
    assert commands[-1].done
    assert errors.max() <= 0.17  # the thesis measured 17 cm on the real robot


def test_done_is_latched_with_zero_command_until_a_new_path():
    follower = CarrotFollower()
    at_goal = follower.update((4.98, 0.0, 0.0), STRAIGHT, DT_S)
    assert at_goal.done and (at_goal.speed_mps, at_goal.yaw_rate_rps) == (0.0, 0.0)
    assert follower.update((4.5, 0.0, 0.0), STRAIGHT, DT_S).done
    fresh = follower.update((4.5, 0.0, 0.0), np.array([[4.5, 0.0], [6.0, 0.0]]), DT_S)
    assert not fresh.done and fresh.speed_mps > 0.0


def test_rpp_turns_on_the_spot_before_driving_to_a_carrot_behind():
    params = FollowerParams(law="rpp", smoothing_tau_s=0.0)
    cmd = CarrotFollower(params).update((0.0, 0.0, math.radians(100.0)), STRAIGHT, DT_S)
    assert cmd.speed_mps == 0.0 and cmd.yaw_rate_rps == pytest.approx(-params.max_yaw_rate_rps)


def test_rpp_slows_down_on_a_tight_curve():
    params = FollowerParams(law="rpp", smoothing_tau_s=0.0)
    tight = np.array([[0.0, 0.0], [0.3, 0.0], [0.3, 2.0]])
    straight = CarrotFollower(params).update((0.0, 0.0, 0.0), STRAIGHT, DT_S)
    curve = CarrotFollower(params).update((0.2, 0.0, 0.0), tight, DT_S)
    assert curve.speed_mps < straight.speed_mps
    assert curve.yaw_rate_rps > 0.0
