"""Stall detection, the recovery skills and the recovery node, ticked on the pure executive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from skills.control import Polyline
from skills.safety_rules import RETRACE_MAX_SPEED_MPS, RETRACE_MAX_YAW_RATE_RPS, SafetyAuditor
from tests.executive.harness import open_room
from tests.executive.scripted import ScriptedRobot, node

S = m.MissionStatus

DRIVE = """
mission: {name: drive}
tree:
  sequence:
    children:
      - set_goal: {goal: {x: 3.0, y: 0.0}}
      - plan: {}
      - follow_carrot: {tolerance_m: 0.15}
"""

DRIVE_THEN = """
mission: {name: drive_then}
tree:
  sequence:
    children:
      - set_goal: {goal: {x: 3.0, y: 0.0}}
      - plan: {}
      - force_success:
          child:
            timeout:
              duration_s: 6.0
              child: {follow_carrot: {tolerance_m: 0.15}}
      - %s
"""


def _robot(text: str) -> ScriptedRobot:
    robot = ScriptedRobot(text)
    robot.set_grid(*open_room())
    return robot


def _drive_then(action: str, skill: str | None = None) -> ScriptedRobot:
    """A robot that drove 6 s (about 1.3 m) towards x = 3 and has just started ``action``."""
    robot = _robot(DRIVE_THEN % action)
    skill = skill or action.split(":")[0]
    for _ in range(200):
        result = robot.tick()
        if node(result, skill).status == "RUNNING":
            return robot
    raise AssertionError(f"{skill} never started")


def test_pushing_against_something_unseen_is_a_stall_that_fails_the_drive_and_marks_the_cells_ahead():
    robot = _robot(DRIVE)
    robot.run(3.0)
    assert robot.x > 0.4, "driving before the stall"
    robot.blocked = True
    stalled_at = robot.x
    result = robot.run(3.0)
    assert robot.executive.state == S.FAILED
    assert "stalled" in robot.executive.reason and "wheels measured" in robot.executive.reason
    assert (result.command.speed_mps, result.command.yaw_rate_rps) == (0.0, 0.0)
    ticks_to_detect = len(robot.commands) - 45
    assert ticks_to_detect <= 15 * 1.5, "detected within the 1 s window plus the speed lag"
    marks = np.array(robot.executive.ctx.blackboard.get("marked_obstacles"))
    assert len(marks) and np.all(marks[:, 0] > stalled_at + 0.15) and np.all(marks[:, 0] < stalled_at + 0.3)


def test_without_wheel_odometry_the_camera_reveals_the_stall():
    robot = _robot(DRIVE)
    robot.odometry = False
    robot.run(3.0)
    robot.blocked = True
    robot.run(3.0)
    assert "stalled" in robot.executive.reason and "camera moved" in robot.executive.reason


def test_driving_freely_is_never_a_stall():
    robot = _robot(DRIVE)
    robot.run(30.0)
    assert robot.executive.state == S.SUCCEEDED, robot.executive.reason


def test_a_marked_stall_makes_the_next_plan_go_round_it():
    robot = _robot(DRIVE.replace("      - follow_carrot: {tolerance_m: 0.15}",
                                 "      - follow_carrot: {tolerance_m: 0.15}\n      - log: {message: never}"))
    robot.run(3.0)
    robot.blocked = True
    robot.run(3.0)
    ctx = robot.executive.ctx
    from skills.planning_step import plan_once

    ok, _ = plan_once(ctx, (3.0, 0.0), {}, trigger="test")
    assert ok
    path = ctx.blackboard.get("path")
    marks = np.array(ctx.blackboard.get("marked_obstacles"))
    gaps = np.hypot(path[:, None, 0] - marks[None, :, 0], path[:, None, 1] - marks[None, :, 1])
    assert gaps.min() > 0.16, "the new path keeps the footprint off the marked cells"


def test_back_up_retraces_the_trail_in_reverse_with_a_tracked_pose():
    robot = _drive_then("back_up: {distance_m: 0.3}")
    x_before = robot.x
    driven = Polyline(np.array(robot.trajectory))
    backing = []
    while not robot.executive.finished:
        robot.tick()
        backing.append(robot.commands[-1])
    assert robot.executive.state == S.SUCCEEDED, robot.executive.reason
    assert x_before - robot.x == pytest.approx(0.3, abs=0.04)
    assert abs(driven.project(np.array([robot.x, robot.y])).cross_track_m) < 0.02, "on the trail"
    speeds = [c[0] for c in backing if c != (0.0, 0.0)]
    assert speeds and max(speeds) < 0.0 and min(speeds) >= -RETRACE_MAX_SPEED_MPS


def test_back_up_while_tracking_is_lost_uses_wheel_odometry_within_the_safety_rules():
    robot = _drive_then("back_up: {distance_m: 0.4}")
    robot.tracking = m.TrackingStatus.LOST
    x_before = robot.x
    auditor = SafetyAuditor()
    while not robot.executive.finished:
        result = robot.tick()
        snap = robot.snapshot()
        for topic in ("slam/tracking", "robot/state"):
            auditor.offer(topic, snap.latest[topic].msg, robot.now_ns)
        motors = m.MotorCommand(speed_mps=result.command.speed_mps, yaw_rate_rps=result.command.yaw_rate_rps)
        auditor.offer("cmd/motors", motors, robot.now_ns)
    assert robot.executive.state == S.SUCCEEDED, robot.executive.reason
    assert x_before - robot.x == pytest.approx(0.4, abs=0.05)
    assert auditor.violations == []
    assert all(abs(w) <= RETRACE_MAX_YAW_RATE_RPS + 1e-9 for _, w in robot.commands[-30:])


def test_back_up_while_tracking_is_lost_without_odometry_stays_at_zero():
    robot = _drive_then("back_up: {distance_m: 0.3}")
    robot.tracking = m.TrackingStatus.LOST
    robot.odometry = False
    result = robot.tick()
    assert robot.executive.state == S.FAILED
    assert "no wheel odometry" in robot.executive.reason
    assert (result.command.speed_mps, result.command.yaw_rate_rps) == (0.0, 0.0)


def test_the_auditor_forbids_a_blind_turn_on_the_spot_and_a_long_retrace():
    auditor = SafetyAuditor()
    lost = m.TrackingStatus(state=m.TrackingStatus.LOST)
    state = m.RobotState(odometry_valid=True)
    auditor.offer("slam/tracking", lost, 0)
    auditor.offer("robot/state", state, 0)
    auditor.offer("cmd/motors", m.MotorCommand(speed_mps=0.0, yaw_rate_rps=0.2), 10_000_000)
    assert "not reversing" in auditor.violations[-1]
    t = 10_000_000
    for _ in range(120):  # 8 s at 0.08 m/s: 0.64 m
        t += 66_666_667
        auditor.offer("robot/state", state, t)
        auditor.offer("cmd/motors", m.MotorCommand(speed_mps=-0.08), t)
    assert any("more than 0.5 m" in v for v in auditor.violations)


def test_rotate_in_place_turns_by_the_angle_without_moving():
    robot = _robot("""
