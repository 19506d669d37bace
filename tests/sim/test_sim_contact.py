"""A contact with an obstacle fails the mission: lockstep runner, `sk8o sim` and `sk8o inspect`.

The world puts a 3 cm cable cover across the robot's way: lower than the mapper's 5 cm height band, so
the map never shows it, the planner drives straight over it and the footprint touches it, the way a
real threshold or cable would be missed. Full stack (rendering, perception, py_trees executive,
arbiter), real MCAP recordings, ground-truth pose at 320x240.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from bus import BusConfig
from bus_schemas import sk8o_msgs_pb2 as m
from common.recording import read_messages
from sim.scenario import CONTACT_STOP_S, PERIOD_S, ScenarioConfig, run_scenario
from sk8o.cli import main as sk8o
from tests.conftest import python_env

WORLD = """\
name: cable_room
description: 4 x 3 m room with a 3 cm cable cover across the way, below the mapper's height band
size_m: [4.0, 3.0]
ceiling_height_m: 2.6
seed: 3
start: {x: 0.6, y: 1.5, yaw_deg: 0}
walls:
  - {name: outer, points: [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]], height_m: 2.6, texture: poster}
boxes:
  - {name: cable_cover, centre: [1.5, 1.5], size: [0.12, 1.2], height_m: 0.03, texture: metal}
"""
MISSION = """\
mission:
  name: over_the_cable
  description: drive 1.8 m straight ahead, across a cable cover the depth camera's height band misses

tree:
  sequence:
    name: drive across
    children:
      - initialise_floor_plane: {timeout_s: 5.0}
      - map_while_stationary: {duration_s: 1.6}
      - set_goal: {goal: {x: 1.8, y: 0.0}}
      - plan: {planner: bfs}
      - follow_carrot: {lookahead_m: 0.5, max_speed_mps: 0.25, max_yaw_rate_dps: 30.0, tolerance_m: 0.15}
