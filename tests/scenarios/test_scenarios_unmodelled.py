"""Rooms nobody modelled: the navigation failures of the first version, as whole-mission scenarios.

Each scenario is the default mission's tree (missions/reach_goal.yaml) in a world built for one failure:
rounding the unseen end of a long obstacle, a deep dead end, a narrow gap with a turn after it, a goal in
a closed pen, tracking lost facing a wall, a fallback to a second goal. Asserted on every run: the outcome,
zero contact, at least 5 cm beyond the footprint to every obstacle, and the safety auditor clean over the
whole recording. CI runs them at 320x240 on the simulator's true pose, except the tracking-loss one
(SLAM: the loss is a SLAM event); `benchmarks/missions.py` runs all of them with SLAM at 640x480.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bus import BusConfig
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import read_messages
from sim.scenario import CameraCoverNear, ScenarioConfig, run_scenario
from tests.scenarios.safety import safety_violations

SCENARIOS = Path(__file__).resolve().parents[2] / "missions" / "scenarios"
ISOLATED = BusConfig(multicast_scouting=False, gossip_scouting=False)
MIN_CLEARANCE_M = 0.05


def _run(tmp_path, name: str, pose_source: str = "truth", covers=(), max_sim_s: float = 200.0, seed: int = 0):
    record = tmp_path / f"{name}-{seed}.mcap"
    cfg = ScenarioConfig(str(SCENARIOS / f"{name}.yaml"), width=320, height=240, pose_source=pose_source,
                         record=str(record), max_sim_s=max_sim_s, covers=covers, bus=ISOLATED, publish=False,
                         seed=seed)
    summary, _ = run_scenario(cfg)
    assert summary.contacts == 0, summary.reason
    assert summary.min_clearance_m >= MIN_CLEARANCE_M
    assert safety_violations(record) == []
    return summary, record


def _reaches_the_goal(summary) -> None:
    assert summary.success, summary.reason
    assert summary.distance_to_goal_m <= 0.2


# Seeds where the first version touched an obstacle or came closer than 5 cm (long_wall: the hidden
# crate on seed 1; u_dead_end and cabinet_gap: every seed).
@pytest.mark.parametrize("name, seed", [("long_wall", 0), ("long_wall", 1), ("u_dead_end", 0), ("cabinet_gap", 0)])
def test_unseen_corners_dead_ends_and_gaps_are_driven_without_contact(tmp_path, name, seed):
    summary, _ = _run(tmp_path, name, seed=seed)
    _reaches_the_goal(summary)


def test_a_goal_inside_a_closed_pen_fails_cleanly_with_no_path_in_bounded_time(tmp_path):
    summary, _ = _run(tmp_path, "closed_pen", max_sim_s=120.0)
    assert summary.result == "failed"
    assert "no path" in summary.reason and "unreachable" in summary.reason
    assert summary.sim_time_s <= 90.0, "a clean no-path, not a time limit"
    assert summary.path_length_m <= 10.0, "it looks round the pen, it does not wander"


def test_tracking_lost_facing_a_wall_backs_up_on_odometry_relocalises_and_goes_on(tmp_path):
    # The lens goes dark for 12 s as the robot enters the plain alcove: longer than the guard waits.
    summary, record = _run(tmp_path, "wall_facing", pose_source="slam",
                           covers=(CameraCoverNear(4.9, 0.0, 0.3, 12.0),))
    _reaches_the_goal(summary)
    assert summary.time_tracking_lost_s >= 11.0
    reversing_blind = []
    tracking = None
    for rec in read_messages(record, topics=["slam/tracking", "cmd/motors"]):
        msg = rec.decode()
        if rec.topic == "slam/tracking":
            tracking = msg.state
        elif tracking == m.TrackingStatus.LOST and msg.speed_mps < 0.0:
            reversing_blind.append(msg.speed_mps)
    assert reversing_blind, "the robot retraced its trail while tracking was lost"


def test_an_unreachable_first_goal_falls_back_to_the_second(tmp_path):
    summary, record = _run(tmp_path, "two_exits")
    _reaches_the_goal(summary)
    assert summary.sim_time_s <= 150.0
    statuses = [r.decode() for r in read_messages(record, topics=["executive/tree"])]
    first = [n for s in statuses for n in s.nodes if n.name == "to the first goal" and n.status == "FAILURE"]
    assert first, "the first drive ended in failure before the fallback"
