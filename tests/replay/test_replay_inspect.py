"""sk8o inspect: summary, decision timeline, the tree at an instant, recovered recordings."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from common.recording import recover
from debug.inspect import inspect_recording, tree_at
from sk8o.cli import main as sk8o

HERE = Path(__file__).resolve().parent


def test_inspect_reports_topics_rates_duration_and_mission_result(mission_recording):
    ins = inspect_recording(mission_recording)
    topics = {t["topic"]: t for t in ins.topics}
    assert ins.mission == "reach_goal" and ins.result == "SUCCEEDED"
    assert topics["executive/tree"]["count"] == ins.ticks
    assert abs(topics["cmd/auto"]["rate_hz"] - 15.0) < 0.1
    assert topics["camera/rgbd"]["count"] == ins.ticks
    assert abs(ins.duration_s - ins.ticks / 15.0) < 0.2


def test_timeline_has_tracking_loss_rate_pause_replan_and_watchdog_in_time_order(mission_recording):
    events = inspect_recording(mission_recording).events
    texts = [(e.kind, e.text) for e in events]
    assert [e.t_s for e in events] == sorted(e.t_s for e in events)
    lost = next(e for e in events if e.kind == "tracking" and "lost" in e.text)
    assert "camera covered" in lost.text and 11.9 <= lost.t_s <= 12.1
    stop = next(e for e in events
                if e.kind == "node" and e.text.startswith("stop_on_tracking_loss: SUCCESS -> RUNNING"))
    assert lost.t_s <= stop.t_s < lost.t_s + 0.1
    assert any(k == "mapping" and t.startswith("mapping paused: rates") for k, t in texts)
    assert any(k == "replan" and "[initial]" in t for k, t in texts)
    assert any(k == "watchdog" and "watchdog" in t for k, t in texts)
    assert texts[-1] == ("mission", "mission succeeded: mission tree succeeded")


def test_inspect_at_covered_camera_shows_the_tracking_guard_holding_a_zero_command(mission_recording):
    tree = tree_at(mission_recording, 12.8)
    nodes = {n["name"]: n for n in tree.nodes}
    assert tree.command["speed_mps"] == 0.0 and tree.command["yaw_rate_rps"] == 0.0
    guard = nodes["stop_on_tracking_loss"]
    assert guard["status"] == "RUNNING" and "tracking lost (camera covered)" in guard["feedback"]
    assert nodes["follow_carrot"]["status"] == "INVALID"
    assert tree.blackboard["tracking_lost"] is True
    seen = {i["topic"]: i for i in tree.inputs}
    assert "lost (camera covered)" in seen["slam/tracking"]["value"]
    assert seen["slam/pose"]["age_s"] > 0.3  # the last pose before the camera was covered


def test_inspect_cli_prints_the_tree_and_json_timeline(mission_recording, capsys):
    assert sk8o(["inspect", str(mission_recording), "--at", "12.8"]) == 0
    out = capsys.readouterr().out
    assert "[RUNNING] stop_on_tracking_loss" in out and "tracking_lost = true" in out
    assert sk8o(["inspect", str(mission_recording), "--json", "--kinds", "tracking"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [e["kind"] for e in doc["events"]] and {e["kind"] for e in doc["events"]} == {"tracking"}


def test_inspect_before_the_first_tick_says_so(mission_recording, capsys):
    assert sk8o(["inspect", str(mission_recording), "--at", "0.001"]) == 2
    assert "no executive/tree snapshot at or before" in capsys.readouterr().err


def test_recording_cut_by_sigkill_inspects_up_to_the_cut_after_recover(tmp_path, mission_file):
    cut = tmp_path / "cut.mcap"
    proc = subprocess.run([sys.executable, str(HERE / "killed_recording.py"), str(mission_file), str(cut), "200"],
                          capture_output=True, timeout=60)
    assert proc.returncode == -9
    fixed = tmp_path / "fixed.mcap"
    recover(cut, fixed)
    ins = inspect_recording(fixed)
    assert 180 <= ins.ticks <= 200  # what sat in the unflushed chunk is lost, nothing else
    assert ins.result == "RUNNING"
    assert any(e.kind == "tracking" and "camera covered" in e.text for e in ins.events)
    assert tree_at(fixed, ins.duration_s).tick == ins.ticks


def test_a_garbled_message_is_skipped_and_counted_not_the_whole_recording(tmp_path):
    """A forged publication with the right type but garbage bytes is recorded as is; readers skip it."""
    from bus_schemas import sk8o_msgs_pb2 as m
    from common.recording import McapRecordingWriter
    from debug.inspect import format_inspection, inspect_recording
    from skills.safety_rules import audit_recording

    path = tmp_path / "garbled.mcap"
    w = McapRecordingWriter(path)
    status = m.MissionStatus(mission="x", state=m.MissionStatus.RUNNING, reason="started")
    w.write("executive/status", status.SerializeToString(), 1_000, 1_000, 1)
    w.write("executive/command", b"\xff\xff\xff\xff garbage", 2_000, 2_000, 1)
    w.write("cmd/motors", b"\x0a\xff", 2_500, 2_500, 1)
    w.write("executive/status", m.MissionStatus(mission="x", state=m.MissionStatus.SUCCEEDED,
                                                reason="done").SerializeToString(), 3_000, 3_000, 2)
    w.finish()
    ins = inspect_recording(path)
    assert ins.result == "SUCCEEDED" and ins.malformed == 2
    assert "2 messages that do not parse, skipped" in format_inspection(ins)
    assert audit_recording(path) == []
