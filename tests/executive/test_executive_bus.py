"""The executive over a real Zenoh session with scripted inputs (acceptance of the executive issue)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from bus_schemas import sk8o_msgs_pb2 as m
from common.gridmap import LOGODDS_MAX
from tests.executive.harness import ExecutiveHarness, node_status, open_room

S = m.MissionStatus


@pytest.fixture
def harness(bus_pair):
    h = ExecutiveHarness(bus_pair)
    h.send_grid(*open_room())
    yield h
    h.close()


def _drive(h: ExecutiveHarness, ticks: int):
    out = []
    for _ in range(ticks):
        out.append(h.tick())
    return out


def test_mission_drives_to_the_goal_and_succeeds(harness):
    for _ in range(15 * 40):
        harness.tick()
        if harness.exe.executive.finished:
            break
    assert harness.exe.executive.state == S.SUCCEEDED, harness.exe.executive.reason
    assert math.hypot(harness.x - 3.0, harness.y) < 0.2


def test_tracking_loss_mid_drive_zeroes_cmd_auto_in_the_same_tick(harness):
    cmds = [c for c, _ in _drive(harness, 30)]
    assert cmds[-1].speed_mps > 0.05, "robot should be driving before the loss"
    harness.tracking = m.TrackingStatus.LOST
    cmd, tree = harness.tick()
    assert (cmd.speed_mps, cmd.yaw_rate_rps) == (0.0, 0.0)
    assert node_status(tree, "stop_on_tracking_loss") == "RUNNING"
    assert node_status(tree, "follow_carrot") == "INVALID"
    assert "tracking lost" in next(n.feedback for n in tree.nodes if n.name == "stop_on_tracking_loss")
    harness.tracking = m.TrackingStatus.RELOCALISED
    cmd, _ = harness.tick()
    cmd, _ = harness.tick()
    assert cmd.speed_mps > 0.0, "driving resumes after relocalisation"


def test_stale_pose_stops_the_robot_and_a_long_loss_fails_the_mission(harness):
    _drive(harness, 20)
    harness.pose_fresh = False
    cmds = [c for c, _ in _drive(harness, 6)]  # 0.4 s without a pose: stale after 0.3 s
    assert (cmds[-1].speed_mps, cmds[-1].yaw_rate_rps) == (0.0, 0.0)
    _drive(harness, 15 * 3)  # relocalise_timeout_s 2.0 passes
    ex = harness.exe.executive
    assert ex.state == S.FAILED
    assert "not relocalised" in ex.reason


def test_yaw_rate_spike_pauses_mapping_and_resumes_after(harness):
    _drive(harness, 10)
    harness.yaw_rate_rps = math.radians(90.0)
    _drive(harness, 3)
    harness.yaw_rate_rps = 0.0
    _drive(harness, 6)  # resume_after_s 0.2 = 3 ticks
    controls = harness.seen["perception/control"]
    assert controls.wait(lambda items: any(r.msg.action == m.PerceptionControl.RESUME_MAPPING
                                           and "rates back" in r.msg.reason for r in items))
    actions = [r.msg.action for r in controls.items]
    pause_at = actions.index(m.PerceptionControl.PAUSE_MAPPING)
    assert m.PerceptionControl.RESUME_MAPPING in actions[pause_at + 1:]


def test_new_obstacle_across_the_path_triggers_a_replan_before_the_period(harness):
    _drive(harness, 5)
    paths = harness.seen["plan/path"]
    assert paths.wait(lambda items: len(items) >= 1)
    grid, geometry = open_room()
    rows, cols = geometry.cell_of(np.array([1.5, 1.5]), np.array([-0.6, 0.6]))
    grid[rows[0]:rows[1] + 1, cols[0]] = LOGODDS_MAX  # a wall across the straight path at x = 1.5 m
    harness.send_grid(grid, geometry)
    harness.tick()  # well before the 1.5 s period (5 ticks = 0.33 s since the first plan)
    assert paths.wait(lambda items: any(r.msg.trigger == "blocked" for r in items))
    blocked = next(r.msg for r in paths.items if r.msg.trigger == "blocked")
    assert blocked.ok
    assert max(abs(p.y) for p in blocked.points) > 0.5, "the new path goes around the wall"


def test_operator_pause_holds_zero_and_resume_continues(harness):
    _drive(harness, 20)
    harness.command(m.OperatorCommand.PAUSE)
    cmd, _ = harness.tick()
    assert (cmd.speed_mps, cmd.yaw_rate_rps) == (0.0, 0.0)
    assert harness.exe.executive.state == S.PAUSED
    x_paused = harness.x
    _drive(harness, 10)
    assert harness.x == x_paused
    harness.command(m.OperatorCommand.RESUME)
    cmds = [c for c, _ in _drive(harness, 5)]
    assert harness.exe.executive.state == S.RUNNING
    assert cmds[-1].speed_mps > 0.0


def test_exception_in_a_skill_fails_the_mission_cleanly_with_zero_command(harness):
    _drive(harness, 10)
    harness.x = float("nan")  # a corrupt pose reaches the skills that measure it against the path, which raise
    cmd, tree = harness.tick()
    ex = harness.exe.executive
    assert ex.state == S.FAILED
    assert re.search(r"exception in skill '(replan|follow_carrot)' \(harness\.yaml:\d+:\d+\)", ex.reason), ex.reason
    assert "non-finite" in ex.reason
    assert (cmd.speed_mps, cmd.yaw_rate_rps) == (0.0, 0.0)
    harness.x = 0.0
    cmd, _ = harness.tick()  # the node keeps running and keeps the motors at zero
    assert (cmd.speed_mps, cmd.yaw_rate_rps) == (0.0, 0.0)


def _run_script(bus_pair) -> list[bytes]:
    h = ExecutiveHarness(bus_pair)
    h.send_grid(*open_room())
    trees = []
    for i in range(60):
        h.yaw_rate_rps = math.radians(80.0) if 20 <= i < 23 else 0.0
        h.tracking = m.TrackingStatus.LOST if 35 <= i < 40 else m.TrackingStatus.OK
        _, tree = h.tick()
        tree.ClearField("timestamp")  # the only field that depends on when the harness started
        trees.append(tree.SerializeToString(deterministic=True))
    h.close()
    return trees


def test_same_input_sequence_gives_identical_tree_output_twice(bus_pair):
    assert _run_script(bus_pair) == _run_script(bus_pair)


def test_sk8o_mission_pause_from_another_process_pauses_the_executive(harness, bus_pair):
    import subprocess
    import sys

    from tests.conftest import python_env

    _drive(harness, 5)
    endpoint = bus_pair[0].config.listen[0]
    proc = subprocess.Popen([sys.executable, "-m", "sk8o.cli", "mission", "pause", "--reason", "coffee",
                             "--connect", endpoint, "--no-scouting", "--timeout", "30"],
                            env=python_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert harness.exe.inputs.wait_for("executive/command", 1, timeout_s=30)
    cmd, _ = harness.tick()
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert "paused" in out and "coffee" in out
    assert harness.exe.executive.state == S.PAUSED
    assert (cmd.speed_mps, cmd.yaw_rate_rps) == (0.0, 0.0)


def test_follow_carrot_with_the_rpp_law_also_reaches_the_goal(bus_pair):
    from tests.executive.harness import TEST_MISSION

    text = TEST_MISSION.replace("follow_carrot: {tolerance_m: 0.15}", "follow_carrot: {tolerance_m: 0.15, law: rpp}")
    assert text != TEST_MISSION
    h = ExecutiveHarness(bus_pair, text)
    h.send_grid(*open_room())
    for _ in range(15 * 40):
        h.tick()
        if h.exe.executive.finished:
            break
    assert h.exe.executive.state == S.SUCCEEDED, h.exe.executive.reason
    assert math.hypot(h.x - 3.0, h.y) < 0.2
    h.close()