mission: {name: turn}
tree: {rotate_in_place: {angle_deg: 120.0}}
""")
    robot.run(20.0)
    assert robot.executive.state == S.SUCCEEDED, robot.executive.reason
    assert math.degrees(robot.yaw) == pytest.approx(120.0, abs=5.0)
    assert (robot.x, robot.y) == (0.0, 0.0)
    assert all(v == 0.0 for v, _ in robot.commands)


def test_rotate_in_place_faces_the_path():
    robot = _robot("""
mission: {name: face}
tree:
  sequence:
    children:
      - set_goal: {goal: {x: 0.0, y: 2.5}}
      - plan: {}
      - rotate_in_place: {towards: path}
""")
    robot.run(20.0)
    assert robot.executive.state == S.SUCCEEDED, robot.executive.reason
    path = Polyline(np.asarray(robot.executive.ctx.blackboard.get("path")))
    ahead = path.point_at(path.project(np.zeros(2)).s_m + 0.5)
    assert math.degrees(robot.yaw) == pytest.approx(math.degrees(math.atan2(ahead[1], ahead[0])), abs=5.0)
    assert 60.0 < math.degrees(robot.yaw) < 100.0


def test_rotate_in_place_never_turns_blind():
    robot = _robot("""
mission: {name: turn}
tree: {rotate_in_place: {angle_deg: 90.0}}
""")
    robot.tracking = m.TrackingStatus.LOST
    result = robot.tick()
    assert robot.executive.state == S.FAILED and "not turning blind" in robot.executive.reason
    assert (result.command.speed_mps, result.command.yaw_rate_rps) == (0.0, 0.0)


RECOVERY = """
mission: {name: recover}
tree:
  recovery:
    attempts: %d
    child: {goal_reached: {goal: {x: 1.0, y: 0.0}, tolerance_m: 0.15}}
    recovery:
      sequence:
        children:
          - wait: {duration_s: 0.5}
          - log: {message: recovered}
