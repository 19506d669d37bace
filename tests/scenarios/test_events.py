"""Scenario events in real lockstep runs: faults stop the robot within the limits and the run says so.

Each run is the default mission in the lab at 160x120 on the simulator's true pose (decisions, not
perception), read back from its recording; the shipped scenarios' tests read the recordings of the
suite's own run (tests/scenarios/conftest.py, 320x240). The limits are the product's: a pose older than
STALE_POSE_S stops the motors, and the stop reaches cmd/motors within one control period.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from common.recording import read_messages
from debug.inspect import inspect_recording
from robot.arbiter import Arbiter
from scenarios.execute import execute_run
from scenarios.expand import RunOptions, expand
from scenarios.loader import load_scenario
from sim.scenario import PERIOD_S
from skills.safety_rules import STALE_POSE_S
from tests.conftest import REPO

MISSION = (REPO / "missions" / "reach_goal.yaml").as_posix()
FAST = RunOptions(resolution=(160, 120), pose_source="truth")
STOP_WITHIN_S = STALE_POSE_S + PERIOD_S + 1e-6


def _run(tmp_path: Path, events: str, max_sim_s: float = 25.0, expect: str = "expect: {result: failed}"):
    path = tmp_path / "s.yaml"
    path.write_text(f"scenario: {{name: s}}\nmission: {MISSION}\nworld: lab\nrun: {{max_sim_s: {max_sim_s}}}\n"
                    f"events:\n{events}\n{expect}\n", encoding="utf-8")
    (spec,) = expand(load_scenario(path), FAST)
    return execute_run(spec, tmp_path / "out", picture=False)


def _motors(recording) -> list[tuple[float, float, float]]:
    return [(r.log_time_ns / 1e9, r.decode().speed_mps, r.decode().yaw_rate_rps)
            for r in read_messages(recording, topics=["cmd/motors"])]


def _event_times(recording) -> list[tuple[float, str]]:
    return [(r.log_time_ns / 1e9, r.decode().message) for r in read_messages(recording, topics=["log"])
            if r.decode().name == "scenario"]


def _still(rows, start_s: float, end_s: float) -> list[tuple[float, float, float]]:
    """The motor commands in [start, end) that move the robot."""
    return [row for row in rows if start_s <= row[0] < end_s and (row[1] != 0.0 or row[2] != 0.0)]


def test_a_node_killed_mid_drive_stops_the_robot_then_the_restart_lets_it_finish(shipped_suite):
    """The shipped node_killed scenario's run in the suite (its verdict is test_scenarios.py's)."""
    recording = shipped_suite.recording("node_killed")
    (kill_s, kill), (restart_s, restart) = _event_times(recording)
    assert "killed" in kill and "restarted" in restart and restart_s - kill_s == pytest.approx(4.0, abs=0.07)
    rows = _motors(recording)
    assert [r for r in rows if kill_s - 1.0 <= r[0] < kill_s and r[1] > 0.1], "it was driving when perception died"
    assert _still(rows, kill_s + STOP_WITHIN_S, restart_s) == []
    assert [r for r in rows if r[0] > restart_s and r[1] > 0.1], "it drove on after the restart"


def test_an_operator_pause_stops_the_drive_and_resume_continues_it(tmp_path):
    result = _run(tmp_path, """  - {when: {skill_active: follow_carrot, after_s: 1.0}, do: {operator: {action: pause}}}
  - {when: {mission_state: paused, after_s: 2.0}, do: {operator: {action: resume}}}""", max_sim_s=60.0,
                  expect="expect:\n  result: succeeded\n  sequence:\n"
                         "    - {topic: executive/status, where: {state: PAUSED}}\n"
                         "    - {topic: executive/status, where: {state: RUNNING}}\n"
                         "    - {topic: executive/status, where: {state: SUCCEEDED}}")
    assert result.passed, result.failures
    (pause_s, _), (resume_s, _) = _event_times(result.recording)
    assert resume_s - pause_s == pytest.approx(2.0, abs=0.15)
    assert _still(_motors(result.recording), pause_s + 2 * PERIOD_S, resume_s) == []


def test_dropped_poses_stop_the_robot_and_are_counted(tmp_path):
    result = _run(tmp_path, "  - {when: {skill_active: follow_carrot, after_s: 1.0}, "
                            "do: {drop_topic: {topic: slam/pose, for_s: 2.0}}}")
    (drop_s, text), = _event_times(result.recording)
    assert "'slam/pose' dropped for 2.0 s" in text
    assert _still(_motors(result.recording), drop_s + STOP_WITHIN_S, drop_s + 2.0) == []
    assert result.summary["faults"]["dropped slam/pose"] == pytest.approx(2.0 / PERIOD_S, abs=1)
    poses = [r.log_time_ns / 1e9 for r in read_messages(result.recording, topics=["slam/pose"])]
    assert not [t for t in poses if drop_s <= t < drop_s + 2.0 - 1e-6], "a dropped pose reached the recorder"
    timeline = [(e.t_s, e.text) for e in inspect_recording(result.recording).events if e.kind == "scenario"]
    # inspect counts from the recording's first message, one control period after sim time zero
    assert timeline == [(pytest.approx(drop_s - PERIOD_S, abs=1e-3), "event 1: 'slam/pose' dropped for 2.0 s")], \
        "sk8o inspect shows the event among the decisions"


@pytest.mark.parametrize("fault", ["delay_topic: {topic: slam/pose, by_s: 0.5}",
                                   "skew_clock: {node: perception, by_s: -1.0}"])
def test_late_or_mis_stamped_poses_never_let_the_robot_move(tmp_path, fault):
    """A pose 0.5 s late, or stamped 1 s in the past, is stale on arrival: the robot must not drive on it."""
    result = _run(tmp_path, f"  - {{when: {{at_s: 0.0}}, do: {{{fault}}}}}", max_sim_s=15.0)
    assert _still(_motors(result.recording), STOP_WITHIN_S, 15.0) == []
    assert result.summary["result"] == "failed"


def test_a_person_crossing_ahead_is_seen_and_never_touched(shipped_suite):
    """The shipped scenario's person really walks across the robot's way (within 1.5 m of it), and the
    robot keeps more than the two radii from them: it waited or went round."""
    import math

    from sim.actors import Actor
    from sim.world import load_world

    (spec,) = expand(load_scenario(REPO / "missions" / "scenarios" / "person_crossing.yaml"))
    recording = shipped_suite.recording("person_crossing")
    (start_s, text), = _event_times(recording)
    assert "person 'visitor' starts walking" in text
    event = spec.events[0]["do"]["actor"]
    x0, y0, yaw = load_world("lab").start_pose
    c, s = math.cos(yaw), math.sin(yaw)
    path = tuple((x0 + c * x - s * y, y0 + s * x + c * y) for x, y in event["path"])
    person = Actor("visitor", path, event["speed_mps"], start_s=start_s)
    gaps = []
    for rec in read_messages(recording, topics=["sim/truth"]):
        truth = rec.decode()
        px, py = person.position(rec.log_time_ns / 1e9)
        gaps.append(math.hypot(truth.robot_world.x_m - px, truth.robot_world.y_m - py))
    assert min(gaps) < 1.5, "the person crossed the robot's way"
    assert min(gaps) > person.radius_m + 0.16 + 0.05, "the robot kept clear of the person"


def test_a_restarted_executive_runs_the_mission_again_and_the_arbiter_holds_zero_meanwhile(tmp_path):
    result = _run(tmp_path, "  - {when: {skill_active: follow_carrot, after_s: 3.0}, "
                            "do: {kill_node: {node: executive, restart_after_s: 2.0}}}", max_sim_s=120.0,
                  expect="expect: {result: succeeded, distance_to_goal_m: 0.2}")
    assert result.passed, result.failures
    (kill_s, _), (restart_s, _) = _event_times(result.recording)
    watchdog_s = Arbiter().watchdog_ns / 1e9  # the lockstep arbiter's: cmd/auto older than this is not obeyed
    assert _still(_motors(result.recording), kill_s + watchdog_s + PERIOD_S + 1e-6, restart_s) == []
    started = [r.log_time_ns / 1e9 for r in read_messages(result.recording, topics=["executive/status"])
               if r.decode().active_skill.startswith("initialise_floor_plane")]
    assert [t for t in started if t >= restart_s], "the new executive began the mission from its first skill"
