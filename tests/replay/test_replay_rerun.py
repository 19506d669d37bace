"""sk8o rerun: the executive re-executed on recorded inputs makes the recorded decisions."""

from __future__ import annotations

from common.recording import read_messages
from debug.rerun import rerun_recording
from sk8o.cli import main as sk8o


def test_rerun_of_unchanged_mission_is_identical_for_every_tick(mission_recording):
    report = rerun_recording(mission_recording)
    ticks = sum(1 for _ in read_messages(mission_recording, ["executive/tree"]))
    assert report.identical and report.divergent_ticks == 0
    assert report.ticks == ticks
    assert report.rerun_result == report.recorded_result == "SUCCEEDED"


def test_rerun_with_lower_speed_reports_first_divergent_tick_with_the_slower_command(mission_recording):
    report = rerun_recording(mission_recording, overrides=["max_speed_mps=0.1"])
    assert not report.identical and report.first is not None
    trees = [r.decode() for r in read_messages(mission_recording, ["executive/tree"])]
    first_driving = next(s.tick for s in trees if s.command.speed_mps > 0.0)
    assert report.first.tick == first_driving
    command = next(d for d in report.first.differences if d.what == "command")
    recorded_speed, rerun_speed = (float(s.split()[0]) for s in (command.recorded, command.rerun))
    assert 0.0 < rerun_speed < recorded_speed


def test_rerun_cli_exit_status_says_identical_or_diverged(mission_recording, capsys):
    assert sk8o(["rerun", str(mission_recording)]) == 0
    assert "identical" in capsys.readouterr().out
    assert sk8o(["rerun", str(mission_recording), "--set", "max_speed_mps=0.1"]) == 1
    out = capsys.readouterr().out
    assert "DIVERGED at tick" in out and "recorded" in out and "rerun" in out


def test_rerun_with_a_misspelt_parameter_names_the_right_one(mission_recording, capsys):
    assert sk8o(["rerun", str(mission_recording), "--set", "max_sped_mps=0.1"]) == 2
    assert "max_speed_mps" in capsys.readouterr().err


def test_rerun_with_an_edited_mission_file_diverges_where_its_change_acts(mission_recording, mission_file, tmp_path):
    edited = tmp_path / "reach_goal_wide_tolerance.yaml"
    text = mission_file.read_text()
    assert "goal_reached: {tolerance_m: 0.15}" in text
    edited.write_text(text.replace("tolerance_m: 0.15", "tolerance_m: 0.6"))
    report = rerun_recording(mission_recording, mission=str(edited))
    assert report.first is not None
    assert any("follow_carrot" in d.what or "goal_reached" in d.what for d in report.first.differences)
    assert report.first.tick > 25  # identical until the robot nears the goal
    # The wider tolerance ends the drive earlier: the same status changes, sooner.
    assert any(line.startswith("~") and "follow_carrot: RUNNING -> SUCCESS" in line
               for line in report.decision_changes)


def test_recorded_overrides_read_as_json_or_as_space_joined_texts():
    from debug.rerun import recorded_overrides

    assert recorded_overrides('["goal={x: 1.0, y: 5.5}", "max_speed_mps=0.2"]') == [
        "goal={x: 1.0, y: 5.5}", "max_speed_mps=0.2"]
    assert recorded_overrides("goal={x: 1.0, y: 5.5} max_speed_mps=0.2") == [
        "goal={x: 1.0, y: 5.5}", "max_speed_mps=0.2"]
    assert recorded_overrides("") == []