"""


def test_recovery_runs_the_recovery_branch_between_attempts_and_gives_up_with_the_child_reason():
    robot = _robot(RECOVERY % 3)
    ticks = 0
    while not robot.executive.finished:
        result = robot.tick()
        ticks += 1
    assert robot.executive.state == S.FAILED
    assert robot.executive.reason.startswith("goal_reached: 1.00 m from the goal")
    assert node(result, "recovery").feedback.startswith("gave up after 3 attempts")
    # Two recoveries of 0.5 s each ran between the three attempts.
    assert 14 <= ticks <= 20
    assert robot.executive.root.failures == 3


def test_recovery_succeeds_as_soon_as_an_attempt_does():
    robot = _robot("""
mission: {name: recover}
tree:
  sequence:
    children:
      - set_goal: {goal: {x: 1.0, y: 0.0}}
      - recovery:
          attempts: 3
          child: {goal_reached: {tolerance_m: 0.15}}
          recovery: {set_goal: {goal: {x: 0.05, y: 0.0}}}
""")
    robot.run(5.0)
    assert robot.executive.state == S.SUCCEEDED, robot.executive.reason
    assert robot.executive.root.children[1].failures == 1


def test_clear_local_map_makes_perception_forget_the_cells_around_the_robot():
    from perception.core import PerceptionCore

    robot = _robot("""
mission: {name: clear}
tree: {clear_local_map: {radius_m: 1.0}}
""")
    robot.x, robot.y = 1.0, 0.5
    result = robot.tick()
    assert robot.executive.state == S.SUCCEEDED
    (request,) = result.outputs.perception
    assert request.action == m.PerceptionControl.CLEAR_REGION
    core = PerceptionCore()
    layer = core.mapper.grid.layer("log_odds")
    layer[:] = -2.0
    core.apply_control(request)
    g = core.mapper.geometry
    near, far = g.cell_of(1.5, 0.5), g.cell_of(2.2, 0.5)
    assert core.mapper.log_odds()[near] == 0.0, "forgotten: unknown again"
    assert core.mapper.log_odds()[far] == -2.0
    assert (core.mapper.log_odds() == 0.0).sum() == pytest.approx(math.pi * 100, rel=0.1)


def test_back_up_twice_in_one_tracking_loss_stops_at_the_blind_retrace_limit():
    robot = _drive_then("sequence: {children: [back_up: {name: first, distance_m: 0.4}, "
                        "back_up: {name: second, distance_m: 0.4}]}", skill="first")
    robot.tracking = m.TrackingStatus.LOST
    x_before = robot.x
    while not robot.executive.finished:
        robot.tick()
    assert x_before - robot.x == pytest.approx(0.5, abs=0.03)
    assert robot.executive.state == S.FAILED
    assert robot.executive.reason.startswith("second: already retraced 0.4") and "no more than 0.5 m blind" in \
        robot.executive.reason
    assert robot.commands[-1] == (0.0, 0.0)
