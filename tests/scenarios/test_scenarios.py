"""The scenario suite: whole missions in lockstep simulation, full stack, recorded and checked.

CI runs them at 320x240 (the renderer, mapping and SLAM at a quarter of the pixels) to stay inside
the suite's time budget; the camera-covered scenario needs SLAM (tracking loss is a SLAM event), the
others use the simulator's ground-truth pose so they test decisions, not perception. The full-
resolution, SLAM-pose versions run with `python3 -m pytest -m slow tests/scenarios` and in
`python3 benchmarks/missions.py`.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bus import BusConfig
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import read_messages
from sim.scenario import CameraCover, ScenarioConfig, run_scenario
from tests.scenarios.safety import safety_violations

SCENARIOS = Path(__file__).resolve().parents[2] / "missions" / "scenarios"
ISOLATED = BusConfig(multicast_scouting=False, gossip_scouting=False)


def _run(tmp_path, name: str, pose_source: str = "truth", resolution=(320, 240), covers=()):
    record = tmp_path / f"{name}.mcap"
    cfg = ScenarioConfig(str(SCENARIOS / f"{name}.yaml"), width=resolution[0], height=resolution[1],
                         pose_source=pose_source, record=str(record), max_sim_s=240.0, covers=covers,
                         bus=ISOLATED, publish=False)
    summary, runner = run_scenario(cfg)
    return summary, runner, record


def _assert_safe_success(summary, record):
    assert summary.success, summary.reason
    assert summary.contacts == 0
    assert summary.distance_to_goal_m <= 0.2
    assert safety_violations(record) == []


def _replan_triggers(record) -> list[str]:
    return [r.decode().trigger for r in read_messages(record, topics=["plan/path"])]


def test_thesis_scenario_in_the_lab_reaches_the_goal_safely(tmp_path):
    summary, _, record = _run(tmp_path, "thesis_lab")
    _assert_safe_success(summary, record)
    assert summary.min_clearance_m > 0.05


def test_route_blocked_out_of_sight_forces_a_replan_and_a_way_round(tmp_path):
    summary, _, record = _run(tmp_path, "blocked_route")
    _assert_safe_success(summary, record)
    triggers = _replan_triggers(record)
    assert "blocked" in triggers, triggers
    assert summary.replans >= 1


def test_corridor_and_door(tmp_path):
    summary, _, record = _run(tmp_path, "corridor_door")
    _assert_safe_success(summary, record)


def test_thin_chair_legs_are_avoided(tmp_path):
    summary, _, record = _run(tmp_path, "chair_legs")
    _assert_safe_success(summary, record)


def test_covered_camera_stops_the_robot_then_it_relocalises_and_continues(tmp_path):
    summary, _, record = _run(tmp_path, "camera_covered", pose_source="slam",
                              covers=(CameraCover(15.0, 2.0),))
    _assert_safe_success(summary, record)
    states = [r.decode().state for r in read_messages(record, topics=["slam/tracking"])]
    assert m.TrackingStatus.LOST in states
    assert states.index(m.TrackingStatus.LOST) < len(states) - 1 - states[::-1].index(m.TrackingStatus.RELOCALISED)
    assert 1.5 <= summary.time_tracking_lost_s <= 3.5


def test_fast_spin_triggers_the_rate_pause(tmp_path):
    summary, _, record = _run(tmp_path, "fast_spin")
    _assert_safe_success(summary, record)
    actions = [r.decode().action for r in read_messages(record, topics=["perception/control"])]
    assert m.PerceptionControl.PAUSE_MAPPING in actions
    assert summary.time_rate_paused_s > 0.5


def test_unreachable_goal_fails_with_the_reason_without_wandering(tmp_path):
    summary, _, record = _run(tmp_path, "unreachable")
    assert summary.result == "failed"
    assert "inside an inflated obstacle" in summary.reason or "no path" in summary.reason
    assert summary.path_length_m < 1.0, "it must not wander"
    assert summary.contacts == 0
    assert safety_violations(record) == []


def test_goal_across_the_20m_hall(tmp_path):
    summary, _, record = _run(tmp_path, "hall_far_side")
    _assert_safe_success(summary, record)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["thesis_lab", "blocked_route", "corridor_door", "chair_legs",
                                  "fast_spin", "hall_far_side"])
def test_full_resolution_with_slam(tmp_path, name):
    summary, _, record = _run(tmp_path, name, pose_source="slam", resolution=(640, 480))
    _assert_safe_success(summary, record)