"""
# The cover's near face is at x = 1.44 m (world); the footprint (radius 0.16 m) touches it with the
# robot's centre at x = 1.28 m, 0.68 m from the start.
CONTACT_X_MAP_M = 1.44 - 0.16 - 0.6


@pytest.fixture(scope="module")
def cable_room(tmp_path_factory) -> tuple[Path, Path]:
    """(mission file, world file) of the cable cover room."""
    d = tmp_path_factory.mktemp("cable_room")
    (d / "cable_room.yaml").write_text(WORLD)
    (d / "over_the_cable.yaml").write_text(MISSION)
    return d / "over_the_cable.yaml", d / "cable_room.yaml"


@pytest.fixture(scope="module")
def contact_run(cable_room, tmp_path_factory):
    """The mission run by the lockstep runner: (summary, recording)."""
    mission, world = cable_room
    record = tmp_path_factory.mktemp("contact") / "contact.mcap"
    summary, _ = run_scenario(ScenarioConfig(
        str(mission), world=str(world), width=320, height=240, pose_source="truth", record=str(record),
        max_sim_s=30.0, bus=BusConfig(multicast_scouting=False, gossip_scouting=False), publish=False))
    return summary, record


def test_contact_with_an_obstacle_fails_the_mission_and_names_it(contact_run):
    summary, _ = contact_run
    assert not summary.success and summary.result == "failed"
    assert summary.reason.startswith("contact with box 'cable_cover' at t=")
    assert "in the map frame" in summary.reason
    assert summary.contacts == 1 and summary.collisions == 1
    assert summary.contact_obstacle == "box 'cable_cover'"
    assert summary.contact_xy[0] == pytest.approx(CONTACT_X_MAP_M, abs=0.03)
    assert summary.contact_xy[1] == pytest.approx(0.0, abs=0.05)
    assert f"t={summary.first_contact_s:.2f} s" in summary.reason
    assert summary.contact_time_s == pytest.approx(CONTACT_STOP_S, abs=0.2), "in contact until the run ends"
    assert summary.sim_time_s == pytest.approx(summary.first_contact_s + CONTACT_STOP_S, abs=0.1)
    assert len(summary.safety_violations) == 1 and "box 'cable_cover'" in summary.safety_violations[0]
    doc = summary.to_dict()
    assert doc["contacts"] == 1 and doc["contact_obstacle"] == "box 'cable_cover'"


def test_recording_carries_the_contact_the_failure_and_the_stop(contact_run):
    summary, record = contact_run
    onset_ns = round(summary.first_contact_s * 1e9)
    logs = [r.decode() for r in read_messages(record, topics=["log"])]
    errors = [line for line in logs if line.level == line.ERROR]
    assert len(errors) == 1 and errors[0].message == summary.reason and errors[0].name == "sim"
    assert errors[0].timestamp.ToNanoseconds() == onset_ns
    statuses = [r.decode() for r in read_messages(record, topics=["executive/status"])]
    assert statuses[-1].state == m.MissionStatus.FAILED and statuses[-1].reason == summary.reason
    truths = [r.decode() for r in read_messages(record, topics=["sim/truth"])]
    onset = next(t for t in truths if t.in_collision)
    assert onset.timestamp.ToNanoseconds() == onset_ns and onset.contact_obstacle == "box 'cable_cover'"
    after = [r.decode() for r in read_messages(record, topics=["cmd/motors"]) if r.log_time_ns >= onset_ns]
    assert len(after) >= 14, "the run goes on for a second so the recording shows the stop"
    assert all(c.speed_mps == 0.0 and c.yaw_rate_rps == 0.0 and c.mode == m.MotorCommand.ESTOP for c in after)
    states = [r.decode() for r in read_messages(record, topics=["robot/state"])]
    assert len(states) == len(truths) and all(s.odometry_valid for s in states)
    assert abs(states[-1].measured_speed_mps) < 0.01, "the robot stands at the cover"


def test_sk8o_sim_prints_the_contact_and_exits_non_zero(cable_room, tmp_path):
    mission, world = cable_room
    record = tmp_path / "cli.mcap"
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "sim", str(mission), "--world", str(world),
                           "--resolution", "320x240", "--pose-source", "truth", "--record", str(record),
                           "--max-time", "30", "--quiet", "--no-scouting", "--listen", "tcp/127.0.0.1:0"],
                          env=python_env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    lines = {line[:12].strip(): line[13:] for line in proc.stdout.splitlines()}
    assert lines["result"].startswith("FAILED: contact with box 'cable_cover' at t=")
    assert lines["contact"].startswith("FAILED: box 'cable_cover' at t=")
    assert lines["contact"].endswith("s in contact")
    assert lines["safety"].startswith("1 violations")
    assert "ends" in lines["path driven"] and "nan" not in proc.stdout
    assert record.exists()


def test_sk8o_inspect_shows_the_contact_on_the_timeline_and_in_the_summary(contact_run, capsys):
    summary, record = contact_run
    assert sk8o(["inspect", str(record)]) == 0
    out = capsys.readouterr().out
    head = dict(line.split(maxsplit=1) for line in out.splitlines()[:5])
    assert head["result"] == f"FAILED: {summary.reason}"
    assert head["contact"].startswith("1 onset, first: at ") and "box 'cable_cover'" in head["contact"]
    timeline = out.split("decision timeline", 1)[1].splitlines()
    contact = next(line for line in timeline if " contact " in line)
    assert "contact with box 'cable_cover'" in contact
    assert sk8o(["inspect", str(record), "--json", "--kinds", "contact"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["contacts"] == 1 and [e["kind"] for e in doc["events"]] == ["contact"]
    # Inspect counts from the recording's first message, the first step's, one period after t = 0.
    assert doc["events"][0]["t_s"] == pytest.approx(summary.first_contact_s - PERIOD_S, abs=1e-6)


def test_a_mission_without_contact_says_so(tmp_path):
    mission = tmp_path / "stand.yaml"
    mission.write_text("mission:\n  name: stand\n  description: stand still\ntree:\n  wait: {duration_s: 0.5}\n")
    proc = subprocess.run([sys.executable, "-m", "sk8o.cli", "sim", str(mission), "--world", "empty",
                           "--resolution", "320x240", "--pose-source", "truth", "--no-record", "--quiet",
                           "--no-scouting", "--listen", "tcp/127.0.0.1:0"],
                          env=python_env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = {line[:12].strip(): line[13:] for line in proc.stdout.splitlines()}
    assert lines["contact"] == "none"
    assert lines["path driven"] == "0.00 m, no goal"


def test_a_cover_that_triggers_at_a_place_does_not_carry_over_between_runs_of_one_config():
    from bus import BusConfig
    from sim.scenario import CameraCoverNear, ScenarioConfig, run_scenario

    cover = CameraCoverNear(0.0, 0.0, 1.0, 0.5)  # the robot starts there: covered at once
    cfg = ScenarioConfig(str(Path(__file__).resolve().parents[2] / "missions" / "reach_goal.yaml"), width=160,
                         height=120, pose_source="slam", max_sim_s=1.0, covers=(cover,), publish=False,
                         bus=BusConfig(multicast_scouting=False, gossip_scouting=False))
    first, _ = run_scenario(cfg)
    second, _ = run_scenario(cfg)
    assert cover.start_s is None, "the config itself is not changed by a run"
    assert first.time_tracking_lost_s == second.time_tracking_lost_s > 0.0
