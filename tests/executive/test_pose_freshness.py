"""A pose is fresh by when it was received, never by a stamp from the future (issue: a future-stamped
pose from a dead SLAM kept the robot driving blind)."""

from __future__ import annotations

import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from common.clock import FUTURE_STAMP_TOLERANCE_S
from common.received import Received
from skills.inputs import InputSnapshot
from tests.executive.harness import open_room
from tests.executive.scripted import PERIOD_S, ScriptedRobot, node

DRIVE = """
mission: {name: drive}
tree:
  sequence:
    children:
      - set_goal: {goal: {x: 3.0, y: 0.0}}
      - plan: {}
      - guard:
          condition: {stop_on_tracking_loss: {stale_after_s: 0.3, relocalise_timeout_s: 30.0}}
          child: {follow_carrot: {tolerance_m: 0.15}}
"""


def _pose(stamp_ns: int, received_ns: int) -> InputSnapshot:
    pose = m.SlamPose()
    pose.timestamp.FromNanoseconds(stamp_ns)
    return Received("slam/pose", pose, stamp_ns, 1, "slam", received_ns)


def test_pose_age_is_measured_from_receipt_and_counts_latency():
    now = 10_000_000_000
    fresh = InputSnapshot(now, {"slam/pose": _pose(now - 50_000_000, now - 10_000_000)})
    assert fresh.pose_age_s() == pytest.approx(0.05)  # the older of data stamp and receipt
    future = InputSnapshot(now, {"slam/pose": _pose(now + 30_000_000_000, now - 400_000_000)})
    assert future.pose_age_s() == float("inf")
    assert "in the future" in future.pose_problem(0.3)
    slight = InputSnapshot(now, {"slam/pose": _pose(now + 100_000_000, now - 400_000_000)})
    assert slight.pose_age_s() == pytest.approx(0.4)  # within the tolerance: judged on receipt
    assert slight.pose_problem(0.3) == "pose 0.40 s old"


@pytest.mark.parametrize("ahead_s", [30.0, FUTURE_STAMP_TOLERANCE_S * 0.8])
def test_a_dead_slam_with_a_clock_ahead_stops_the_robot_within_the_stale_limit(ahead_s):
    robot = ScriptedRobot(DRIVE, slam_clock_ahead_s=ahead_s)
    robot.set_grid(*open_room())
    for _ in range(45):  # 3 s of driving
        result = robot.tick()
    if ahead_s > FUTURE_STAMP_TOLERANCE_S:
        # Stamps from 30 s ahead were never fresh: the robot did not drive at all.
        assert all(c == (0.0, 0.0) for c in robot.commands)
    else:
        assert max(abs(c[0]) for c in robot.commands) > 0.05
    robot.slam_alive = False
    ticks_to_zero = None
    for k in range(1, 30):
        result = robot.tick()
        if result.command.speed_mps == 0.0 and result.command.yaw_rate_rps == 0.0:
            ticks_to_zero = k
            break
    assert ticks_to_zero is not None, "the robot kept driving on a dead SLAM's pose"
    # 0.3 s stale limit: the first tick past it sends zero (one control period of slack).
    assert ticks_to_zero * PERIOD_S <= 0.3 + PERIOD_S + 1e-9
    assert "stop_on_tracking_loss" in [n.name for n in result.snapshot.nodes]
    assert node(result, "stop_on_tracking_loss").status == "RUNNING"


def test_a_pose_in_a_new_map_frame_fails_the_mission_with_zero_command():
    """SLAM restarted and re-aligned: its poses are in another frame than the goal and the grid."""
    robot = ScriptedRobot(DRIVE)
    robot.set_grid(*open_room())
    robot.map_id = "a1"
    for _ in range(30):
        result = robot.tick()
    assert max(abs(c[0]) for c in robot.commands) > 0.05
    robot.map_id = "b2"  # the restarted SLAM's frame: its origin is where it restarted
    result = robot.tick()
    assert result.status.state == m.MissionStatus.FAILED and "map frame changed" in result.status.reason
    assert (result.command.speed_mps, result.command.yaw_rate_rps) == (0.0, 0.0)
